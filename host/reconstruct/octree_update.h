#pragma once
// The server's octree of dynamic obstacles (paper 000 section 2.2.2), updated top-down and
// incrementally from every camera's silhouette and robot-occlusion quadtrees on a device: the
// octree kernel family (kernels/octree/octree.h states the rules) level by level on a node pool
// updated in place, and the pool read after each frame for the host's queries and exports (in
// place on the CPU backend, downloaded elsewhere).
//
// Incremental: a node whose touched pixels hold no changed pixel in any camera's silhouette or
// robot pyramid (and whose cameras kept their presence) keeps its state and subtree unchecked.
// A camera, or its robot mask, that comes or goes makes the next frame check every node.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/occlusion/static_occlusion.h"
#include "host/synth/capsule.h"
#include "kernels/octree/octree.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/raster/raster.h"

namespace hg {

// Occupied: some camera sees foreground over the node and none sees it free. Unknown: no camera
// could judge it (out of view, behind the arm or a static obstacle): not free either.
enum class OctState : uint8_t { Free = 0, Occupied = 1, Mixed = 2, Unknown = 3 };

struct OctNode {
  uint32_t firstChild = 0;  // 8 consecutive children; 0 for a leaf
  OctState state = OctState::Unknown;
};

// How the robot masks that feed the octree are rendered: conservative coverage grown by one
// pixel. The part of a person visible beside the arm can be thinner than a pixel; a pixel-centre
// silhouette (even grown by a pixel, the neighbour being the arm) misses it, and the background
// pixel it falls in would free the space. So background next to the arm is not trusted.
inline RasterOptions octreeRobotMaskOptions() {
  RasterOptions o;
  o.coverage = RasterCoverage::Conservative;
  o.dilation = 1;
  return o;
}

// One camera's inputs for a frame; silhouette null = no frame this cycle (the camera abstains).
struct OctreeCameraInput {
  const QuadtreePyramid* silhouette = nullptr;
  const QuadtreePyramid* robot = nullptr;  // null: no robot in view
};

struct OctreeStats {
  uint64_t visited = 0;     // nodes whose votes were taken this frame
  uint64_t changed = 0;     // nodes whose state changed
  uint64_t kept = 0;        // subtrees kept without a check (no changed pixel under them)
  uint64_t leaves = 0, occupiedLeaves = 0, unknownLeaves = 0, nodes = 0;
  double occupiedVolume = 0, unknownVolume = 0;  // m^3
  double ms = 0;        // the whole update on the host's clock: uploads, levels, download
  double deviceMs = 0;  // the levels' passes on the device's clock
};

class OctreeUpdate {
 public:
  // The root is the cell itself, split in halves along every axis like the static occlusion
  // octree (2^maxDepth cells per axis). `statics` (may be null) must cover the same cell.
  // unknownDepth < 0: maxDepth - 2 (see octree.h).
  OctreeUpdate(Device& device, std::vector<Camera> cameras, const Box3& cell, uint32_t maxDepth,
               const StaticOcclusion* statics = nullptr, int unknownDepth = -1);

  // One frame: inputs[c] for every camera.
  const OctreeStats& update(const std::vector<OctreeCameraInput>& inputs);
  // The same frame with every node checked (the full re-evaluation the incremental update is
  // measured against); the tree and the next incremental frame are as after update().
  const OctreeStats& rebuild(const std::vector<OctreeCameraInput>& inputs);

  // Node n of the current tree (0 is the root; nothing is known before the first frame). The
  // tree is the kernels' own, valid until the next frame.
  OctNode node(uint32_t n) const {
    if (tree_.empty()) return {};
    return {octreeChild(tree_, n), OctState(octreeState(tree_, n))};
  }
  const OctreeStats& stats() const { return stats_; }
  uint32_t maxDepth() const { return grid_.maxDepth; }
  uint32_t unknownDepth() const { return grid_.unknownDepth; }
  const Box3& root() const { return root_; }
  OctreeKernels& kernels() { return *kernels_; }

  // The state of the leaf holding point p (Unknown outside the cell).
  OctState stateAt(const Eigen::Vector3d& p) const;
  // Calls f(box, depth) for every occupied leaf.
  template <class F>
  void forEachOccupiedLeaf(F&& f) const {
    walk(0, 0, 0, 0, 0, [&](uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z) {
      const OctNode node = this->node(n);
      if (node.firstChild == 0 && node.state == OctState::Occupied) f(box(d, x, y, z), d);
    });
  }
  Box3 box(uint32_t depth, uint32_t x, uint32_t y, uint32_t z) const;

 private:
  const OctreeStats& run(const std::vector<OctreeCameraInput>& inputs, bool force);
  template <class F>
  void walk(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z, F&& f) const {
    f(n, d, x, y, z);
    if (const uint32_t c = node(n).firstChild)
      for (uint32_t i = 0; i < 8; ++i)
        walk(c + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2), f);
  }

  std::vector<Camera> cameras_;
  Box3 root_;
  OctreeGrid grid_;
  OctreeInputs inputs_;
  std::unique_ptr<OctreeKernels> kernels_;
  std::span<const uint32_t> tree_;
  std::vector<uint8_t> present_;  // per camera last cycle: 1 a frame, 2 a robot mask
  bool first_ = true;
  OctreeStats stats_;
};

}  // namespace hg
