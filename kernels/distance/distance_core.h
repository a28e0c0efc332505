// distance.poses in the common subset of C++, OpenCL C and GLSL: one invocation per pose runs
// the arm's forward kinematics, refits the robot's hierarchy at that pose, and finds the
// minimum distance to the obstacles by a depth-first traversal of node pairs (the pair's nearer
// children first, every pair pruned by its boxes' distance against the best found). Layouts in
// distance_params.h; the host side in distance.h.
#ifndef HG_DISTANCE_CORE_H
#define HG_DISTANCE_CORE_H
#include "common/hg_port.h"
#include "distance/distance_geometry_core.h"
#include "distance/distance_params.h"

#define HG_DIST_BUFS_PARAM                                                                               \
  HG_PARAM(const hg_uint* robot) HG_PARAM(const hg_uint* obst) HG_PARAM(const hg_uint* poses) \
  HG_PARAM(hg_uint* scratch)
#define HG_DIST_BUFS_ARG HG_ARG(robot) HG_ARG(obst) HG_ARG(poses) HG_ARG(scratch)

// Compare-exchange of entries i and j of bound array l (and its companion n): the larger first.
#define HG_DIST_CX(l, n, i, j)     \
  if (l[i] < l[j]) {               \
    float tl_ = l[i];              \
    l[i] = l[j];                   \
    l[j] = tl_;                    \
    hg_uint tn_ = n[i];            \
    n[i] = n[j];                   \
    n[j] = tn_;                    \
  }
// Batcher's odd-even merge network for 8 entries (19 exchanges, every index a constant).
#define HG_DIST_SORT8(l, n)                                                                                  \
  HG_DIST_CX(l, n, 0, 1) HG_DIST_CX(l, n, 2, 3) HG_DIST_CX(l, n, 4, 5) HG_DIST_CX(l, n, 6, 7)           \
  HG_DIST_CX(l, n, 0, 2) HG_DIST_CX(l, n, 1, 3) HG_DIST_CX(l, n, 4, 6) HG_DIST_CX(l, n, 5, 7)           \
  HG_DIST_CX(l, n, 1, 2) HG_DIST_CX(l, n, 5, 6) HG_DIST_CX(l, n, 0, 4) HG_DIST_CX(l, n, 1, 5)           \
  HG_DIST_CX(l, n, 2, 6) HG_DIST_CX(l, n, 3, 7) HG_DIST_CX(l, n, 2, 4) HG_DIST_CX(l, n, 3, 5)           \
  HG_DIST_CX(l, n, 1, 2) HG_DIST_CX(l, n, 3, 4) HG_DIST_CX(l, n, 5, 6)

HG_CORE_BEGIN

HG_FN float dsRobotF(HG_PARAM(const hg_uint* robot) hg_uint i) { return HG_AS_FLOAT(robot[i]); }
HG_FN DsVec dsObstLo(HG_PARAM(const hg_uint* obst) hg_uint n) {
  return dsV(HG_AS_FLOAT(obst[8u * n]), HG_AS_FLOAT(obst[8u * n + 1u]), HG_AS_FLOAT(obst[8u * n + 2u]));
}
HG_FN DsVec dsObstHi(HG_PARAM(const hg_uint* obst) hg_uint n) {
  return dsV(HG_AS_FLOAT(obst[8u * n + 3u]), HG_AS_FLOAT(obst[8u * n + 4u]), HG_AS_FLOAT(obst[8u * n + 5u]));
}
HG_FN DsVec dsScratchV(HG_PARAM(hg_uint* scratch) hg_uint at) {
  return dsV(HG_AS_FLOAT(scratch[at]), HG_AS_FLOAT(scratch[at + 1u]), HG_AS_FLOAT(scratch[at + 2u]));
}
HG_FN void dsScratchPut(HG_PARAM(hg_uint* scratch) hg_uint at, DsVec v) {
  scratch[at] = HG_AS_UINT(v.x);
  scratch[at + 1u] = HG_AS_UINT(v.y);
  scratch[at + 2u] = HG_AS_UINT(v.z);
}

