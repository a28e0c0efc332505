// The distance family's float geometry, in the common subset of C++, OpenCL C and GLSL: squared
// distances between a robot triangle and an obstacle (a solid box, a triangle), and the
// sin/cos of the forward kinematics. The double versions on the host (host/distance/
// distance_geometry.cpp) are the exact reference; these trade a few ulps for speed, and the
// kernel rounds every distance down by a slack that covers them (distance.h states it).
//
// Robustness where float rounding could make a distance too large: a point's distance to a
// triangle is its distance to the triangle's plane whenever its projection falls inside
// (a plane distance is never above the true one, so a misjudged "inside" near an edge errs
// towards zero), else the nearest edge's; two disjoint convex primitives meet at a vertex
// against a face or at an edge against an edge, so those feature pairs and an overlap test
// first are the whole distance.
#ifndef HG_DISTANCE_GEOMETRY_CORE_H
#define HG_DISTANCE_GEOMETRY_CORE_H
#include "common/hg_port.h"

HG_CORE_BEGIN

HG_STRUCT(DsVec) {
  float x;
  float y;
  float z;
};

HG_FN DsVec dsV(float x, float y, float z) {
  DsVec r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
HG_FN DsVec dsAdd(DsVec a, DsVec b) { return dsV(a.x + b.x, a.y + b.y, a.z + b.z); }
HG_FN DsVec dsSub(DsVec a, DsVec b) { return dsV(a.x - b.x, a.y - b.y, a.z - b.z); }
HG_FN DsVec dsScale(DsVec a, float s) { return dsV(a.x * s, a.y * s, a.z * s); }
HG_FN float dsDot(DsVec a, DsVec b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
HG_FN DsVec dsCross(DsVec a, DsVec b) {
  return dsV(a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x);
}
HG_FN DsVec dsMin(DsVec a, DsVec b) { return dsV(HG_MINF(a.x, b.x), HG_MINF(a.y, b.y), HG_MINF(a.z, b.z)); }
HG_FN DsVec dsMax(DsVec a, DsVec b) { return dsV(HG_MAXF(a.x, b.x), HG_MAXF(a.y, b.y), HG_MAXF(a.z, b.z)); }
HG_FN DsVec dsAbs(DsVec a) { return dsV(HG_ABSF(a.x), HG_ABSF(a.y), HG_ABSF(a.z)); }
HG_FN float dsClamp01(float t) { return HG_MINF(1.0f, HG_MAXF(0.0f, t)); }

// The squared distance between two boxes (0 where they overlap).
HG_FN float dsBoxBox2(DsVec alo, DsVec ahi, DsVec blo, DsVec bhi) {
  DsVec g = dsMax(dsMax(dsSub(alo, bhi), dsSub(blo, ahi)), dsV(0.0f, 0.0f, 0.0f));
  return dsDot(g, g);
}

// sin (x) and cos (y) of angle a (|a| < 1e4): Cody-Waite reduction by pi/2 in three parts, then
// the Cephes single-precision polynomials on [-pi/4, pi/4] (within 2e-7). Basic operations only,
// so no backend's own sin/cos (GLSL allows an absolute error of 2^-11) enters.
HG_FN DsVec dsSinCos(float a) {
  float k = HG_FLOORF(a * 0.63661977236758134f + 0.5f);
  float r = ((a - k * 1.5703125f) - k * 4.837512969970703125e-4f) - k * 7.54978995489188216e-8f;
  float z = r * r;
  float s = r + r * z * (-1.6666654611e-1f + z * (8.3321608736e-3f + z * -1.9515295891e-4f));
  float c = 1.0f - 0.5f * z + z * z * (4.166664568298827e-2f + z * (-1.388731625493765e-3f + z * 2.443315711809948e-5f));
  hg_int q = HG_I(k) & 3;  // two's complement: a negative k lands in its quadrant too
  if (q == 0) return dsV(s, c, 0.0f);
  if (q == 1) return dsV(c, -s, 0.0f);
  if (q == 2) return dsV(-s, -c, 0.0f);
  return dsV(-c, s, 0.0f);
}

HG_FN float dsPointSegment2(DsVec p, DsVec a, DsVec b) {
  DsVec ab = dsSub(b, a);
  float l2 = dsDot(ab, ab);
  float t = l2 > 0.0f ? dsClamp01(dsDot(dsSub(p, a), ab) / l2) : 0.0f;
  DsVec d = dsSub(p, dsAdd(a, dsScale(ab, t)));
  return dsDot(d, d);
}

// A triangle is treated as its edges when its squared sine is below this (a sliver of width
// below 1e-6 of its edges: the edges are then within that of its surface).
#define HG_DIST_DEGENERATE 1e-12f

HG_FN float dsPointTriangle2(DsVec p, DsVec a, DsVec b, DsVec c) {
  DsVec ab = dsSub(b, a), ac = dsSub(c, a);
  DsVec n = dsCross(ab, ac);
  float nn = dsDot(n, n);
  if (nn > HG_DIST_DEGENERATE * dsDot(ab, ab) * dsDot(ac, ac) && nn > 0.0f) {
    bool in0 = dsDot(dsCross(ab, dsSub(p, a)), n) >= 0.0f;
    bool in1 = dsDot(dsCross(dsSub(c, b), dsSub(p, b)), n) >= 0.0f;
    bool in2 = dsDot(dsCross(dsSub(a, c), dsSub(p, c)), n) >= 0.0f;
    if (in0 && in1 && in2) {
      float h = dsDot(n, dsSub(p, a));
      return h * h / nn;
    }
  }
  return HG_MINF(dsPointSegment2(p, a, b), HG_MINF(dsPointSegment2(p, b, c), dsPointSegment2(p, c, a)));
}

// Closest points of segments p0-p1 and q0-q1 (either may be a point), Ericson 5.1.9.
HG_FN float dsSegmentSegment2(DsVec p0, DsVec p1, DsVec q0, DsVec q1) {
  DsVec d1 = dsSub(p1, p0), d2 = dsSub(q1, q0), r = dsSub(p0, q0);
  float a = dsDot(d1, d1), e = dsDot(d2, d2), f = dsDot(d2, r);
  float s = 0.0f, t = 0.0f;
  if (a <= 0.0f && e <= 0.0f) {
    s = 0.0f;
    t = 0.0f;
  } else if (a <= 0.0f) {
    t = dsClamp01(f / e);
  } else {
    float c = dsDot(d1, r);
    if (e <= 0.0f) {
      s = dsClamp01(-c / a);
    } else {
      float b = dsDot(d1, d2), denom = a * e - b * b;
      s = denom > 0.0f ? dsClamp01((b * f - c * e) / denom) : 0.0f;
      t = (b * s + f) / e;
      if (t < 0.0f) {
        t = 0.0f;
        s = dsClamp01(-c / a);
      } else if (t > 1.0f) {
        t = 1.0f;
        s = dsClamp01((b - c) / a);
      }
    }
  }
  DsVec d = dsSub(dsAdd(p0, dsScale(d1, s)), dsAdd(q0, dsScale(d2, t)));
  return dsDot(d, d);
}

// The squared distance between the boxes of two segments: skips most segment pairs cheaply.
HG_FN float dsSegmentBoxes2(DsVec p0, DsVec p1, DsVec q0, DsVec q1) {
  return dsBoxBox2(dsMin(p0, p1), dsMax(p0, p1), dsMin(q0, q1), dsMax(q0, q1));
}

// Whether segment p0-p1 meets triangle abc (touching included); false for a degenerate triangle,
// whose contacts the edge pairs find.
HG_FN bool dsSegmentHitsTriangle(DsVec p0, DsVec p1, DsVec a, DsVec b, DsVec c) {
  DsVec e1 = dsSub(b, a), e2 = dsSub(c, a);
  DsVec n = dsCross(e1, e2);
  float nn = dsDot(n, n);
  if (!(nn > HG_DIST_DEGENERATE * dsDot(e1, e1) * dsDot(e2, e2)) || !(nn > 0.0f)) return false;
  float s0 = dsDot(n, dsSub(p0, a)), s1 = dsDot(n, dsSub(p1, a));
  if ((s0 > 0.0f && s1 > 0.0f) || (s0 < 0.0f && s1 < 0.0f) || s0 == s1) return false;
  DsVec x = dsAdd(p0, dsScale(dsSub(p1, p0), s0 / (s0 - s1)));
  return dsDot(dsCross(e1, dsSub(x, a)), n) >= 0.0f && dsDot(dsCross(dsSub(c, b), dsSub(x, b)), n) >= 0.0f &&
         dsDot(dsCross(dsSub(a, c), dsSub(x, c)), n) >= 0.0f;
}

// Whether all of triangle def lies strictly on one side of abc's plane.
HG_FN bool dsStrictlyOneSide(DsVec a, DsVec b, DsVec c, DsVec d, DsVec e, DsVec f) {
  DsVec n = dsCross(dsSub(b, a), dsSub(c, a));
  float h0 = dsDot(n, dsSub(d, a)), h1 = dsDot(n, dsSub(e, a)), h2 = dsDot(n, dsSub(f, a));
  return (h0 > 0.0f && h1 > 0.0f && h2 > 0.0f) || (h0 < 0.0f && h1 < 0.0f && h2 < 0.0f);
}

// Triangle abc against triangle def: the squared distance where below bound2, else bound2.
HG_FN float dsTriangleTriangle2(DsVec a, DsVec b, DsVec c, DsVec d, DsVec e, DsVec f, float bound2) {
  if (!dsStrictlyOneSide(a, b, c, d, e, f) && !dsStrictlyOneSide(d, e, f, a, b, c)) {
    if (dsSegmentHitsTriangle(a, b, d, e, f) || dsSegmentHitsTriangle(b, c, d, e, f) ||
        dsSegmentHitsTriangle(c, a, d, e, f) || dsSegmentHitsTriangle(d, e, a, b, c) ||
        dsSegmentHitsTriangle(e, f, a, b, c) || dsSegmentHitsTriangle(f, d, a, b, c))
      return 0.0f;
  }
  float best = bound2;
  best = HG_MINF(best, dsPointTriangle2(a, d, e, f));
  best = HG_MINF(best, dsPointTriangle2(b, d, e, f));
  best = HG_MINF(best, dsPointTriangle2(c, d, e, f));
  best = HG_MINF(best, dsPointTriangle2(d, a, b, c));
  best = HG_MINF(best, dsPointTriangle2(e, a, b, c));
  best = HG_MINF(best, dsPointTriangle2(f, a, b, c));
  HG_UNROLL for (hg_uint i = 0u; i < 3u; ++i) {
    DsVec p0 = i == 0u ? a : (i == 1u ? b : c);
    DsVec p1 = i == 0u ? b : (i == 1u ? c : a);
    HG_UNROLL for (hg_uint j = 0u; j < 3u; ++j) {
      DsVec q0 = j == 0u ? d : (j == 1u ? e : f);
      DsVec q1 = j == 0u ? e : (j == 1u ? f : d);
      if (dsSegmentBoxes2(p0, p1, q0, q1) < best) best = HG_MINF(best, dsSegmentSegment2(p0, p1, q0, q1));
    }
  }
  return best;
}

// Whether axis separates the triangle (vertices relative to the box's centre) from the box of
// half sizes h.
HG_FN bool dsSeparates(DsVec axis, DsVec v0, DsVec v1, DsVec v2, DsVec h) {
  float p0 = dsDot(axis, v0), p1 = dsDot(axis, v1), p2 = dsDot(axis, v2);
  float r = dsDot(h, dsAbs(axis));
  return HG_MINF(p0, HG_MINF(p1, p2)) > r || HG_MAXF(p0, HG_MAXF(p1, p2)) < -r;
}

// Whether triangle abc meets the solid box: Akenine-Moeller's separating axes (the box's faces,
// the triangle's normal, the nine edge-by-axis crosses).
HG_FN bool dsTriangleOverlapsBox(DsVec a, DsVec b, DsVec c, DsVec lo, DsVec hi) {
  DsVec ctr = dsScale(dsAdd(lo, hi), 0.5f), h = dsScale(dsSub(hi, lo), 0.5f);
  DsVec v0 = dsSub(a, ctr), v1 = dsSub(b, ctr), v2 = dsSub(c, ctr);
  DsVec tlo = dsMin(v0, dsMin(v1, v2)), thi = dsMax(v0, dsMax(v1, v2));
  if (tlo.x > h.x || tlo.y > h.y || tlo.z > h.z || thi.x < -h.x || thi.y < -h.y || thi.z < -h.z) return false;
  DsVec e0 = dsSub(v1, v0), e1 = dsSub(v2, v1), e2 = dsSub(v0, v2);
  if (dsSeparates(dsCross(e0, e1), v0, v1, v2, h)) return false;
  HG_UNROLL for (hg_uint i = 0u; i < 3u; ++i) {
    DsVec e = i == 0u ? e0 : (i == 1u ? e1 : e2);
    if (dsSeparates(dsV(0.0f, -e.z, e.y), v0, v1, v2, h)) return false;
    if (dsSeparates(dsV(e.z, 0.0f, -e.x), v0, v1, v2, h)) return false;
    if (dsSeparates(dsV(-e.y, e.x, 0.0f), v0, v1, v2, h)) return false;
  }
  return true;
}

// Corner `bits` of a box (bit 0: x at hi, bit 1: y, bit 2: z).
HG_FN DsVec dsCorner(DsVec lo, DsVec hi, hg_uint bits) {
  return dsV((bits & 1u) != 0u ? hi.x : lo.x, (bits & 2u) != 0u ? hi.y : lo.y, (bits & 4u) != 0u ? hi.z : lo.z);
}

HG_FN float dsPointBox2(DsVec p, DsVec lo, DsVec hi) {
  DsVec d = dsSub(p, dsMin(dsMax(p, lo), hi));
  return dsDot(d, d);
}

// Triangle abc against the solid box: the squared distance where below bound2, else bound2.
HG_FN float dsTriangleBox2(DsVec a, DsVec b, DsVec c, DsVec lo, DsVec hi, float bound2) {
  if (dsTriangleOverlapsBox(a, b, c, lo, hi)) return 0.0f;
  float best = HG_MINF(bound2, HG_MINF(dsPointBox2(a, lo, hi), HG_MINF(dsPointBox2(b, lo, hi), dsPointBox2(c, lo, hi))));
  DsVec n = dsCross(dsSub(b, a), dsSub(c, a));
  float nn = dsDot(n, n);
  HG_UNROLL for (hg_uint k = 0u; k < 8u; ++k) {
    DsVec q = dsCorner(lo, hi, k);
    // A corner no nearer the triangle's plane than the best so far cannot improve it.
    float hq = dsDot(n, dsSub(q, a));
    if (!(nn > 0.0f && hq * hq >= best * nn)) best = HG_MINF(best, dsPointTriangle2(q, a, b, c));
  }
  HG_UNROLL for (hg_uint i = 0u; i < 3u; ++i) {
    DsVec p0 = i == 0u ? a : (i == 1u ? b : c);
    DsVec p1 = i == 0u ? b : (i == 1u ? c : a);
    HG_UNROLL for (hg_uint e = 0u; e < 12u; ++e) {
      // Edge e runs along axis e / 4; its other two coordinates are picked by e % 4.
      hg_uint ax = e / 4u, m = e % 4u;
      hg_uint bits = ((m & 1u) << ((ax + 1u) % 3u)) | (((m >> 1u) & 1u) << ((ax + 2u) % 3u));
      DsVec q0 = dsCorner(lo, hi, bits), q1 = dsCorner(lo, hi, bits | (1u << ax));
      if (dsSegmentBoxes2(p0, p1, q0, q1) < best) best = HG_MINF(best, dsSegmentSegment2(p0, p1, q0, q1));
    }
  }
  return best;
}

HG_CORE_END

#endif
