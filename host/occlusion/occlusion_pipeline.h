#pragma once
// The occlusion stage on its own as one frame graph (paper 000 §2.2.1-2.2.2, Figure 8): per frame,
// the robot's pose -> its occlusion mask in every camera (raster family) -> each mask's quadtree
// pyramid with change flags against the previous frame (quadtree family) -> downloaded. The
// `occlusion` command evaluates it against Embree; the camera nodes take its masks. The server
// adds the same passes to its own frame graph, feeding the octree without a download. The static occlusion octree is uploaded once and held by the graph as a
// persistent resource for the octree kernels.
#include <memory>
#include <vector>

#include "engine/frame_graph.h"
#include "host/occlusion/static_occlusion.h"
#include "host/robot/robot.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/raster/raster.h"

namespace hg {

class EmbreeOcclusion;

// Where the masks come from: the raster kernels on the device, or Embree ray casting on the host
// (pixel centres; for hosts without a GPU), uploaded into the same graph.
enum class MaskSource { Raster, Embree };

class OcclusionPipeline {
 public:
  // keepMasks: also download the masks themselves (evaluation, previews, the camera nodes'
  // input). pyramids false: only the masks (the camera side, whose nodes take masks, not
  // pyramids; the server builds its own in its frame graph).
  OcclusionPipeline(Device& device, std::vector<Camera> cameras, const RobotModel& robot, RasterOptions options,
                    const StaticOcclusion* statics = nullptr, bool keepMasks = false,
                    MaskSource source = MaskSource::Raster, bool pyramids = true);
  ~OcclusionPipeline();

  // One frame at joint angles q. The first frame, and the first after the buffers had to grow
  // (which rebuilds the graph), flag every pixel as changed.
  void run(const std::vector<double>& q);

  size_t cameraCount() const { return cameras_.size(); }
  const QuadtreePyramid& pyramid(size_t camera) const { return pyramids_[camera]; }
  // The masks (keepMasks, or the Embree source, which renders them on the host).
  const std::vector<uint8_t>& mask(size_t camera) const { return masks_[camera]; }
  // The static occlusion nodes on the device (nullptr without static occlusion).
  const BufferPtr& staticOcclusionBuffer() const { return staticBuffer_; }
  FrameGraph& graph() { return *graph_; }
  // Host work of the last frame before the graph ran: triangle setup, or Embree ray casting.
  double lastSetupMs() const { return setupMs_; }

 private:
  void rebuild();
  Device& device_;
  std::vector<Camera> cameras_;
  const RobotModel& robot_;
  RasterOptions options_;
  bool keepMasks_;
  MaskSource source_;
  bool buildPyramids_;
  std::unique_ptr<EmbreeOcclusion> embree_;
  BufferPtr staticBuffer_;
  std::vector<RasterSetup> setups_;
  std::vector<RasterCapacity> capacity_;
  std::vector<QuadtreeLayout> layouts_;
  std::vector<QuadtreePyramid> pyramids_;
  std::vector<std::vector<uint8_t>> masks_;
  std::unique_ptr<FrameGraph> graph_;
  double setupMs_ = 0;
};

}  // namespace hg