// Where an invocation's scratch regions start, relative to its base sb.
HG_FN hg_uint dsBoxesAt(DistanceParams p) { return 12u * (p.dof + 1u); }
HG_FN hg_uint dsVertsAt(DistanceParams p) { return dsBoxesAt(p) + 6u * p.robotNodes; }
HG_FN hg_uint dsPlanesAt(DistanceParams p) { return dsVertsAt(p) + 3u * p.robotVertices; }

// Robot vertex v in the world at the invocation's pose (after dsPlaceRobot).
HG_FN DsVec dsWorldVertex(HG_PARAM(hg_uint* scratch) DistanceParams p, hg_uint sb, hg_uint v) {
  return dsScratchV(HG_ARG(scratch) sb + dsVertsAt(p) + 3u * v);
}
HG_FN DsVec dsTriangleCorner(HG_PARAM(const hg_uint* robot) HG_PARAM(hg_uint* scratch) DistanceParams p, hg_uint sb,
                             hg_uint t, hg_uint k) {
  return dsWorldVertex(HG_ARG(scratch) p, sb, robot[p.trisOff + 3u * t + k]);
}

// The link frames at pose `pose` (frame 0 = base), 3x4 row-major, into scratch at sb.
HG_FN void dsForwardKinematics(HG_DIST_BUFS_PARAM DistanceParams p, hg_uint pose, hg_uint sb) {
  float f[12];
  HG_UNROLL for (hg_uint k = 0u; k < 12u; ++k) {
    f[k] = dsRobotF(HG_ARG(robot) p.baseOff + k);
    scratch[sb + k] = HG_AS_UINT(f[k]);
  }
  for (hg_uint j = 0u; j < p.dof; ++j) {
    hg_uint at = p.jointsOff + 5u * j;
    float a = dsRobotF(HG_ARG(robot) at), d = dsRobotF(HG_ARG(robot) at + 1u);
    float ca = dsRobotF(HG_ARG(robot) at + 2u), sa = dsRobotF(HG_ARG(robot) at + 3u);
    DsVec sc = dsSinCos(dsRobotF(HG_ARG(robot) at + 4u) + HG_AS_FLOAT(poses[pose * p.dof + j]));
    float st = sc.x, ct = sc.y;
    // A = [ct, -st ca, st sa, a ct; st, ct ca, -ct sa, a st; 0, sa, ca, d]; f <- f * A.
    HG_UNROLL for (hg_uint r = 0u; r < 3u; ++r) {
      float x = f[4u * r], y = f[4u * r + 1u], z = f[4u * r + 2u], w = f[4u * r + 3u];
      f[4u * r] = x * ct + y * st;
      f[4u * r + 1u] = (y * ct - x * st) * ca + z * sa;
      f[4u * r + 2u] = (x * st - y * ct) * sa + z * ca;
      f[4u * r + 3u] = (x * ct + y * st) * a + z * d + w;
    }
    HG_UNROLL for (hg_uint k = 0u; k < 12u; ++k) scratch[sb + 12u * (j + 1u) + k] = HG_AS_UINT(f[k]);
  }
}

