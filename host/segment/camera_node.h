#pragma once
// The camera node of paper 000 section 2.2.1 as a library object, one frame graph per frame: upload
// the frame (and the robot's occlusion mask), segment (BNN, spatial network, binarization), build
// the silhouette's quadtree pyramid with change flags, and download what the server needs (the
// pyramid a Server::step takes as CameraFrame::silhouette). Runs on any backend; the model and
// the previous silhouette stay on the device between frames. The CLI, the benchmarks and the
// tests drive it through step(), as a camera process will.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/frame_graph.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/segment/segment.h"

namespace hg {

struct CameraNodeOutputs {
  bool probability = false;  // the foreground probability image
  bool silhouette = true;    // the binary silhouette (0 / 255)
  bool pyramid = true;       // the silhouette's quadtree pyramid (what the server pulls)
  bool bnnProbability = false;  // the per-pixel network's probability (diagnostics)
  // The pixels the camera cannot tell from background (SegmentOptions' abstention rules): the
  // mask (0 / 255) and, with `pyramid`, its pyramid, which the server takes as
  // CameraFrame::abstain.
  bool abstention = false;
  // The frame as the networks saw it, after gain compensation (diagnostics; with compensation off,
  // the input).
  bool frame = false;
};

class CameraNode {
 public:
  // robotMask: run() takes the robot's occlusion mask each frame.
  CameraNode(Device& device, uint32_t width, uint32_t height, SegmentOptions options, bool robotMask,
             CameraNodeOutputs outputs = {});

  // One frame: packed 8-bit RGB (width * height * 3 bytes) and, when built with robotMask, the
  // mask (width * height bytes, non-zero = robot).
  void step(const uint8_t* rgb, const uint8_t* mask = nullptr);
  // Forget the model: the next frame initialises it and starts the start-up learning again.
  void restart() { frame_ = 0; }

  uint64_t framesSeen() const { return frame_; }
  uint32_t width() const { return width_; }
  uint32_t height() const { return height_; }
  const std::vector<uint8_t>& probability() const { return probability_; }
  const std::vector<uint8_t>& silhouette() const { return silhouette_; }
  const std::vector<uint8_t>& bnnProbability() const { return bnnProbability_; }
  const QuadtreePyramid& pyramid() const { return pyramid_; }
  const std::vector<uint8_t>& abstention() const { return abstention_; }
  const std::vector<uint8_t>& frame() const { return frameSeen_; }  // packed RGB
  const QuadtreePyramid& abstentionPyramid() const { return abstentionPyramid_; }
  // The model's bytes on the device (segment_params.h layout), read back.
  std::vector<uint8_t> model();
  // The gain corrections of the last frame (segment_params.h, HG_SEGMENT_GAIN_WORDS per tile),
  // read back; empty without compensation.
  std::vector<uint32_t> gains();
  FrameGraph& graph() { return *graph_; }
  const SegmentOptions& options() const { return options_; }

 private:
  Device& device_;
  uint32_t width_, height_;
  SegmentOptions options_;
  bool robotMask_;
  std::unique_ptr<FrameGraph> graph_;
  ResourceHandle model_, gains_;
  QuadtreeLayout layout_;
  QuadtreePyramid pyramid_, abstentionPyramid_;
  std::vector<uint8_t> probability_, silhouette_, bnnProbability_, abstention_, frameSeen_, table_;
  const uint8_t* rgb_ = nullptr;
  const uint8_t* mask_ = nullptr;
  uint64_t frame_ = 0;
  uint64_t graphFrame_ = 0;
};

}  // namespace hg
