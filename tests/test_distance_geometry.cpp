// The distance queries' primitives against independent answers: dense sampling (no sampled pair
// may be closer than the exact distance, and the exact distance must be nearly reached), the box
// as twelve triangles, and hand-made cases (touching, parallel, degenerate).
#include <gtest/gtest.h>

#include <random>

#include "host/distance/distance_geometry.h"
#include "host/distance/hierarchy.h"

namespace hg {
namespace {

Vec3 randomPoint(std::mt19937& rng, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  return {u(rng), u(rng), u(rng)};
}

Triangle3 randomTriangle(std::mt19937& rng, double s, const Vec3& at) {
  return {{at + randomPoint(rng, s), at + randomPoint(rng, s), at + randomPoint(rng, s)}};
}

// Points of a triangle on a barycentric grid of n steps per side.
std::vector<Vec3> sample(const Triangle3& t, int n) {
  std::vector<Vec3> p;
  for (int i = 0; i <= n; ++i)
    for (int j = 0; i + j <= n; ++j) {
      const double u = double(i) / n, v = double(j) / n;
      p.push_back(t.v[0] + u * (t.v[1] - t.v[0]) + v * (t.v[2] - t.v[0]));
    }
  return p;
}

std::vector<Triangle3> boxTriangles(const Box3& b) {
  std::vector<Triangle3> t;
  auto c = [&](int k) {
    return Vec3(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(), k & 4 ? b.hi.z() : b.lo.z());
  };
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 3, 7, 5}};
  for (const auto& q : quads) {
    t.push_back({{c(q[0]), c(q[1]), c(q[2])}});
    t.push_back({{c(q[0]), c(q[2]), c(q[3])}});
  }
  return t;
}

double distanceToTriangle(const Vec3& p, const Triangle3& t) { return (p - closestPointOnTriangle(p, t)).norm(); }

