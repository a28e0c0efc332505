#include "host/reconstruct/octree_update.h"

#include <chrono>
#include <cmath>

#include "engine/error.h"

namespace hg {

namespace {

OctreeGrid makeGrid(const Box3& cell, uint32_t maxDepth, int unknownDepth) {
  OctreeGrid g;
  g.lo = cell.lo;
  g.hi = cell.hi;
  g.maxDepth = maxDepth;
  g.unknownDepth = unknownDepth < 0 ? (maxDepth > 2 ? maxDepth - 2 : maxDepth) : uint32_t(unknownDepth);
  return g;
}

OctreeStaticNodes staticNodes(const StaticOcclusion* statics) {
  OctreeStaticNodes out;
  if (!statics) return out;
  out.reserve(statics->nodes().size() * 3);
  for (const StaticOcclusionNode& n : statics->nodes()) {
    out.push_back(n.firstChild);
    out.push_back(n.partial);
    out.push_back(n.full);
  }
  return out;
}

}  // namespace

OctreeUpdate::OctreeUpdate(Device& device, std::vector<Camera> cameras, const Box3& cell, uint32_t maxDepth,
                           const StaticOcclusion* statics, int unknownDepth)
    : cameras_(std::move(cameras)),
      root_(cell),
      grid_(makeGrid(cell, maxDepth, unknownDepth)),
      inputs_(cameras_, grid_) {
  grid_ = inputs_.grid();
  if (statics) {
    if (statics->cameraCount() != cameras_.size())
      throw InputError("static occlusion was built for " + std::to_string(statics->cameraCount()) + " cameras, not " +
                       std::to_string(cameras_.size()));
    if ((statics->cell().lo - cell.lo).norm() > 1e-9 || (statics->cell().hi - cell.hi).norm() > 1e-9)
      throw InputError("static occlusion was built for another cell");
  }
  kernels_ = std::make_unique<OctreeKernels>(device, inputs_, staticNodes(statics));
  present_.assign(cameras_.size(), 0);
}

Box3 OctreeUpdate::box(uint32_t d, uint32_t x, uint32_t y, uint32_t z) const {
  const Eigen::Vector3d size = (root_.hi - root_.lo) / double(1u << d);
  Box3 b;
  b.lo = root_.lo + Eigen::Vector3d(x * size.x(), y * size.y(), z * size.z());
  b.hi = b.lo + size;
  return b;
}

const OctreeStats& OctreeUpdate::run(const std::vector<OctreeCameraInput>& inputs, bool force) {
  if (inputs.size() != cameras_.size())
    throw InputError("octree update: " + std::to_string(inputs.size()) + " camera inputs for " +
                     std::to_string(cameras_.size()) + " cameras");
  const auto t0 = std::chrono::steady_clock::now();
  stats_ = OctreeStats{};
  // A camera that comes or goes changes what every node it sees may be, and so does a robot mask
  // that comes or goes (its pixels' change flags say nothing then): check everything.
  bool presenceChanged = first_;
  for (uint32_t c = 0; c < cameras_.size(); ++c) {
    const uint8_t p = (inputs[c].silhouette ? 1 : 0) | (inputs[c].silhouette && inputs[c].robot ? 2 : 0);
    if (p != present_[c]) presenceChanged = true;
    present_[c] = p;
    inputs_.set(c, inputs[c].silhouette, inputs[c].robot);
  }
  first_ = false;
  tree_ = kernels_->run(inputs_, force || presenceChanged);
  const std::span<const uint32_t> tree = tree_;
  stats_.deviceMs = kernels_->deviceMs();
  // The levels' counts from the header (octree.scan sums them on the device).
  stats_.nodes = octreeNodeCount(tree);
  const Eigen::Vector3d cell = root_.hi - root_.lo;
  for (uint32_t d = 0; d <= grid_.maxDepth; ++d) {
    const uint32_t* s = &tree[HG_OCT_H_STATS + HG_OCT_STAT_WORDS * d];
    const double volume = cell.prod() / double(uint64_t(1) << (3 * d));
    stats_.visited += s[HG_OCT_S_CHECKED];
    stats_.kept += s[HG_OCT_S_KEPT];
    stats_.changed += s[HG_OCT_S_CHANGED];
    stats_.leaves += s[HG_OCT_S_LEAVES];
    stats_.occupiedLeaves += s[HG_OCT_S_OCCUPIED];
    stats_.unknownLeaves += s[HG_OCT_S_UNKNOWN];
    stats_.occupiedVolume += volume * s[HG_OCT_S_OCCUPIED];
    stats_.unknownVolume += volume * s[HG_OCT_S_UNKNOWN];
  }
  stats_.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  return stats_;
}

const OctreeStats& OctreeUpdate::update(const std::vector<OctreeCameraInput>& inputs) { return run(inputs, false); }
const OctreeStats& OctreeUpdate::rebuild(const std::vector<OctreeCameraInput>& inputs) { return run(inputs, true); }

OctState OctreeUpdate::stateAt(const Eigen::Vector3d& p) const {
  if ((p.array() < root_.lo.array()).any() || (p.array() >= root_.hi.array()).any()) return OctState::Unknown;
  Box3 b = root_;
  uint32_t n = 0;
  while (const uint32_t first = node(n).firstChild) {
    const Eigen::Vector3d mid = 0.5 * (b.lo + b.hi);
    const uint32_t k = (p.x() >= mid.x() ? 1 : 0) | (p.y() >= mid.y() ? 2 : 0) | (p.z() >= mid.z() ? 4 : 0);
    for (int a = 0; a < 3; ++a) (k >> a & 1 ? b.lo[a] : b.hi[a]) = mid[a];
    n = first + k;
  }
  return node(n).state;
}

}  // namespace hg
