#include "host/reconstruct/octree_update.h"

#include <chrono>

#include "engine/error.h"

namespace hg {

OctreeGrid octreeGrid(const Box3& cell, uint32_t maxDepth, int unknownDepth, uint32_t freeVotes, bool freeMajority,
                      uint32_t nodeBudget) {
  OctreeGrid g;
  g.lo = cell.lo;
  g.hi = cell.hi;
  g.maxDepth = maxDepth;
  g.unknownDepth = unknownDepth < 0 ? (maxDepth > 2 ? maxDepth - 2 : maxDepth) : uint32_t(unknownDepth);
  if (freeVotes < 1) throw InputError("octree: a node needs at least one free vote");
  g.freeVotes = freeVotes;
  g.freeMajority = freeMajority;
  g.nodeBudget = nodeBudget;
  return g;
}

OctreeStaticNodes octreeStaticNodes(const StaticOcclusion* statics, size_t cameras, const Box3& cell) {
  OctreeStaticNodes out;
  if (!statics) return out;
  if (statics->cameraCount() != cameras)
    throw InputError("static occlusion was built for " + std::to_string(statics->cameraCount()) + " cameras, not " +
                     std::to_string(cameras));
  if ((statics->cell().lo - cell.lo).norm() > 1e-9 || (statics->cell().hi - cell.hi).norm() > 1e-9)
    throw InputError("static occlusion was built for another cell");
  out.reserve(statics->nodes().size() * 3);
  for (const StaticOcclusionNode& n : statics->nodes()) {
    out.push_back(n.firstChild);
    out.push_back(n.partial);
    out.push_back(n.full);
  }
  return out;
}

OctreeUpdate::OctreeUpdate(Device& device, std::vector<Camera> cameras, const Box3& cell, uint32_t maxDepth,
                           const StaticOcclusion* statics, int unknownDepth)
    : root_(cell), inputs_(cameras, octreeGrid(cell, maxDepth, unknownDepth)) {
  kernels_ = std::make_unique<OctreeKernels>(device, inputs_, octreeStaticNodes(statics, cameras.size(), cell));
  view_ = OctreeView({}, root_, inputs_.grid().maxDepth, inputs_.grid().unknownDepth);
}

const OctreeStats& OctreeUpdate::run(const std::vector<OctreeCameraInput>& inputs, bool force) {
  if (inputs.size() != inputs_.cameraCount())
    throw InputError("octree update: " + std::to_string(inputs.size()) + " camera inputs for " +
                     std::to_string(inputs_.cameraCount()) + " cameras");
  const auto t0 = std::chrono::steady_clock::now();
  for (uint32_t c = 0; c < inputs_.cameraCount(); ++c) inputs_.set(c, inputs[c].silhouette, inputs[c].robot);
  const bool presenceChanged = presence_.changed(inputs_);
  view_ = OctreeView(kernels_->run(inputs_, force || presenceChanged), root_, inputs_.grid().maxDepth,
                     inputs_.grid().unknownDepth);
  stats_ = view_.stats();
  stats_.deviceMs = kernels_->deviceMs();
  stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats_;
}

const OctreeStats& OctreeUpdate::update(const std::vector<OctreeCameraInput>& inputs) { return run(inputs, false); }
const OctreeStats& OctreeUpdate::rebuild(const std::vector<OctreeCameraInput>& inputs) { return run(inputs, true); }

}  // namespace hg
