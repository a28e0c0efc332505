#include "host/synth/capsule.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>

#include "engine/error.h"

namespace hg {

double pointSegmentDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                            const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).norm();
}

namespace {

double pointBoxDistance2(const Eigen::Vector3d& p, const Box3& box) {
  double d2 = 0;
  for (int i = 0; i < 3; ++i) {
    const double e = std::max({box.lo[i] - p[i], 0.0, p[i] - box.hi[i]});
    d2 += e * e;
  }
  return d2;
}

}  // namespace

double segmentBoxDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Box3& box) {
  const Eigen::Vector3d d = b - a;
  std::array<double, 8> ts{};
  int nt = 0;
  ts[nt++] = 0;
  ts[nt++] = 1;
  for (int i = 0; i < 3; ++i) {
    if (d[i] == 0) continue;
    for (double plane : {box.lo[i], box.hi[i]}) {
      const double t = (plane - a[i]) / d[i];
      if (t > 0 && t < 1) ts[nt++] = t;
    }
  }
  // At most eight values: an insertion sort (std::sort here trips GCC 12's -Warray-bounds).
  for (int i = 1; i < nt; ++i)
    for (int k = i; k > 0 && ts[k] < ts[k - 1]; --k) std::swap(ts[k], ts[k - 1]);
  double best = std::min(pointBoxDistance2(a, box), pointBoxDistance2(b, box));
  for (int k = 0; k + 1 < nt; ++k) {
    const double t0 = ts[k], t1 = ts[k + 1];
    if (t1 <= t0) continue;
    // On this piece every axis stays below, inside or above its slab: the squared distance is
    // one quadratic A t^2 + B t + C.
    const double tm = 0.5 * (t0 + t1);
    double A = 0, B = 0;
    for (int i = 0; i < 3; ++i) {
      const double pi = a[i] + tm * d[i];
      double off;  // p_i(t) - plane = (a_i - plane) + t d_i
      if (pi < box.lo[i]) off = a[i] - box.lo[i];
      else if (pi > box.hi[i]) off = a[i] - box.hi[i];
      else continue;
      A += d[i] * d[i];
      B += 2 * d[i] * off;
    }
    const double t = A > 0 ? std::clamp(-B / (2 * A), t0, t1) : t0;
    best = std::min(best, pointBoxDistance2(a + t * d, box));
  }
  return std::sqrt(best);
}

double intersectCapsule(const Capsule& c, const Eigen::Vector3d& ro, const Eigen::Vector3d& rd,
                        double tMin, double tMax) {
  const double r2 = c.radius * c.radius;
  const Eigen::Vector3d ba = c.b - c.a, oa = ro - c.a;
  const double baba = ba.dot(ba), bard = ba.dot(rd), baoa = ba.dot(oa);
  double best = -1;
  auto consider = [&](double t) {
    if (t > tMin && t < tMax && (best < 0 || t < best)) best = t;
  };
  // The side of the swept cylinder, where the hit projects inside the segment.
  const double A = baba - bard * bard;
  if (baba > 0 && A > 1e-12 * baba) {
    const double B = baba * rd.dot(oa) - baoa * bard;
    const double C = baba * oa.dot(oa) - baoa * baoa - r2 * baba;
    const double h = B * B - A * C;
    if (h >= 0) {
      const double t = (-B - std::sqrt(h)) / A;
      const double y = baoa + t * bard;
      if (y > 0 && y < baba) consider(t);
    }
  }
  // The two end spheres; the nearest entry over all three surfaces is the capsule's entry.
  for (const Eigen::Vector3d* centre : {&c.a, &c.b}) {
    const Eigen::Vector3d oc = ro - *centre;
    const double B = rd.dot(oc), C = oc.dot(oc) - r2;
    const double h = B * B - C;
    if (h >= 0) consider(-B - std::sqrt(h));
  }
  return best;
}

Coverage classifyBox(const Box3& box, const std::vector<Capsule>& capsules) {
  Coverage result = Coverage::Outside;
  for (const Capsule& c : capsules) {
    if (segmentBoxDistance(c.a, c.b, box) > c.radius) continue;
    bool allInside = true;
    for (int k = 0; k < 8 && allInside; ++k) {
      const Eigen::Vector3d p((k & 1) ? box.hi.x() : box.lo.x(), (k & 2) ? box.hi.y() : box.lo.y(),
                              (k & 4) ? box.hi.z() : box.lo.z());
      allInside = pointSegmentDistance(p, c.a, c.b) <= c.radius;
    }
    if (allInside) return Coverage::Inside;
    result = Coverage::Partial;
  }
  return result;
}

uint64_t OccupancyGrid::count() const {
  uint64_t n = 0;
  for (uint64_t w : bits) n += std::popcount(w);
  return n;
}

Box3 OccupancyGrid::voxel(uint32_t x, uint32_t y, uint32_t z) const {
  const Eigen::Vector3d size = (bounds.hi - bounds.lo) / double(n);
  const Eigen::Vector3d lo = bounds.lo + size.cwiseProduct(Eigen::Vector3d(x, y, z));
  return {lo, lo + size};
}

namespace {

struct GridBuilder {
  OccupancyGrid& g;
  Eigen::Vector3d voxelSize;

  Box3 boxOf(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi) const {
    Box3 b;
    for (int i = 0; i < 3; ++i) {
      b.lo[i] = g.bounds.lo[i] + voxelSize[i] * lo[i];
      b.hi[i] = g.bounds.lo[i] + voxelSize[i] * hi[i];
    }
    return b;
  }

  void fill(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi) {
    for (uint32_t z = lo[2]; z < hi[2]; ++z)
      for (uint32_t y = lo[1]; y < hi[1]; ++y)
        for (uint32_t x = lo[0]; x < hi[0]; ++x) {
          const uint64_t i = x + uint64_t(g.n) * (y + uint64_t(g.n) * z);
          g.bits[i >> 6] |= uint64_t(1) << (i & 63);
        }
  }

  void visit(const std::array<uint32_t, 3>& lo, const std::array<uint32_t, 3>& hi,
             const std::vector<Capsule>& parent) {
    const Box3 box = boxOf(lo, hi);
    std::vector<Capsule> near;
    for (const Capsule& c : parent)
      if (segmentBoxDistance(c.a, c.b, box) <= c.radius) near.push_back(c);
    if (near.empty()) return;
    int axis = 0;
    for (int i = 1; i < 3; ++i)
      if (hi[i] - lo[i] > hi[axis] - lo[axis]) axis = i;
    if (hi[axis] - lo[axis] == 1 || classifyBox(box, near) == Coverage::Inside) {
      fill(lo, hi);  // a single voxel that a capsule touches, or a block inside one
      return;
    }
    const uint32_t mid = lo[axis] + (hi[axis] - lo[axis]) / 2;
    std::array<uint32_t, 3> hi0 = hi, lo1 = lo;
    hi0[axis] = mid;
    lo1[axis] = mid;
    visit(lo, hi0, near);
    visit(lo1, hi, near);
  }
};

}  // namespace

OccupancyGrid groundTruthOccupancy(const std::vector<Capsule>& capsules, const Box3& bounds,
                                   uint32_t n) {
  if (n == 0 || n > 4096) throw InputError("occupancy grid resolution must lie in [1, 4096]");
  OccupancyGrid g;
  g.n = n;
  g.bounds = bounds;
  g.bits.assign((uint64_t(n) * n * n + 63) / 64, 0);
  GridBuilder builder{g, (bounds.hi - bounds.lo) / double(n)};
  builder.visit({0, 0, 0}, {n, n, n}, capsules);
  return g;
}

}  // namespace hg
