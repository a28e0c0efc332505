#include "host/distance/distance_geometry.h"

#include <array>
#include <limits>

namespace hg {

namespace {

// Below this squared area (relative to the squared edge lengths) a triangle is treated as the
// segment or point it degenerates to: its barycentric regions are then ill-conditioned.
constexpr double kDegenerate = 1e-24;

Vec3 closestOnEdges(const Vec3& p, const Triangle3& t) {
  Vec3 best = t.v[0], cp, cq;
  double bestD = (p - best).squaredNorm();
  for (int i = 0; i < 3; ++i) {
    const double d = segmentSegment(p, p, t.v[i], t.v[(i + 1) % 3], cp, cq);
    if (d < bestD) bestD = d, best = cq;
  }
  return best;
}

void keep(ClosestPair& best, double d2, const Vec3& a, const Vec3& b) {
  if (d2 < best.distance) best.distance = d2, best.a = a, best.b = b;
}

std::array<Vec3, 8> corners(const Box3& b) {
  std::array<Vec3, 8> c;
  for (int k = 0; k < 8; ++k)
    c[k] = Vec3(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(), k & 4 ? b.hi.z() : b.lo.z());
  return c;
}

// The twelve edges of a box as pairs of corner indices (corners() order).
constexpr int kBoxEdges[12][2] = {{0, 1}, {2, 3}, {4, 5}, {6, 7}, {0, 2}, {1, 3},
                                  {4, 6}, {5, 7}, {0, 4}, {1, 5}, {2, 6}, {3, 7}};

// Where a segment enters the solid box, by slab clipping; false if it misses.
bool segmentEntersBox(const Vec3& p0, const Vec3& p1, const Box3& b, Vec3& hit) {
  double t0 = 0, t1 = 1;
  const Vec3 d = p1 - p0;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (p0[a] < b.lo[a] || p0[a] > b.hi[a]) return false;
      continue;
    }
    double ta = (b.lo[a] - p0[a]) / d[a], tb = (b.hi[a] - p0[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  hit = (p0 + t0 * d).cwiseMax(b.lo).cwiseMin(b.hi);
  return true;
}

}  // namespace

double segmentSegment(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1, Vec3& cp, Vec3& cq) {
  const Vec3 d1 = p1 - p0, d2 = q1 - q0, r = p0 - q0;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  double s, t;
  if (a <= std::numeric_limits<double>::min() && e <= std::numeric_limits<double>::min()) {
    s = t = 0;
  } else if (a <= std::numeric_limits<double>::min()) {
    s = 0;
    t = std::clamp(f / e, 0.0, 1.0);
  } else {
    const double c = d1.dot(r);
    if (e <= std::numeric_limits<double>::min()) {
      t = 0;
      s = std::clamp(-c / a, 0.0, 1.0);
    } else {
      const double b = d1.dot(d2), denom = a * e - b * b;
      // Parallel segments (denom 0): any s works; take 0 and let t and the re-clamp settle it.
      s = denom > 0 ? std::clamp((b * f - c * e) / denom, 0.0, 1.0) : 0.0;
      t = (b * s + f) / e;
      if (t < 0) {
        t = 0;
        s = std::clamp(-c / a, 0.0, 1.0);
      } else if (t > 1) {
        t = 1;
        s = std::clamp((b - c) / a, 0.0, 1.0);
      }
    }
  }
  cp = p0 + s * d1;
  cq = q0 + t * d2;
  return (cp - cq).squaredNorm();
}

Vec3 closestPointOnTriangle(const Vec3& p, const Triangle3& t) {
  const Vec3 &a = t.v[0], &b = t.v[1], &c = t.v[2];
  const Vec3 ab = b - a, ac = c - a;
  const double scale = ab.squaredNorm() * ac.squaredNorm();
  if (ab.cross(ac).squaredNorm() <= kDegenerate * scale || scale == 0) return closestOnEdges(p, t);
  // Ericson's Voronoi-region walk (Real-Time Collision Detection, 5.1.5).
  const Vec3 ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + (d1 / (d1 - d3)) * ab;
  const Vec3 cpnt = p - c;
  const double d5 = ab.dot(cpnt), d6 = ac.dot(cpnt);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + (d2 / (d2 - d6)) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

bool segmentHitsTriangle(const Vec3& p0, const Vec3& p1, const Triangle3& t, Vec3& hit) {
  const Vec3 e1 = t.v[1] - t.v[0], e2 = t.v[2] - t.v[0], d = p1 - p0;
  const Vec3 n = e1.cross(e2);
  if (n.squaredNorm() <= kDegenerate * e1.squaredNorm() * e2.squaredNorm()) return false;
  // The plane crossing first, then the barycentric test (both inclusive: touching is a hit).
  const double s0 = n.dot(p0 - t.v[0]), s1 = n.dot(p1 - t.v[0]);
  if ((s0 > 0 && s1 > 0) || (s0 < 0 && s1 < 0)) return false;
  if (s0 == s1) return false;  // in the plane: the edge-edge and vertex tests decide
  const Vec3 x = p0 + (s0 / (s0 - s1)) * d;
  const Vec3 w = x - t.v[0];
  const double nn = n.squaredNorm();
  const double u = w.cross(e2).dot(n) / nn, v = e1.cross(w).dot(n) / nn;
  if (u < 0 || v < 0 || u + v > 1) return false;
  hit = x;
  return true;
}

namespace {

// Whether all of t lies strictly on one side of s's plane (then they cannot meet).
bool strictlyOneSide(const Triangle3& s, const Triangle3& t) {
  const Vec3 n = (s.v[1] - s.v[0]).cross(s.v[2] - s.v[0]);
  const double d0 = n.dot(t.v[0] - s.v[0]), d1 = n.dot(t.v[1] - s.v[0]), d2 = n.dot(t.v[2] - s.v[0]);
  return (d0 > 0 && d1 > 0 && d2 > 0) || (d0 < 0 && d1 < 0 && d2 < 0);
}

// The squared distance between the boxes of two segments: a cheap lower bound that skips most of
// the segment pairs once a close vertex pair is known.
double segmentBoxesSquared(const Vec3& p0, const Vec3& p1, const Vec3& q0, const Vec3& q1) {
  const Vec3 plo = p0.cwiseMin(p1), phi = p0.cwiseMax(p1), qlo = q0.cwiseMin(q1), qhi = q0.cwiseMax(q1);
  const Vec3 gap = (plo - qhi).cwiseMax(qlo - phi).cwiseMax(0.0);
  return gap.squaredNorm();
}

}  // namespace

ClosestPair triangleTriangle(const Triangle3& s, const Triangle3& t, double bound) {
  Vec3 hit;
  // Only triangles that reach each other's planes can meet (the edge tests find a touch in the
  // plane, coplanar ones included).
  if (!strictlyOneSide(s, t) && !strictlyOneSide(t, s))
    for (int i = 0; i < 3; ++i) {
      if (segmentHitsTriangle(s.v[i], s.v[(i + 1) % 3], t, hit)) return {0.0, hit, hit};
      if (segmentHitsTriangle(t.v[i], t.v[(i + 1) % 3], s, hit)) return {0.0, hit, hit};
    }
  ClosestPair best{bound * bound, s.v[0], t.v[0]};
  for (int i = 0; i < 3; ++i) {
    const Vec3 ct = closestPointOnTriangle(s.v[i], t);
    keep(best, (s.v[i] - ct).squaredNorm(), s.v[i], ct);
    const Vec3 cs = closestPointOnTriangle(t.v[i], s);
    keep(best, (t.v[i] - cs).squaredNorm(), cs, t.v[i]);
  }
  Vec3 cp, cq;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      const Vec3 &p0 = s.v[i], &p1 = s.v[(i + 1) % 3], &q0 = t.v[j], &q1 = t.v[(j + 1) % 3];
      if (segmentBoxesSquared(p0, p1, q0, q1) >= best.distance) continue;
      keep(best, segmentSegment(p0, p1, q0, q1, cp, cq), cp, cq);
    }
  best.distance = best.distance < bound * bound ? std::sqrt(best.distance) : std::numeric_limits<double>::infinity();
  return best;
}

double triangleBoxBound(const Triangle3& t, const Box3& b) {
  const Vec3 e0 = t.v[1] - t.v[0], e1 = t.v[2] - t.v[1], e2 = t.v[0] - t.v[2];
  const Vec3 n = e0.cross(-e2);
  const double nn = n.norm();
  if (!(nn > 0)) return 0;
  const Vec3 c = 0.5 * (b.lo + b.hi), h = 0.5 * (b.hi - b.lo);
  double gap = (std::abs(n.dot(c - t.v[0])) - n.cwiseAbs().dot(h)) / nn;
  // Each edge's outward normal in the triangle's plane: the triangle lies on its inner side, the
  // opposite vertex furthest in.
  const Vec3* edges[3] = {&e0, &e1, &e2};
  for (int i = 0; i < 3; ++i) {
    const Vec3 u = edges[i]->cross(n);
    const double un = u.norm();
    if (!(un > 0)) continue;
    const double triMax = u.dot(t.v[i]);  // both ends of edge i project here
    const double boxMin = u.dot(c) - u.cwiseAbs().dot(h);
    gap = std::max(gap, (boxMin - triMax) / un);
  }
  return gap > 0 ? gap * (1 - 1e-12) : 0;
}

TriangleAxes::TriangleAxes(const Triangle3& t) {
  const Vec3 e[3] = {t.v[1] - t.v[0], t.v[2] - t.v[1], t.v[0] - t.v[2]};
  const Vec3 n = e[0].cross(-e[2]);
  const double nn = n.norm();
  for (int k = 0; k < kAxes; ++k) {
    axis[k] = Vec3::Zero();
    lo[k] = hi[k] = 0;
  }
  if (!(nn > 0)) return;
  axis[0] = n / nn;
  auto unit = [](const Vec3& u) {
    const double un = u.norm();
    return un > 0 ? Vec3(u / un) : Vec3(Vec3::Zero());
  };
  for (int i = 0; i < 3; ++i) {
    axis[1 + i] = unit(e[i].cross(n));
    for (int a = 0; a < 3; ++a) axis[4 + 3 * i + a] = unit(e[i].cross(Vec3::Unit(a)));
  }
  for (int k = 0; k < kAxes; ++k) {
    const double p0 = axis[k].dot(t.v[0]), p1 = axis[k].dot(t.v[1]), p2 = axis[k].dot(t.v[2]);
    lo[k] = std::min({p0, p1, p2});
    hi[k] = std::max({p0, p1, p2});
  }
}

double TriangleAxes::bound(const Box3& b) const {
  const Vec3 c = 0.5 * (b.lo + b.hi), h = 0.5 * (b.hi - b.lo);
  double gap = 0;
  for (int k = 0; k < kAxes; ++k) {
    const double pc = axis[k].dot(c), r = axis[k].cwiseAbs().dot(h);
    gap = std::max({gap, pc - r - hi[k], lo[k] - (pc + r)});
  }
  // Rounded down: unit axes carry a relative error of a few ulps.
  return gap > 0 ? gap * (1 - 1e-12) - 1e-15 : 0;
}

bool triangleOverlapsBox(const Triangle3& t, const Box3& box) {
  const Vec3 c = 0.5 * (box.lo + box.hi), h = 0.5 * (box.hi - box.lo);
  const Vec3 v0 = t.v[0] - c, v1 = t.v[1] - c, v2 = t.v[2] - c;
  // The box's face normals: the triangle's bounds against the box's.
  for (int a = 0; a < 3; ++a) {
    if (std::min({v0[a], v1[a], v2[a]}) > h[a] || std::max({v0[a], v1[a], v2[a]}) < -h[a]) return false;
  }
  const Vec3 e[3] = {v1 - v0, v2 - v1, v0 - v2};
  auto separates = [&](const Vec3& axis) {
    const double p0 = axis.dot(v0), p1 = axis.dot(v1), p2 = axis.dot(v2);
    const double r = h.x() * std::abs(axis.x()) + h.y() * std::abs(axis.y()) + h.z() * std::abs(axis.z());
    return std::min({p0, p1, p2}) > r || std::max({p0, p1, p2}) < -r;
  };
  if (separates(e[0].cross(e[1]))) return false;
  for (int i = 0; i < 3; ++i)
    for (int a = 0; a < 3; ++a) {
      if (separates(Vec3::Unit(a).cross(e[i]))) return false;
    }
  return true;
}

ClosestPair triangleBox(const Triangle3& t, const Box3& box, double bound) {
  const auto k = corners(box);
  if (triangleOverlapsBox(t, box)) {
    // A point in both, for the closest pair: a vertex inside, an edge entering, or a box edge
    // piercing the triangle; rounding may leave none of them, then the nearest vertex clamped.
    Vec3 hit;
    for (int i = 0; i < 3; ++i)
      if (segmentEntersBox(t.v[i], t.v[(i + 1) % 3], box, hit)) return {0.0, hit, hit};
    for (const auto& e : kBoxEdges)
      if (segmentHitsTriangle(k[e[0]], k[e[1]], t, hit)) return {0.0, hit, hit};
    const Vec3 c = t.v[0].cwiseMax(box.lo).cwiseMin(box.hi);
    return {0.0, t.v[0], c};
  }
  ClosestPair best{bound * bound, t.v[0], box.lo};
  Vec3 cp, cq;
  for (int i = 0; i < 3; ++i) {
    keep(best, pointBoxDistanceSquared(t.v[i], box, &cq), t.v[i], cq);
  }
  // A corner no nearer the triangle's plane than the best so far cannot improve it.
  const Vec3 n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]);
  const double nn = n.squaredNorm();
  for (const Vec3& corner : k) {
    if (nn > 0) {
      const double h = n.dot(corner - t.v[0]);
      if (h * h >= best.distance * nn) continue;
    }
    const Vec3 ct = closestPointOnTriangle(corner, t);
    keep(best, (corner - ct).squaredNorm(), ct, corner);
  }
  for (int i = 0; i < 3; ++i)
    for (const auto& e : kBoxEdges) {
      const Vec3 &p0 = t.v[i], &p1 = t.v[(i + 1) % 3], &q0 = k[e[0]], &q1 = k[e[1]];
      if (segmentBoxesSquared(p0, p1, q0, q1) >= best.distance) continue;
      keep(best, segmentSegment(p0, p1, q0, q1, cp, cq), cp, cq);
    }
  best.distance = best.distance < bound * bound ? std::sqrt(best.distance) : std::numeric_limits<double>::infinity();
  return best;
}

}  // namespace hg
