#pragma once
// The server of paper 000 section 2.2 as a library object: the CLI, the benchmarks, the tests
// and (later) the network front end drive a reconstruction frame through step().
//
// One frame is one frame graph, submitted once: the camera table and the cameras' silhouette
// pyramids are uploaded by one pass; per camera the robot's mesh at that camera's capture pose
// is rasterized into its occlusion mask (raster family), built into a pyramid with change flags
// (quadtree family) and merged into the octree's inputs on the device (octree.robot); then the
// octree's levels run as passes of the same graph (octree family), and where the tree is not in
// host memory it is downloaded at the end. Nothing goes device -> host -> device in between.
//
// The result is an immutable snapshot that readers (exports, planners, a viewer) may hold on
// any thread while later frames are computed.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/frame_graph.h"
#include "host/reconstruct/octree_view.h"
#include "host/server/frame_budget.h"
#include "host/server/workcell.h"
#include "kernels/octree/octree.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {

struct CameraFrame {
  // The camera node's pyramid for this cycle; null: no frame from this camera (it abstains).
  const QuadtreePyramid* silhouette = nullptr;
  double captureTime = 0;  // seconds
  // The robot's joints at the capture time: a silhouette taken at one arm pose and checked
  // against a mask rendered at another could free space the arm hid. Empty: the last pose
  // this camera was given.
  std::vector<double> q;
  // The pixels the camera node could not tell from background (CameraNode::abstentionPyramid);
  // null: it vouches for every background pixel.
  const QuadtreePyramid* abstain = nullptr;
};

struct FrameInputs {
  std::vector<CameraFrame> cameras;  // one per camera of the workcell, in its order
  // Check every node: the full re-evaluation the incremental update is measured against.
  bool fullUpdate = false;
};

struct ServerTimings {
  double stepMs = 0;         // step() on the host's clock, all of it
  double setupMs = 0;        // the robot's triangle setup on the host
  double deviceMs = 0;       // every pass of the frame on the device's clock
  double robotDeviceMs = 0;  // of it, the robot masks' raster, pyramids and merge
  double octreeDeviceMs = 0; // of it, the octree's levels
  double octreeCheckMs = 0;  // ... of which octree.check (projections and votes), octree.scan and
  double octreeScanMs = 0;   // octree.emit (the tree's bookkeeping)
  double octreeEmitMs = 0;
  double snapshotMs = 0;     // copying the tree into the snapshot
  uint32_t submits = 0;      // submissions of the frame graph (2 when the pool overflowed)
  uint32_t extraTransfers = 0;     // synchronous transfers besides them (a pool that grew, a tree past the estimate)
  uint32_t indirectReadbacks = 0;  // group counts the backend read back to the host (no native indirect dispatch)
  uint32_t nodeBudget = 0;         // the node budget the frame ran under (0: none)
};

class Reconstruction {
 public:
  Reconstruction(uint64_t frame, double captureTime, std::shared_ptr<const std::vector<uint32_t>> words,
                 const Box3& cell, uint32_t depth, uint32_t unknownDepth, const OctreeStats& stats,
                 const ServerTimings& timings)
      : frame_(frame), captureTime_(captureTime), words_(std::move(words)),
        view_(*words_, cell, depth, unknownDepth), stats_(stats), timings_(timings) {}

  uint64_t frame() const { return frame_; }           // 0 for the first step
  double captureTime() const { return captureTime_; }  // the latest capture time among the frame's cameras
  const OctreeView& octree() const { return view_; }
  const OctreeStats& stats() const { return stats_; }
  const ServerTimings& timings() const { return timings_; }

 private:
  uint64_t frame_;
  double captureTime_;
  std::shared_ptr<const std::vector<uint32_t>> words_;
  OctreeView view_;
  OctreeStats stats_;
  ServerTimings timings_;
};

class Server {
 public:
  // Throws InputError for a rig the octree cannot take (distorted cameras, too many, a static
  // occlusion octree built for another rig or cell, a bad depth).
  Server(Device& device, Workcell workcell);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // One frame. Throws InputError for inputs that do not fit the workcell (camera count,
  // pyramid sizes, joint counts, no robot pose yet).
  std::shared_ptr<const Reconstruction> step(const FrameInputs& inputs);

  const Workcell& workcell() const { return workcell_; }
  uint32_t unknownDepth() const { return inputs_.grid().unknownDepth; }
  FrameGraph& graph() { return *graph_; }

 private:
  struct RobotCamera;
  void rebuild();
  void setupRobot(const FrameInputs& inputs, bool& fits);
  std::shared_ptr<std::vector<uint32_t>> storage();

  Device& device_;
  Workcell workcell_;
  OctreeInputs inputs_;
  OctreePool pool_;
  OctreePresence presence_;
  bool hasRobot_;
  BufferPtr cameras_, pyramids_;
  std::vector<RobotCamera> robot_;
  std::vector<uint32_t> staging_;
  std::unique_ptr<FrameGraph> graph_;
  std::vector<std::shared_ptr<std::vector<uint32_t>>> storages_;
  std::unique_ptr<FrameBudget> frameBudget_;  // with Workcell::frameBudgetMs
  uint64_t frame_ = 0;
};

}  // namespace hg