// The robot at the pose whose frames are in scratch: every vertex in the world, every
// triangle's unit normal and offset (zero for a degenerate one), every node's box (leaves from
// their triangles, inner nodes from their children, which come after them: last first).
HG_FN void dsPlaceRobot(HG_DIST_BUFS_PARAM DistanceParams p, hg_uint sb) {
  for (hg_uint v = 0u; v < p.robotVertices; ++v) {
    hg_uint at = p.vertsOff + 4u * v;
    DsVec l = dsV(HG_AS_FLOAT(robot[at]), HG_AS_FLOAT(robot[at + 1u]), HG_AS_FLOAT(robot[at + 2u]));
    hg_uint f = sb + 12u * robot[at + 3u];
    DsVec w = dsV(dsDot(dsScratchV(HG_ARG(scratch) f), l) + HG_AS_FLOAT(scratch[f + 3u]),
                  dsDot(dsScratchV(HG_ARG(scratch) f + 4u), l) + HG_AS_FLOAT(scratch[f + 7u]),
                  dsDot(dsScratchV(HG_ARG(scratch) f + 8u), l) + HG_AS_FLOAT(scratch[f + 11u]));
    dsScratchPut(HG_ARG(scratch) sb + dsVertsAt(p) + 3u * v, w);
  }
  for (hg_uint t = 0u; t < p.robotTriangles; ++t) {
    DsVec a = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 0u);
    DsVec n = dsCross(dsSub(dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 1u), a),
                      dsSub(dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 2u), a));
    float len = HG_SQRTF(dsDot(n, n));
    n = len > 0.0f ? dsScale(n, 1.0f / len) : dsV(0.0f, 0.0f, 0.0f);
    hg_uint at = sb + dsPlanesAt(p) + HG_DIST_PLANE_WORDS * t;
    dsScratchPut(HG_ARG(scratch) at, n);
    scratch[at + 3u] = HG_AS_UINT(dsDot(n, a));
    // Each edge's outward normal in the plane, and how far the triangle reaches along it (the
    // edge's ends; the third vertex too, against rounding); zero axes bound nothing.
    HG_UNROLL for (hg_uint i = 0u; i < 3u; ++i) {
      DsVec v0 = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, i);
      DsVec v1 = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, (i + 1u) % 3u);
      DsVec v2 = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, (i + 2u) % 3u);
      DsVec u = dsCross(dsSub(v1, v0), n);
      float ul = HG_SQRTF(dsDot(u, u));
      u = ul > 0.0f ? dsScale(u, 1.0f / ul) : dsV(0.0f, 0.0f, 0.0f);
      dsScratchPut(HG_ARG(scratch) at + 4u + 4u * i, u);
      scratch[at + 7u + 4u * i] = HG_AS_UINT(HG_MAXF(dsDot(u, v2), HG_MAXF(dsDot(u, v0), dsDot(u, v1))));
    }
  }
  hg_uint boxes = sb + dsBoxesAt(p);
  for (hg_uint i = p.robotNodes; i > 0u; --i) {
    hg_uint n = i - 1u;
    hg_uint first = robot[p.nodesOff + 2u * n], info = robot[p.nodesOff + 2u * n + 1u];
    DsVec lo = dsV(3.0e38f, 3.0e38f, 3.0e38f), hi = dsV(-3.0e38f, -3.0e38f, -3.0e38f);
    if ((info & HG_DIST_LEAF) != 0u) {
      for (hg_uint t = first; t < first + (info & HG_DIST_COUNT_MASK); ++t)
        HG_UNROLL for (hg_uint k = 0u; k < 3u; ++k) {
          DsVec v = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, k);
          lo = dsMin(lo, v);
          hi = dsMax(hi, v);
        }
    } else {
      for (hg_uint c = first; c < first + info; ++c) {
        lo = dsMin(lo, dsScratchV(HG_ARG(scratch) boxes + 6u * c));
        hi = dsMax(hi, dsScratchV(HG_ARG(scratch) boxes + 6u * c + 3u));
      }
    }
    dsScratchPut(HG_ARG(scratch) boxes + 6u * n, lo);
    dsScratchPut(HG_ARG(scratch) boxes + 6u * n + 3u, hi);
  }
}

HG_FN float dsSquare(float x) { return x > 0.0f ? x * x : 0.0f; }

HG_FN float dsNodeOffset(DistanceParams p, hg_uint o) {
  return p.octreeRoots != 0u && o < p.brepRoot ? p.octreeOffset : 0.0f;
}

