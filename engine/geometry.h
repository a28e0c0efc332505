#pragma once
// Value types of the workcell's geometry that every layer shares.
#include <Eigen/Core>

namespace hg {

// An axis-aligned box [lo, hi] in metres: the cell, an octree node, a voxel.
struct Box3 {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();
};

// Child k of a box split in halves along every axis: bit 0 of k picks the upper half in x, bit 1
// in y, bit 2 in z (the octrees' octant order).
inline Box3 octant(const Box3& b, unsigned k) {
  const Eigen::Vector3d mid = 0.5 * (b.lo + b.hi);
  Box3 c;
  for (int a = 0; a < 3; ++a) {
    const bool upper = (k >> a) & 1;
    c.lo[a] = upper ? mid[a] : b.lo[a];
    c.hi[a] = upper ? b.hi[a] : mid[a];
  }
  return c;
}

}  // namespace hg
