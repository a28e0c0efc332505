#pragma once
// The octree stage on its own (paper 000 section 2.2.2): the octree kernel family over
// silhouette and robot pyramids the host already holds, frame after frame, with its statistics
// and a view of the tree. The octree's own benchmarks and tests drive it; a whole
// reconstruction frame (robot masks rendered and built into pyramids on the device, then the
// octree, in one frame graph) is host/server's Server::step.
//
// Incremental: a node whose touched pixels hold no changed pixel in any camera's silhouette or
// robot pyramid (and whose cameras kept their presence) keeps its state and subtree unchecked.
// A camera, or its robot mask, that comes or goes makes the next frame check every node.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/camera.h"
#include "engine/geometry.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octree_view.h"
#include "kernels/octree/octree.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {

// One camera's inputs for a frame; silhouette null = no frame this cycle (the camera abstains).
struct OctreeCameraInput {
  const QuadtreePyramid* silhouette = nullptr;
  const QuadtreePyramid* robot = nullptr;  // null: no robot in view
};

// The grid of an octree over `cell` (unknownDepth < 0: maxDepth - 2, see octree.h).
OctreeGrid octreeGrid(const Box3& cell, uint32_t maxDepth, int unknownDepth, uint32_t freeVotes = 1,
                      bool freeMajority = false, uint32_t nodeBudget = 0);
// The static occlusion octree's nodes as the kernels read them (empty for none); throws
// InputError when it was built for another rig or cell.
OctreeStaticNodes octreeStaticNodes(const StaticOcclusion* statics, size_t cameras, const Box3& cell);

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

  // The current tree, valid until the next frame (the kernels' own on a host-memory device).
  const OctreeView& view() const { return view_; }
  const OctreeStats& stats() const { return stats_; }

 private:
  const OctreeStats& run(const std::vector<OctreeCameraInput>& inputs, bool force);

  Box3 root_;
  OctreeInputs inputs_;
  std::unique_ptr<OctreeKernels> kernels_;
  OctreePresence presence_;
  OctreeView view_;
  OctreeStats stats_;
};

}  // namespace hg