// A lower bound of robot triangle t's distance from the box lo-hi (squared): the largest
// separation of the two along the world axes (the triangle's own box), its plane's normal and its
// three edges' outward normals in the plane (two sets' projections onto a unit axis are no
// further apart than the sets).
HG_FN float dsTriangleBoxBound2(HG_PARAM(const hg_uint* robot) HG_PARAM(hg_uint* scratch) DistanceParams p,
                                hg_uint sb, hg_uint t, DsVec lo, DsVec hi) {
  DsVec a = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 0u);
  DsVec b = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 1u);
  DsVec c = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 2u);
  float boxes2 = dsBoxBox2(dsMin(a, dsMin(b, c)), dsMax(a, dsMax(b, c)), lo, hi);
  hg_uint at = sb + dsPlanesAt(p) + HG_DIST_PLANE_WORDS * t;
  DsVec n = dsScratchV(HG_ARG(scratch) at);
  DsVec ctr = dsScale(dsAdd(lo, hi), 0.5f), h = dsScale(dsSub(hi, lo), 0.5f);
  float gap = HG_ABSF(dsDot(n, ctr) - HG_AS_FLOAT(scratch[at + 3u])) - dsDot(dsAbs(n), h);
  HG_UNROLL for (hg_uint i = 0u; i < 3u; ++i) {
    DsVec u = dsScratchV(HG_ARG(scratch) at + 4u + 4u * i);
    gap = HG_MAXF(gap, dsDot(u, ctr) - dsDot(dsAbs(u), h) - HG_AS_FLOAT(scratch[at + 7u + 4u * i]));
  }
  return HG_MAXF(boxes2, dsSquare(gap));
}

// The lower bound of node pair (r, o) as reported, less o's offset: their boxes' distance, and
// for a robot leaf the least of its triangles' bounds against o's box.
HG_FN float dsPairBound(HG_PARAM(const hg_uint* robot) HG_PARAM(const hg_uint* obst) HG_PARAM(hg_uint* scratch)
                            DistanceParams p, hg_uint sb, hg_uint r, hg_uint o) {
  hg_uint boxes = sb + dsBoxesAt(p);
  DsVec lo = dsObstLo(HG_ARG(obst) o), hi = dsObstHi(HG_ARG(obst) o);
  float d2 = dsBoxBox2(dsScratchV(HG_ARG(scratch) boxes + 6u * r), dsScratchV(HG_ARG(scratch) boxes + 6u * r + 3u),
                       lo, hi);
  hg_uint info = robot[p.nodesOff + 2u * r + 1u];
  if ((info & HG_DIST_LEAF) != 0u) {
    hg_uint first = robot[p.nodesOff + 2u * r];
    float tri2 = 3.0e38f;
    hg_uint count = info & HG_DIST_COUNT_MASK;
    HG_UNROLL for (hg_uint k = 0u; k < HG_DIST_MAX_LEAF_TRIANGLES; ++k) {
      if (k < count) tri2 = HG_MINF(tri2, dsTriangleBoxBound2(HG_ARG(robot) HG_ARG(scratch) p, sb, first + k, lo, hi));
    }
    d2 = HG_MAXF(d2, tri2);
  }
  return HG_SQRTF(d2) - dsNodeOffset(p, o);
}

// The exact distance of a robot leaf's triangles to obstacle leaf o, where below best (reported
// space): best with its distance, pair and work (see dsPose) updated.
HG_STRUCT(DsBest) {
  float d;
  hg_uint tri;
  hg_uint obst;
  hg_uint work;
};

HG_FN DsBest dsLeafPair(HG_DIST_BUFS_PARAM DistanceParams p, hg_uint sb, hg_uint rFirst, hg_uint rCount, hg_uint o,
                        DsBest best) {
  float off = dsNodeOffset(p, o);
  hg_uint oFirst = obst[8u * o + 6u], oInfo = obst[8u * o + 7u];
  DsVec lo = dsObstLo(HG_ARG(obst) o), hi = dsObstHi(HG_ARG(obst) o);
  // No `continue` in the unrolled loops: some compilers do not unroll a loop that has one.
  HG_UNROLL for (hg_uint k = 0u; k < HG_DIST_MAX_LEAF_TRIANGLES; ++k) {
    hg_uint t = rFirst + k;
    float bound2 = dsSquare(best.d + off);
    if (k < rCount && dsTriangleBoxBound2(HG_ARG(robot) HG_ARG(scratch) p, sb, t, lo, hi) < bound2) {
      DsVec a = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 0u);
      DsVec b = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 1u);
      DsVec c = dsTriangleCorner(HG_ARG(robot) HG_ARG(scratch) p, sb, t, 2u);
      if ((oInfo & HG_DIST_BREP) == 0u) {
        float d2 = dsTriangleBox2(a, b, c, lo, hi, bound2);
        if (d2 < bound2) {
          best.d = HG_SQRTF(d2) - off;
          best.tri = t;
          best.obst = o;
        }
      } else {
        for (hg_uint u = oFirst; u < oFirst + (oInfo & HG_DIST_COUNT_MASK); ++u) {
          best.work += HG_DIST_LANES;
          hg_uint at = p.brepTrisOff + 9u * u;
          DsVec d = dsV(HG_AS_FLOAT(obst[at]), HG_AS_FLOAT(obst[at + 1u]), HG_AS_FLOAT(obst[at + 2u]));
          DsVec e = dsV(HG_AS_FLOAT(obst[at + 3u]), HG_AS_FLOAT(obst[at + 4u]), HG_AS_FLOAT(obst[at + 5u]));
          DsVec f = dsV(HG_AS_FLOAT(obst[at + 6u]), HG_AS_FLOAT(obst[at + 7u]), HG_AS_FLOAT(obst[at + 8u]));
          float d2 = dsTriangleTriangle2(a, b, c, d, e, f, bound2);
          if (d2 < bound2) {
            best.d = HG_SQRTF(d2);
            bound2 = d2;
            best.tri = t;
            best.obst = HG_DIST_BREP | u;
          }
        }
      }
    }
  }
  return best;
}

