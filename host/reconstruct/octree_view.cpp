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
  return node(leafAt(p)).state;
}

uint32_t OctreeView::leafAt(const Eigen::Vector3d& p, Box3* box, uint32_t* depth) const {
  Box3 b = root_;
  uint32_t n = 0, d = 0;
  while (const uint32_t first = node(n).firstChild) {
    const Eigen::Vector3d mid = 0.5 * (b.lo + b.hi);
    const uint32_t k = (p.x() >= mid.x() ? 1 : 0) | (p.y() >= mid.y() ? 2 : 0) | (p.z() >= mid.z() ? 4 : 0);
    b = octant(b, k);
    n = first + k;
    ++d;
  }
  if (box) *box = b;
  if (depth) *depth = d;
  return n;
}

OctreeStats OctreeView::stats() const {
  OctreeStats s;
  if (tree_.empty()) return s;
  const OctreeTreeHeader h = octreeHeader(tree_);
  s.nodes = h.nodes;
  s.coarseDepth = h.coarse;
  const Eigen::Vector3d cell = root_.hi - root_.lo;
  for (uint32_t d = 0; d <= maxDepth_; ++d) {
    const OctreeLevelStats& c = h.levels[d];
    const double volume = cell.prod() / double(uint64_t(1) << (3 * d));
    s.visited += c.checked;
    s.kept += c.kept;
    s.changed += c.changed;
    s.leaves += c.leaves;
    s.occupiedLeaves += c.occupied;
    s.unknownLeaves += c.unknown;
    s.occupiedVolume += volume * c.occupied;
    s.unknownVolume += volume * c.unknown;
  }
  return s;
}

}  // namespace hg