TEST(DistanceGeometry, SegmentsParallelCrossingAndPoints) {
  Vec3 a, b;
  EXPECT_NEAR(std::sqrt(segmentSegment({0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {2, 1, 0}, a, b)), 1.0, 1e-15);
  EXPECT_NEAR(a.x(), b.x(), 1e-15);
  EXPECT_EQ(segmentSegment({-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, a, b), 0.0);
  EXPECT_NEAR(std::sqrt(segmentSegment({0, 0, 0}, {0, 0, 0}, {1, 1, 0}, {1, 1, 0}, a, b)), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(std::sqrt(segmentSegment({0, 0, 0}, {1, 0, 0}, {2, 0, 1}, {3, 0, 1}, a, b)), std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(std::sqrt(segmentSegment({0, 0, 0}, {0, 0, 0}, {-1, 2, 0}, {1, 2, 0}, a, b)), 2.0, 1e-15);
}

TEST(DistanceGeometry, PointTriangleRegionsAndDegenerate) {
  const Triangle3 t{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  EXPECT_NEAR(distanceToTriangle({0.2, 0.2, 3}, t), 3.0, 1e-15);   // face
  EXPECT_NEAR(distanceToTriangle({-1, -1, 0}, t), std::sqrt(2.0), 1e-15);  // vertex
  EXPECT_NEAR(distanceToTriangle({1, 1, 0}, t), std::sqrt(0.5), 1e-15);    // hypotenuse
  const Triangle3 flat{{{0, 0, 0}, {1, 0, 0}, {2, 0, 0}}};                  // a segment
  EXPECT_NEAR(distanceToTriangle({1.5, 2, 0}, flat), 2.0, 1e-15);
  const Triangle3 point{{{1, 1, 1}, {1, 1, 1}, {1, 1, 1}}};
  EXPECT_NEAR(distanceToTriangle({1, 1, 3}, point), 2.0, 1e-15);
}

TEST(DistanceGeometry, TriangleTriangleAgreesWithSampling) {
  std::mt19937 rng(7);
  int touching = 0;
  for (int it = 0; it < 300; ++it) {
    const Triangle3 s = randomTriangle(rng, 1.0, {0, 0, 0});
    const Triangle3 t = randomTriangle(rng, 1.0, randomPoint(rng, 0.8));
    const ClosestPair c = triangleTriangle(s, t);
    // The pair lies on the triangles and is as far apart as reported.
    EXPECT_NEAR(distanceToTriangle(c.a, s), 0.0, 1e-12);
    EXPECT_NEAR(distanceToTriangle(c.b, t), 0.0, 1e-12);
    EXPECT_NEAR((c.a - c.b).norm(), c.distance, 1e-12);
    // No point of one is closer to the other than reported; the grid gets within its spacing.
    double sampled = std::numeric_limits<double>::infinity();
    for (const Vec3& p : sample(s, 24)) {
      const double d = distanceToTriangle(p, t);
      EXPECT_GE(d, c.distance - 1e-12);
      sampled = std::min(sampled, d);
    }
    for (const Vec3& p : sample(t, 24)) sampled = std::min(sampled, distanceToTriangle(p, s));
    EXPECT_LE(sampled - c.distance, 0.2);
    if (c.distance == 0) ++touching;
  }
  EXPECT_GT(touching, 20);  // the draw must exercise intersecting pairs too
  EXPECT_LT(touching, 280);
}

TEST(DistanceGeometry, TriangleTriangleCoplanarAndTouching) {
  const Triangle3 s{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}};
  EXPECT_EQ(triangleTriangle(s, {{{0.1, 0.1, 0}, {0.2, 0.1, 0}, {0.1, 0.2, 0}}}).distance, 0.0);  // inside
  EXPECT_EQ(triangleTriangle(s, {{{1, 0, 0}, {2, 0, 0}, {1, 1, 5}}}).distance, 0.0);             // a shared vertex
  EXPECT_NEAR(triangleTriangle(s, {{{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}}).distance, 1.0, 1e-15);    // parallel above
  EXPECT_NEAR(triangleTriangle(s, {{{2, 0, 0}, {3, 0, 0}, {2, 1, 0}}}).distance, 1.0, 1e-15);    // coplanar apart
}

TEST(DistanceGeometry, TriangleBoxAgreesWithTheBoxAsTriangles) {
  std::mt19937 rng(11);
  int overlapping = 0;
  for (int it = 0; it < 500; ++it) {
    const Vec3 lo = randomPoint(rng, 0.5);
    const Box3 box{lo, lo + (randomPoint(rng, 0.5).cwiseAbs() + Vec3::Constant(0.01))};
    const Triangle3 t = randomTriangle(rng, 0.6, randomPoint(rng, 0.6));
    const ClosestPair c = triangleBox(t, box);
    EXPECT_NEAR(distanceToTriangle(c.a, t), 0.0, 1e-12);
    EXPECT_NEAR(std::sqrt(pointBoxDistanceSquared(c.b, box)), 0.0, 1e-12);
    EXPECT_NEAR((c.a - c.b).norm(), c.distance, 1e-12);
    const bool vertexInside = std::any_of(std::begin(t.v), std::end(t.v), [&](const Vec3& v) {
      return pointBoxDistanceSquared(v, box) == 0;
    });
    if (vertexInside) {
      EXPECT_EQ(c.distance, 0.0);
    }
    double surface = std::numeric_limits<double>::infinity();
    for (const Triangle3& f : boxTriangles(box)) surface = std::min(surface, triangleTriangle(t, f).distance);
    if (c.distance > 0) {
      EXPECT_NEAR(c.distance, surface, 1e-12);
    } else {
      ++overlapping;
      // Meeting the solid box: meeting its surface too, or lying wholly inside.
      EXPECT_TRUE(surface < 1e-12 || vertexInside);
    }
  }
  EXPECT_GT(overlapping, 20);
}

TEST(DistanceGeometry, TriangleOnAFaceAndCuttingThrough) {
  const Box3 box{{0, 0, 0}, {1, 1, 1}};
  EXPECT_EQ(triangleBox({{{0.2, 0.2, 1}, {0.8, 0.2, 1}, {0.2, 0.8, 1}}}, box).distance, 0.0);  // lying on the top
  EXPECT_EQ(triangleBox({{{-5, -5, 0.5}, {5, -5, 0.5}, {0, 9, 0.5}}}, box).distance, 0.0);     // cutting through
  EXPECT_NEAR(triangleBox({{{-5, -5, 1.5}, {5, -5, 1.5}, {0, 9, 1.5}}}, box).distance, 0.5, 1e-15);
  EXPECT_NEAR(triangleBox({{{2, 2, 2}, {2, 2, 2}, {2, 2, 2}}}, box).distance, std::sqrt(3.0), 1e-15);  // a point
}

TEST(DistanceGeometry, BoxBoxIsALowerBound) {
  std::mt19937 rng(3);
  for (int it = 0; it < 200; ++it) {
    const Vec3 a = randomPoint(rng, 1), b = randomPoint(rng, 1);
    const Box3 x{a, a + Vec3::Constant(0.3)}, y{b, b + Vec3(0.1, 0.4, 0.2)};
    const Triangle3 t{{x.lo, Vec3(x.hi.x(), x.lo.y(), x.lo.z()), x.hi}};
    EXPECT_LE(boxBoxDistance(x, y), triangleBox(t, y).distance + 1e-15);
  }
  EXPECT_EQ(boxBoxDistance(Box3{{0, 0, 0}, {1, 1, 1}}, Box3{{1, 0, 0}, {2, 1, 1}}), 0.0);
  EXPECT_NEAR(boxBoxDistance(Box3{{0, 0, 0}, {1, 1, 1}}, Box3{{2, 2, 1}, {3, 3, 3}}), std::sqrt(2.0), 1e-15);
}

TEST(DistanceGeometry, SeparatingAxisBoundsAreLowerBoundsAndOftenTight) {
  std::mt19937 rng(13);
  int tight = 0;
  for (int it = 0; it < 2000; ++it) {
    const Vec3 lo = randomPoint(rng, 1.0);
    const Box3 box{lo, lo + randomPoint(rng, 0.2).cwiseAbs() + Vec3::Constant(0.005)};
    const Triangle3 t = randomTriangle(rng, 0.5, randomPoint(rng, 1.0));
    const double d = triangleBox(t, box).distance;
    const double sat = triangleBoxBound(t, box), plane = trianglePlaneBound(t, box);
    EXPECT_LE(sat, d + 1e-12);
    EXPECT_LE(plane, sat + 1e-12);
    const double axes = TriangleAxes(t).bound(box);  // both sides of every axis: at least sat
    EXPECT_LE(axes, d + 1e-12);
    EXPECT_GE(axes, sat - 1e-9);
    if (d > 0 && sat > 0.9 * d) ++tight;
  }
  EXPECT_GT(tight, 200);  // it must bound something, not return 0
}

TEST(DistanceGeometry, ReportedDistancesRoundTowardsZero) {
  EXPECT_LT(conservativeDistance(1.0), 1.0);
  EXPECT_EQ(conservativeDistance(0.0), 0.0);
  EXPECT_EQ(conservativeDistance(kDistanceSlack / 2), 0.0);
}

}  // namespace
}  // namespace hg
