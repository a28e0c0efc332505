// The models are compiled in hg_synth (host/synth/depth_sensor_model.cpp); this unit only checks
// that the capture's header stands on its own.
#include "host/capture/depth_sensor.h"
