#pragma once
// Capsules (a segment swept by a sphere) are the exact geometry of the synthetic people: the
// renderer intersects rays with them and the ground truth classifies voxels against them with
// the same analytic definitions, so "occupied" means the same thing in images and in space.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "engine/geometry.h"

namespace hg {

struct Capsule {
  Eigen::Vector3d a = Eigen::Vector3d::Zero(), b = Eigen::Vector3d::Zero();
  double radius = 0;
};

// Distance from p to the segment ab.
double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b);

// Exact minimum distance between the segment ab and an axis-aligned box (0 if they touch).
// The squared point-box distance along the segment is piecewise quadratic between the
// parameters where the point crosses a slab plane; each piece is minimized in closed form.
double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box3& box);

// Nearest ray parameter t in (tMin, tMax) where origin + t * dir (dir unit length) enters the
// capsule, or a negative value when the ray misses it in that interval.
double intersectCapsule(const Capsule& c, const Eigen::Vector3d& origin, const Eigen::Vector3d& dir,
                        double tMin, double tMax);

enum class Coverage : uint8_t { Outside = 0, Partial = 1, Inside = 2 };

// How a closed box relates to a set of capsules: Inside when every point of the box lies in
// one capsule (capsules are convex, so all eight corners inside one capsule suffices; a box
// covered only by the union of several counts as Partial, the conservative side), Outside
// when no capsule reaches the box.
Coverage classifyBox(const Box3& box, const std::vector<Capsule>& capsules);

// Ground-truth occupancy of a regular grid of n^3 voxels over `bounds`: a voxel is occupied when
// any capsule intersects it (touching counts). Bit i of the result is voxel
// x + n * (y + n * z). Built top-down: a node entirely outside or inside is decided at once, so
// cost follows the surface area, not n^3.
struct OccupancyGrid {
  uint32_t n = 0;
  Box3 bounds;
  std::vector<uint64_t> bits;
  bool occupied(uint32_t x, uint32_t y, uint32_t z) const {
    const uint64_t i = x + uint64_t(n) * (y + uint64_t(n) * z);
    return (bits[i >> 6] >> (i & 63)) & 1;
  }
  uint64_t count() const;
  Box3 voxel(uint32_t x, uint32_t y, uint32_t z) const;
  // Calls f(x, y, z) for every occupied voxel, skipping empty words of 64.
  template <class F>
  void forEachOccupied(F&& f) const {
    const uint64_t nn = n;
    for (size_t w = 0; w < bits.size(); ++w)
      for (uint64_t b = bits[w]; b; b &= b - 1) {
        const uint64_t i = w * 64 + uint64_t(__builtin_ctzll(b));
        f(uint32_t(i % nn), uint32_t(i / nn % nn), uint32_t(i / (nn * nn)));
      }
  }
};
OccupancyGrid groundTruthOccupancy(const std::vector<Capsule>& capsules, const Box3& bounds,
                                   uint32_t n);

}  // namespace hg
