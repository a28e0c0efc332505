#pragma once
// One camera of a recorded dataset as a camera PC runs it: the frame, the robot's occlusion mask
// rendered at the frame's joint angles (the camera side needs it to keep the arm out of the
// background model), the segmentation (or the ground-truth silhouette grown by a pixel) and the
// pyramids the server pulls. What `hullgraph camera-node` serves, and what the in-process
// `reconstruct` computes for the same camera, bit for bit.
#include <memory>
#include <string>

#include "engine/device.h"
#include "host/net/camera_wire.h"
#include "host/synth/dataset_scene.h"
#include "kernels/segment/segment.h"

namespace hg {

class OcclusionPipeline;
class CameraNode;

class ReplayCamera {
 public:
  // silhouettes: "segment" (the camera node, with `options`; abstention pyramids when
  // `abstain`) or "gt" (the dataset's person mask grown by a pixel). Throws InputError for a
  // camera the dataset lacks, or gt on a dataset without ground truth.
  // abstainLevel: the abstention sent grown to blocks of 2^abstainLevel pixels
  // (QuadtreePyramid::coarsened).
  ReplayCamera(Device& device, const DatasetScene& d, uint32_t camera, const std::string& silhouettes,
               const SegmentOptions& options, bool abstain, uint32_t abstainLevel = 0);
  ~ReplayCamera();

  // Frame f, later than the last one asked (the background model learns from every frame it is
  // given; a live node that falls behind skips to the newest). captureTime is the dataset's time
  // of the frame.
  CameraMessage frame(uint32_t f);
  // The same with the robot at `q` (the joint-state feed's pose at the capture time) instead of
  // the recording's.
  CameraMessage frame(uint32_t f, const std::vector<double>& q);
  uint32_t frames() const;

 private:
  const DatasetScene& d_;
  uint32_t camera_;
  bool gt_, abstain_;
  uint32_t abstainLevel_;
  uint64_t calibration_;
  std::unique_ptr<OcclusionPipeline> masks_;
  std::unique_ptr<CameraNode> node_;
  QuadtreePyramid gtPyramid_;
  uint32_t next_ = 0;
};

}  // namespace hg