// Invocation `inv` of a dispatch: pose poseBase + inv, its four result words into res.
//
// Work and the budget. Mesa's llvmpipe (lavapipe) ends every loop of an invocation once 65535
// loop iterations have run in all its loops together, shared by the SIMD lanes running in
// lockstep, silently. So the small loops are unrolled (a robot leaf's triangles to
// HG_DIST_MAX_LEAF_TRIANGLES), the traversal counts its work (a pop 1, a B-Rep triangle
// HG_DIST_LANES, since lanes run that loop one after another), and with budget > 0 it stops
// once the work reaches it: the result is then the least of the best found and every unexplored pair's lower bound (still never above the true
// distance; HG_DIST_CUT_SHORT). A probe loop of probeLoops iterations at the end tells whether
// the driver cut loops short anyway: then nothing computed can be trusted, and the result is 0
// (HG_DIST_LOOPS_CUT): safe, and flagged.
HG_FN void dsPose(HG_DIST_BUFS_PARAM HG_PARAM(hg_uint* res) DistanceParams p, hg_uint inv) {
  if (inv >= p.poseCount) return;
  hg_uint pose = p.poseBase + inv;
  hg_uint sb = inv * p.scratchWords;
  DsBest best;
  best.d = p.cutoff + p.slack;  // reported space: octree distances less its offset
  best.tri = HG_DIST_NONE;
  best.obst = HG_DIST_NONE;
  best.work = 0u;
  float lost = 3.0e38f;  // the least bound of the pairs left unexplored (full stack, budget)
  hg_uint pairs = 0u, status = 0u;
  if (p.robotNodes > 0u && p.octreeRoots + p.brepRoots > 0u) {
    dsForwardKinematics(HG_DIST_BUFS_ARG p, pose, sb);
    dsPlaceRobot(HG_DIST_BUFS_ARG p, sb);
    hg_uint boxes = sb + dsBoxesAt(p);
    // (robot node, obstacle node, bound bits) triples.
    hg_uint st[3 * HG_DIST_STACK];
    hg_uint sp = 0u;
    HG_UNROLL for (hg_uint root = 0u; root < 2u; ++root) {
      if ((root == 0u ? p.octreeRoots : p.brepRoots) != 0u) {
        hg_uint o = root == 0u ? 0u : p.brepRoot;
        st[3u * sp] = 0u;
        st[3u * sp + 1u] = o;
        st[3u * sp + 2u] = HG_AS_UINT(dsPairBound(HG_ARG(robot) HG_ARG(obst) HG_ARG(scratch) p, sb, 0u, o));
        ++pairs;
        ++sp;
      }
    }
    while (sp > 0u) {
      if (p.budget > 0u && best.work >= p.budget) {
        status |= HG_DIST_CUT_SHORT;
        break;
      }
      best.work += 1u;
      --sp;
      hg_uint r = st[3u * sp], o = st[3u * sp + 1u];
      if (HG_AS_FLOAT(st[3u * sp + 2u]) >= best.d) continue;
      hg_uint rFirst = robot[p.nodesOff + 2u * r], rInfo = robot[p.nodesOff + 2u * r + 1u];
      hg_uint oFirst = obst[8u * o + 6u], oInfo = obst[8u * o + 7u];
      bool rLeaf = (rInfo & HG_DIST_LEAF) != 0u, oLeaf = (oInfo & HG_DIST_LEAF) != 0u;
      if (rLeaf && oLeaf) {
        best = dsLeafPair(HG_DIST_BUFS_ARG p, sb, rFirst, rInfo & HG_DIST_COUNT_MASK, o, best);
        continue;
      }
      // Split the robot's node unless it is a leaf or the obstacle's is the larger (and inner).
      bool splitRobot = !rLeaf;
      if (!rLeaf && !oLeaf) {
        DsVec re = dsSub(dsScratchV(HG_ARG(scratch) boxes + 6u * r + 3u), dsScratchV(HG_ARG(scratch) boxes + 6u * r));
        DsVec oe = dsSub(dsObstHi(HG_ARG(obst) o), dsObstLo(HG_ARG(obst) o));
        splitRobot = dsDot(re, re) >= dsDot(oe, oe);
      }
      hg_uint first = splitRobot ? rFirst : oFirst;
      hg_uint count = splitRobot ? rInfo : oInfo;
      // The children's bounds, sorted by a fixed network (farthest first), so the nearest goes on
      // the stack last and is expanded next; absent children sort first with +inf.
      hg_uint cn[HG_DIST_MAX_CHILDREN];
      float cl[HG_DIST_MAX_CHILDREN];
      HG_UNROLL for (hg_uint i = 0u; i < HG_DIST_MAX_CHILDREN; ++i) {
        cn[i] = first + i;
        cl[i] = 3.0e38f;
        if (i < count) {
          cl[i] = splitRobot ? dsPairBound(HG_ARG(robot) HG_ARG(obst) HG_ARG(scratch) p, sb, first + i, o)
                             : dsPairBound(HG_ARG(robot) HG_ARG(obst) HG_ARG(scratch) p, sb, r, first + i);
          ++pairs;
        }
      }
      if (count > 2u) {
        HG_DIST_SORT8(cl, cn)
      } else {
        HG_DIST_CX(cl, cn, 0, 1)
      }
      HG_UNROLL for (hg_uint i = 0u; i < HG_DIST_MAX_CHILDREN; ++i) {
        if (cl[i] < best.d) {
          if (sp == HG_DIST_STACK) {
            lost = HG_MINF(lost, cl[i]);
          } else {
            st[3u * sp] = splitRobot ? cn[i] : r;
            st[3u * sp + 1u] = splitRobot ? o : cn[i];
            st[3u * sp + 2u] = HG_AS_UINT(cl[i]);
            ++sp;
          }
        }
      }
    }
    // Cut short: what is left on the stack bounds everything not explored.
    for (hg_uint k = 0u; k < sp; ++k) lost = HG_MINF(lost, HG_AS_FLOAT(st[3u * k + 2u]));
  }
  hg_uint probe = 0u;
  for (hg_uint k = 0u; k < p.probeLoops; ++k) ++probe;
  float reported;
  if (probe != p.probeLoops) {
    status |= HG_DIST_LOOPS_CUT;
    reported = 0.0f;
    best.tri = HG_DIST_NONE;
    best.obst = HG_DIST_NONE;
  } else {
    if (lost < best.d) {
      best.d = lost;
      best.tri = HG_DIST_NONE;
      best.obst = HG_DIST_NONE;
    }
    reported = best.tri == HG_DIST_NONE && lost >= 3.0e38f ? p.cutoff : HG_MAXF(0.0f, best.d - p.slack);
  }
  res[4u * pose] = HG_AS_UINT(reported);
  res[4u * pose + 1u] = best.tri;
  res[4u * pose + 2u] = best.obst;
  res[4u * pose + 3u] = status | (pairs < HG_DIST_PAIRS_MASK ? pairs : HG_DIST_PAIRS_MASK);
}

HG_CORE_END

#endif
