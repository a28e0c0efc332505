#include "host/reconstruct/octree_accuracy.h"

#include <cmath>
#include <stdexcept>

namespace hg {

OctreeAccuracy octreeAccuracy(const OctreeView& octree, const OccupancyGrid& truth) {
  OctreeAccuracy a;
  const uint32_t D = octree.maxDepth();
  if (truth.n != (1u << D)) throw std::logic_error("octreeAccuracy: grid resolution differs from the octree's");
  const Eigen::Vector3d s = (octree.root().hi - octree.root().lo) / double(truth.n);
  a.voxelVolume = s.x() * s.y() * s.z();
  a.truth = truth.count();
  octree.forEachOccupiedLeaf([&](const Box3& b, uint32_t d) {
    const uint32_t span = 1u << (D - d);
    const Eigen::Vector3d rel = (b.lo - octree.root().lo).cwiseQuotient(s);
    const uint32_t x0 = uint32_t(std::lround(rel.x())), y0 = uint32_t(std::lround(rel.y())), z0 = uint32_t(std::lround(rel.z()));
    a.occupied += uint64_t(span) * span * span;
    for (uint32_t z = z0; z < z0 + span; ++z)
      for (uint32_t y = y0; y < y0 + span; ++y)
        for (uint32_t x = x0; x < x0 + span; ++x) a.truthOccupied += truth.occupied(x, y, z);
  });
  truth.forEachOccupied([&](uint32_t x, uint32_t y, uint32_t z) {
    const Box3 v = truth.voxel(x, y, z);
    a.truthFree += octree.stateAt(0.5 * (v.lo + v.hi)) == OctState::Free;
  });
  return a;
}

}  // namespace hg
