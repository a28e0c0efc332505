#pragma once
// Host API of the distance family: minimum distances from a serial arm, in many poses at once,
// to obstacle boxes (an octree's leaves) and triangles (static B-Reps), on any backend. The
// planners check an edge as a batch of poses; the kernel runs each pose's forward kinematics and
// rebuilds the robot's hierarchy at it on the device.
//
// What a result means. distance <= the true distance between the robot's triangles at that
// pose (exact kinematics, in double) and the obstacles (octree boxes, less octreeOffset; B-Rep
// triangles), and distance >= that less 2 * slack (the measured gap is far below it; see the
// conformance cases and bench/README.md). slack = 8e-6 m * max(1 m, M), M the largest
// coordinate magnitude of the scene (obstacles, base, the arm's reach): float keeps 24 bits,
// so a coordinate near M carries 6e-8 M of rounding; the forward kinematics chains some tens of
// roundings (each joint's rotation and translation, the vertex transform), the primitive
// distances a few more, and 8e-6 M covers 100 of them. Distances are cut off: nothing closer
// than `cutoff` reports cutoff itself (pair none), all the speed heuristic needs.
//
// Integer words (the closest pair) may differ between backends where two pairs tie within the
// float rounding: the conformance suite checks the distance within the slack and that the pair
// named is that close.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "distance/distance_params.h"
#include "engine/device.h"
#include "engine/frame_graph.h"

namespace hg {

// The robot as the kernel reads it (distance_params.h, buffer 0), in float.
struct DistanceRobotData {
  struct Joint {
    float a = 0, d = 0, cosAlpha = 1, sinAlpha = 0, thetaOffset = 0;
  };
  std::vector<Joint> joints;
  std::array<float, 12> base{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};  // frame 0, 3x4 row-major
  struct Vertex {
    float x = 0, y = 0, z = 0;
    uint32_t link = 1;  // 1..dof: the frame it moves with
  };
  std::vector<Vertex> vertices;
  std::vector<std::array<uint32_t, 3>> triangles;
  // (first, info) as in distance_params.h: node 0 the root, children consecutive and after their
  // parent, leaves HG_DIST_LEAF | the count of their consecutive triangles.
  std::vector<std::array<uint32_t, 2>> nodes;
};

// The obstacles (buffer 1): octree nodes first (root 0), then the B-Reps' (root brepRoot).
struct DistanceObstacleNode {
  float lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};  // rounded outwards from the exact box
  uint32_t first = 0, info = 0;                // distance_params.h
};
struct DistanceObstacleData {
  std::vector<DistanceObstacleNode> nodes;
  bool octree = false, breps = false;  // which roots exist
  uint32_t brepRoot = 0;
  std::vector<std::array<float, 9>> brepTriangles;
  float octreeOffset = 0;  // metres, >= 0
  // Largest |coordinate| of the exact obstacles (the slack's M).
  double extent = 0;
};

// Both packed into the kernel's words, with the parameters every dispatch shares.
struct DistanceScene {
  std::vector<uint32_t> robot, obstacles;
  DistanceParams params{};  // poseBase, poseCount and cutoff are set per dispatch
  uint32_t dof = 0;
  uint32_t robotTriangles = 0, obstacleNodes = 0, brepTriangles = 0;
  float slack() const { return params.slack; }
};
// Throws InputError for a malformed robot or obstacles (an index out of range, a node with more
// than 8 children or whose children do not follow it, more than HG_DIST_MAX_DOF joints).
DistanceScene packDistanceScene(const DistanceRobotData& robot, const DistanceObstacleData& obstacles);

struct DistanceKernelResult {
  float distance = 0;
  uint32_t robotTriangle = HG_DIST_NONE, obstacle = HG_DIST_NONE, status = 0;
  bool none() const { return robotTriangle == HG_DIST_NONE; }
  uint32_t nodePairs() const { return status & HG_DIST_PAIRS_MASK; }
  // The work budget ended the traversal: distance is still safe, maybe loose.
  bool cutShort() const { return (status & HG_DIST_CUT_SHORT) != 0; }
  // The driver ended loops early: distance is 0 (safe, useless).
  bool loopsCut() const { return (status & HG_DIST_LOOPS_CUT) != 0; }
  bool brep() const { return !none() && (obstacle & HG_DIST_BREP) != 0; }
  uint32_t obstacleIndex() const { return obstacle & ~HG_DIST_BREP; }
};

// The whole family on the host through the CPU reference (the specification), one thread.
// poses: count x dof joint values.
std::vector<DistanceKernelResult> distanceReference(const DistanceScene& scene, std::span<const float> poses,
                                                    float cutoff);

// The work budget (distance_core.h) under which Mesa's llvmpipe, which ends all of an
// invocation's loops after 65535 iterations in all, still runs the traversal to its end or to
// its own stop: half of what is left after the scene's fixed loops (forward kinematics, refit),
// since a SIMD group's lockstep pops and its lanes' serial inner loops each count against it.
uint32_t llvmpipeLoopBudget(const DistanceScene& scene);

// Runs batches of poses on a device through a frame graph (upload the poses, distance.poses in
// dispatches of `chunk` poses, each with its own scratch, download the results). The scene's
// buffers are uploaded once.
class DistanceBatchKernel {
 public:
  // `scene` must outlive the kernel (it is read on every run). On llvmpipe the traversal runs
  // under llvmpipeLoopBudget(scene), elsewhere without a budget.
  DistanceBatchKernel(Device& device, const DistanceScene& scene, uint32_t chunk = 8192);
  ~DistanceBatchKernel();
  // cutoff in metres (> 0). Throws InputError for a pose count that is not a multiple of dof.
  void run(std::span<const float> poses, float cutoff, std::vector<DistanceKernelResult>& out);
  FrameGraph& graph() { return *graph_; }
  Device& device() { return device_; }

 private:
  void rebuild(size_t capacity);
  Device& device_;
  const DistanceScene& scene_;
  uint32_t chunk_;
  uint32_t budget_ = 0;
  BufferPtr robot_, obstacles_;
  size_t capacity_ = 0;  // poses the graph's buffers hold
  std::unique_ptr<FrameGraph> graph_;
  std::span<const float> poses_;
  float cutoff_ = 0;
  std::vector<uint32_t> words_;
};

}  // namespace hg
