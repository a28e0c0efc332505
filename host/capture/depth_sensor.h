#pragma once
// The hand-held depth sensor of the offline B-Rep capture (paper 000 §2.1): its depth noise
// (DepthNoiseModel, applyDepthNoise) and its visual-inertial tracking error (TrackingErrorModel,
// applyTrackingError), with the tracker's gravity-aligned frame. The models live in hg_synth,
// which renders the synthetic sweeps through them (hg_capture links hg_synth, not the reverse);
// the capture includes them from here.
#include "host/synth/depth_sensor_model.h"
