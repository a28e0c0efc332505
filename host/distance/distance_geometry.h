#pragma once
// Exact minimum distances between the leaf primitives of the distance queries (paper 000 section
// 2.3): robot triangles against octree leaf boxes and against the triangles of B-Rep faces, and
// the box-box lower bound the hierarchies are traversed with. Everything is in double; the robot's
// float vertices convert exactly. Each function returns the distance and the closest pair of
// points (on the first and on the second primitive); touching or intersecting primitives give 0.
//
// Why these feature pairs suffice: two disjoint convex polytopes attain their minimum distance at
// a vertex of one against the other (vertex-face, vertex-edge, vertex-vertex) or at an edge
// against an edge; an edge parallel to a face can always slide to one of those. So a disjoint
// pair needs only point-primitive and segment-segment distances, and an intersecting pair is
// caught by an overlap test first.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/geometry.h"

namespace hg {

using Vec3 = Eigen::Vector3d;

struct ClosestPair {
  double distance = 0;
  Vec3 a = Vec3::Zero(), b = Vec3::Zero();  // on the first and on the second primitive
};

struct Triangle3 {
  Vec3 v[3];
};

// The closest point of triangle t to p (degenerate triangles included: a segment or a point).
Vec3 closestPointOnTriangle(const Vec3& p, const Triangle3& t);
// The closest points of segments p0-p1 and q0-q1 (either may be a point): returns the squared
// distance, and the points in cp / cq.
double segmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, Vec3& cp, Vec3& cq);
// Whether segment p0-p1 meets triangle t (the point in `hit`); false for a degenerate triangle,
// whose contact the edge tests find.
bool segmentHitsTriangle(const Vec3& p0, const Vec3& p1, const Triangle3& t, Vec3& hit);

// `bound`: only distances below it matter; where none is, distance comes back +inf (the features
// that cannot beat it are skipped).
ClosestPair triangleTriangle(const Triangle3& s, const Triangle3& t,
                             double bound = std::numeric_limits<double>::infinity());
// Triangle against the solid box (a triangle inside the box is at distance 0).
ClosestPair triangleBox(const Triangle3& t, const Box3& box, double bound = std::numeric_limits<double>::infinity());
// Whether the triangle meets the solid box: the separating-axis test of Akenine-Moeller (box
// faces, the triangle's normal, and the nine edge cross products), exact up to double rounding.
bool triangleOverlapsBox(const Triangle3& t, const Box3& box);

// The distance between two boxes (0 when they overlap): a lower bound of the distance between
// anything inside them.
inline double boxBoxDistance(const Box3& a, const Box3& b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) {
    const double g = std::max(a.lo[i] - b.hi[i], b.lo[i] - a.hi[i]);
    if (g > 0) s += g * g;
  }
  return std::sqrt(s);
}
inline double pointBoxDistanceSquared(const Vec3& p, const Box3& b, Vec3* closest = nullptr) {
  const Vec3 c = p.cwiseMax(b.lo).cwiseMin(b.hi);
  if (closest) *closest = c;
  return (p - c).squaredNorm();
}

// A lower bound of the distance between a triangle and a box: the largest separation of the two
// along the triangle's normal and its three in-plane edge normals (projections onto a unit axis
// cannot be further apart than the sets are). 0 where they overlap on every such axis or the
// triangle is degenerate. The box's own axes are the caller's box-box bound.
double triangleBoxBound(const Triangle3& t, const Box3& b);
// The same over more axes, computed once for a triangle tested against many boxes: the normal,
// the in-plane edge normals and the nine edge-by-box-axis crosses, with the triangle's extent
// along each.
struct TriangleAxes {
  static constexpr int kAxes = 13;
  // normal, the in-plane edge normals, then each edge crossed with x, y and z (the separating
  // axes of edge-edge pairs with any axis-aligned box); zero where degenerate
  Vec3 axis[kAxes];
  double lo[kAxes], hi[kAxes];  // the triangle's projection onto each
  explicit TriangleAxes(const Triangle3& t);
  double bound(const Box3& b) const;
};
// The plane part of it alone.
inline double trianglePlaneBound(const Triangle3& t, const Box3& b) {
  const Vec3 n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]);
  const double len = n.norm();
  if (!(len > 0)) return 0;
  const Vec3 c = 0.5 * (b.lo + b.hi), h = 0.5 * (b.hi - b.lo);
  const double gap = std::abs(n.dot(c - t.v[0])) - n.cwiseAbs().dot(h);
  // Rounded down a little: a bound a rounding error too large could skip the closest pair.
  return gap > 0 ? gap / len * (1 - 1e-12) : 0;
}

// The reported distance of a computed one: rounded towards zero by more than the rounding error
// of the computations above (a few ulps of distances below 100 m), so that a distance is never
// reported larger than it is.
inline constexpr double kDistanceSlack = 1e-9;  // metres
inline double conservativeDistance(double d) { return d > kDistanceSlack ? d - kDistanceSlack : 0.0; }

}  // namespace hg
