#include "host/reconstruct/octree_view.h"

namespace hg {

Box3 OctreeView::box(uint32_t d, uint32_t x, uint32_t y, uint32_t z) const {
  const Eigen::Vector3d size = (root_.hi - root_.lo) / double(1u << d);
  Box3 b;
  b.lo = root_.lo + Eigen::Vector3d(x * size.x(), y * size.y(), z * size.z());
  b.hi = b.lo + size;
  return b;
}

OctState OctreeView::stateAt(const Eigen::Vector3d& p) const {
  if ((p.array() < root_.lo.array()).any() || (p.array() >= root_.hi.array()).any()) return OctState::Unknown;
  Box3 b = root_;
  uint32_t n = 0;
  while (const uint32_t first = node(n).firstChild) {
    const Eigen::Vector3d mid = 0.5 * (b.lo + b.hi);
    const uint32_t k = (p.x() >= mid.x() ? 1 : 0) | (p.y() >= mid.y() ? 2 : 0) | (p.z() >= mid.z() ? 4 : 0);
    b = octant(b, k);
    n = first + k;
  }
  return node(n).state;
}

OctreeStats OctreeView::stats() const {
  OctreeStats s;
  if (tree_.empty()) return s;
  s.nodes = octreeNodeCount(tree_);
  const Eigen::Vector3d cell = root_.hi - root_.lo;
  for (uint32_t d = 0; d <= maxDepth_; ++d) {
    const uint32_t* c = &tree_[HG_OCT_H_STATS + HG_OCT_STAT_WORDS * d];
    const double volume = cell.prod() / double(uint64_t(1) << (3 * d));
    s.visited += c[HG_OCT_S_CHECKED];
    s.kept += c[HG_OCT_S_KEPT];
    s.changed += c[HG_OCT_S_CHANGED];
    s.leaves += c[HG_OCT_S_LEAVES];
    s.occupiedLeaves += c[HG_OCT_S_OCCUPIED];
    s.unknownLeaves += c[HG_OCT_S_UNKNOWN];
    s.occupiedVolume += volume * c[HG_OCT_S_OCCUPIED];
    s.unknownVolume += volume * c[HG_OCT_S_UNKNOWN];
  }
  return s;
}

}  // namespace hg
