// The per-node logic of the octree family, written once in the common subset of C++, OpenCL C
// and GLSL (like segment_core.h) so the reference, both GPU kernels and the recursive reference
// walk compute it from one text. Only buffer declarations and the scan differ between them.
//
// Bit-exact across backends although the projection is in floating point: every product and sum
// is a single IEEE-754 operation in a fixed order with contraction into fused multiply-adds
// forbidden (GLSL `precise`, OpenCL FP_CONTRACT OFF, C++ -ffp-contract=off), and the one
// division only guesses a pixel index that exact multiply-and-compare steps then settle.
#ifndef HG_OCTREE_CORE_H
#define HG_OCTREE_CORE_H
#include "octree/octree_params.h"

#include "common/hg_port.h"

#define HG_OCT_BUFS_PARAM HG_PARAM(const hg_uint* cam) HG_PARAM(const hg_uint* pyr) HG_PARAM(const hg_uint* sta)
#define HG_OCT_BUFS_ARG HG_ARG(cam) HG_ARG(pyr) HG_ARG(sta)
#define HG_OCT_TREE_PARAM HG_PARAM(hg_uint* work) HG_PARAM(hg_uint* tree)
#define HG_OCT_TREE_ARG HG_ARG(work) HG_ARG(tree)
HG_CORE_BEGIN

// Projection result flags.
#define HG_OCT_P_BEHIND 1u   // some corner is not in front of the camera (w <= 1 mm)
#define HG_OCT_P_VISIBLE 2u  // in front and touching the image
#define HG_OCT_P_INSIDE 4u   // every touched pixel is inside the image

// Votes of one camera on one node.
#define HG_OCT_V_ABSTAIN 0u    // cannot judge the node nor any part of it
#define HG_OCT_V_UNDECIDED 1u  // cannot vouch for all of it, but may for a part
#define HG_OCT_V_FREE 2u
#define HG_OCT_V_OCCUPIED 3u
#define HG_OCT_V_MIXED 4u
// (5: a mixed vote over at most 2x2 pixels, see octVoteCode.)
#define HG_OCT_V_OUT 6u        // abstains whatever its images show: out of view, or hidden by a
                               // static obstacle; kept so only on leaves (see octCheckNode)

// Query results: 0 the rectangle misses the image, else 1 + NodeState.
#define HG_OCT_Q_NONE 0u
#define HG_OCT_Q_EMPTY 1u
#define HG_OCT_Q_FULL 2u
#define HG_OCT_Q_MIXED 3u

#define HG_OCT_STACK 64

// Touched pixels [x0, x1) x [y0, y1), clipped to the image.
HG_STRUCT(OctRect) {
  hg_int x0;
  hg_int y0;
  hg_int x1;
  hg_int y1;
  hg_uint flags;
};

HG_FN hg_int octMinI(hg_int a, hg_int b) { return a < b ? a : b; }
HG_FN hg_int octMaxI(hg_int a, hg_int b) { return a > b ? a : b; }
HG_FN hg_uint octMinU(hg_uint a, hg_uint b) { return a < b ? a : b; }

// Pixels within 1/64 pixel of the projection count as touched: the float projection is within
// about 1e-3 pixel of the exact one for a cell of a few metres.
#define HG_OCT_C_LO 0.484375f  // 0.5 - 1/64
#define HG_OCT_C_HI 0.515625f  // 0.5 + 1/64

// The touched pixel span [lo, hi] of the image coordinate x/w along an axis of W pixels, pixel i
// covering [i - 0.5, i + 0.5) grown by 1/64: lo is the largest i with (i - C_LO) * w <= x, hi the
// largest with (i - C_HI) * w <= x, both clamped to [-1, W] (-1 and W stand for "before" and
// "after the image"). `guess` approximates x/w; exact multiply-and-compare steps settle the
// result, so it does not depend on how precisely a backend divides. hi is lo or lo + 1, since
// the two offsets differ by less than a pixel.
HG_FN hg_int octPixelLo(float x, float w, float guess, hg_int W) {
  HG_PRECISE float g = guess + HG_OCT_C_LO;
  g = g < -2.0f ? -2.0f : g;
  g = g > HG_F(W + 1) ? HG_F(W + 1) : g;
  hg_int i = octMaxI(-1, octMinI(W, HG_I(HG_FLOORF(g))));
  for (;;) {
    HG_PRECISE float t = (HG_F(i) - HG_OCT_C_LO) * w;
    if (i <= -1 || t <= x) break;
    i -= 1;
  }
  for (;;) {
    HG_PRECISE float t = (HG_F(i + 1) - HG_OCT_C_LO) * w;
    if (i >= W || t > x) break;
    i += 1;
  }
  return i;
}
HG_FN hg_int octPixelHi(float x, float w, hg_int lo, hg_int W) {
  HG_PRECISE float t = (HG_F(lo + 1) - HG_OCT_C_HI) * w;
  return (lo < W && t <= x) ? lo + 1 : lo;
}

// The touched pixels of the box [g, g + span]^3 (finest-grid units) in camera table entry cb.
HG_FN OctRect octProject(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint gx, hg_uint gy, hg_uint gz, hg_uint span) {
  OctRect r;
  r.x0 = 0;
  r.y0 = 0;
  r.x1 = 0;
  r.y1 = 0;
  r.flags = 0u;
  hg_int W = HG_I(cam[cb + HG_OCT_CAM_WIDTH]);
  hg_int H = HG_I(cam[cb + HG_OCT_CAM_HEIGHT]);
  float p0 = HG_AS_FLOAT(cam[cb + 0u]), p1 = HG_AS_FLOAT(cam[cb + 1u]), p2 = HG_AS_FLOAT(cam[cb + 2u]),
              p3 = HG_AS_FLOAT(cam[cb + 3u]);
  float p4 = HG_AS_FLOAT(cam[cb + 4u]), p5 = HG_AS_FLOAT(cam[cb + 5u]), p6 = HG_AS_FLOAT(cam[cb + 6u]),
              p7 = HG_AS_FLOAT(cam[cb + 7u]);
  float p8 = HG_AS_FLOAT(cam[cb + 8u]), p9 = HG_AS_FLOAT(cam[cb + 9u]), p10 = HG_AS_FLOAT(cam[cb + 10u]),
              p11 = HG_AS_FLOAT(cam[cb + 11u]);
  // Each product and partial sum once: corner k's u is ((p0 x + p1 y) + p2 z) + p3 with the same
  // operations in the same order whichever corner shares them.
  float fx0 = HG_F(gx), fx1 = HG_F(gx + span), fy0 = HG_F(gy), fy1 = HG_F(gy + span);
  float fz0 = HG_F(gz), fz1 = HG_F(gz + span);
  HG_PRECISE float ux[2] = {p0 * fx0, p0 * fx1};
  HG_PRECISE float uy[2] = {p1 * fy0, p1 * fy1};
  HG_PRECISE float uz[2] = {p2 * fz0, p2 * fz1};
  HG_PRECISE float vx[2] = {p4 * fx0, p4 * fx1};
  HG_PRECISE float vy[2] = {p5 * fy0, p5 * fy1};
  HG_PRECISE float vz[2] = {p6 * fz0, p6 * fz1};
  HG_PRECISE float wx[2] = {p8 * fx0, p8 * fx1};
  HG_PRECISE float wy[2] = {p9 * fy0, p9 * fy1};
  HG_PRECISE float wz[2] = {p10 * fz0, p10 * fz1};
  HG_PRECISE float ws[8];
  for (hg_uint k = 0u; k < 8u; ++k) {
    ws[k] = ((wx[k & 1u] + wy[(k >> 1u) & 1u]) + wz[k >> 2u]) + p11;
    if (!(ws[k] > 0.001f)) {
      r.flags = HG_OCT_P_BEHIND;
      return r;
    }
  }
  hg_int xmin = W, xmax = -1, ymin = H, ymax = -1;
  for (hg_uint k = 0u; k < 8u; ++k) {
    HG_PRECISE float u = ((ux[k & 1u] + uy[(k >> 1u) & 1u]) + uz[k >> 2u]) + p3;
    HG_PRECISE float v = ((vx[k & 1u] + vy[(k >> 1u) & 1u]) + vz[k >> 2u]) + p7;
    HG_PRECISE float w = ws[k];
    HG_PRECISE float inv = 1.0f / w;
    hg_int lo = octPixelLo(u, w, u * inv, W);
    xmin = octMinI(xmin, lo);
    xmax = octMaxI(xmax, octPixelHi(u, w, lo, W));
    lo = octPixelLo(v, w, v * inv, H);
    ymin = octMinI(ymin, lo);
    ymax = octMaxI(ymax, octPixelHi(v, w, lo, H));
  }
  if (xmax < 0 || ymax < 0 || xmin > W - 1 || ymin > H - 1) {
    // Out of view: the extent (clamped to [-1, W]) for octChangeRect's margin.
    r.x0 = xmin;
    r.y0 = ymin;
    r.x1 = xmax + 1;
    r.y1 = ymax + 1;
    return r;
  }
  r.flags = HG_OCT_P_VISIBLE;
  if (xmin >= 0 && ymin >= 0 && xmax <= W - 1 && ymax <= H - 1) r.flags |= HG_OCT_P_INSIDE;
  r.x0 = octMaxI(xmin, 0);
  r.y0 = octMaxI(ymin, 0);
  r.x1 = octMinI(xmax, W - 1) + 1;
  r.y1 = octMinI(ymax, H - 1) + 1;
  return r;
}

// The CPU backend's fast path (octree_fast.cpp) includes this text with HG_OCT_FAST_PROJECT
// naming a vectorized projection with the same results; everything else is shared.
#if defined(__cplusplus) && defined(HG_OCT_FAST_PROJECT)
OctRect HG_OCT_FAST_PROJECT(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint gx, hg_uint gy, hg_uint gz, hg_uint span);
#define HG_OCT_PROJECT HG_OCT_FAST_PROJECT
#else
#define HG_OCT_PROJECT octProject
#endif

// One bit of a pyramid node: plane 0 any, 1 all, 2 changed (see quadtree_params.h).
HG_FN hg_uint octBit(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint pbase, hg_uint l, hg_uint plane, hg_uint x, hg_uint y) {
  hg_uint lb = cb + HG_OCT_CAM_LEVEL + 5u * l;
  hg_uint word = pyr[pbase + cam[lb + 3u] + plane * cam[lb + 4u] + y * cam[lb + 2u] + (x >> 5u)];
  return (word >> (x & 31u)) & 1u;
}

// One pyramid node of a walk (see octWalk), given what the walk has seen so far (bit 0: an empty
// pixel, bit 1: a full one): returns the new `seen` | action << 2, action 0: the node is
// settled, 1: the walk's answer is known (a change, or both kinds of pixel), 2: look inside it.
HG_FN hg_uint octVisit(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint pbase, hg_uint l, hg_uint x, hg_uint y, bool inside,
                        hg_uint changes, hg_uint seen) {
  if (changes != 0u) {
    if (octBit(HG_OCT_BUFS_ARG cb, pbase, l, 2u, x, y) == 0u) return seen;
    return seen | ((inside || l == 0u) ? 4u : 8u);
  }
  if (octBit(HG_OCT_BUFS_ARG cb, pbase, l, 1u, x, y) != 0u) {
    seen |= 2u;
  } else if (octBit(HG_OCT_BUFS_ARG cb, pbase, l, 0u, x, y) == 0u) {
    seen |= 1u;
  } else {
    return seen | (inside ? 4u : 8u);
  }
  return seen == 3u ? (seen | 4u) : seen;
}

// Level 0 read row by row over r: the same answers as octWalk's descent (one bit per pixel,
// 32 pixels per word), cheaper for rectangles of a few rows.
HG_FN hg_uint octScanRows(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint pbase, OctRect r, hg_uint changes) {
  hg_uint lb = cb + HG_OCT_CAM_LEVEL;
  hg_uint pitch = cam[lb + 2u];
  hg_uint base = pbase + cam[lb + 3u] + (changes != 0u ? 2u * cam[lb + 4u] : 0u);
  hg_uint x0 = HG_U(r.x0), x1 = HG_U(r.x1);
  hg_uint w0 = x0 >> 5u, w1 = (x1 - 1u) >> 5u;
  hg_uint seen = 0u;
  for (hg_uint y = HG_U(r.y0); y < HG_U(r.y1); ++y)
    for (hg_uint wi = w0; wi <= w1; ++wi) {
      hg_uint lo = wi == w0 ? (x0 & 31u) : 0u, hi = wi == w1 ? ((x1 - 1u) & 31u) : 31u;
      hg_uint mask = (0xFFFFFFFFu >> (31u - hi)) & (0xFFFFFFFFu << lo);
      hg_uint v = pyr[base + y * pitch + wi] & mask;
      if (changes != 0u) {
        if (v != 0u) return 1u;
        continue;
      }
      if (v != 0u) seen |= 2u;
      if (v != mask) seen |= 1u;
      if (seen == 3u) return HG_OCT_Q_MIXED;
    }
  if (changes != 0u) return 0u;
  return seen == 2u ? HG_OCT_Q_FULL : HG_OCT_Q_EMPTY;
}

// Walks the pyramid at word offset pbase over the pixels of r (already clipped, non-empty).
// changes == 0: returns HG_OCT_Q_EMPTY/FULL/MIXED for the pixels' states; changes != 0:
// returns 1 when some pixel changed since the previous frame, else 0. Looks first at the at most
// 2x2 nodes of the finest level whose nodes are at least as large as r, which settle most
// rectangles; what they leave open is read row by row at level 0 when r has few rows, else by
// descending from them, stopping at coherent nodes and as soon as the answer is known.
HG_FN hg_uint octWalk(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint pbase, OctRect r, hg_uint changes) {
  hg_uint W = cam[cb + HG_OCT_CAM_WIDTH], H = cam[cb + HG_OCT_CAM_HEIGHT];
  hg_uint levels = cam[cb + HG_OCT_CAM_LEVELS];
  hg_uint x0 = HG_U(r.x0), y0 = HG_U(r.y0), x1 = HG_U(r.x1), y1 = HG_U(r.y1);
  hg_uint ext = (x1 - x0) > (y1 - y0) ? (x1 - x0) : (y1 - y0);
  hg_uint L = 0u;
  while (L + 1u < levels && (1u << L) < ext) L += 1u;
  hg_uint seen = 0u;  // bit 0: an empty pixel, bit 1: a full one
  bool open = false;
  for (hg_uint y = y0 >> L; y <= (y1 - 1u) >> L; ++y)
    for (hg_uint x = x0 >> L; x <= (x1 - 1u) >> L; ++x) {
      bool inside = (x << L) >= x0 && octMinU((x + 1u) << L, W) <= x1 && (y << L) >= y0 && octMinU((y + 1u) << L, H) <= y1;
      hg_uint v = octVisit(HG_OCT_BUFS_ARG cb, pbase, L, x, y, inside, changes, seen);
      seen = v & 3u;
      if ((v >> 2u) == 1u) return changes != 0u ? 1u : HG_OCT_Q_MIXED;
      if ((v >> 2u) == 2u) open = true;
    }
  if (!open) return changes != 0u ? 0u : (seen == 2u ? HG_OCT_Q_FULL : HG_OCT_Q_EMPTY);
  if (y1 - y0 <= 32u) return octScanRows(HG_OCT_BUFS_ARG cb, pbase, r, changes);
  hg_uint stx[HG_OCT_STACK];
  hg_uint sty[HG_OCT_STACK];
  hg_uint n = 0u;
  for (hg_uint y = y0 >> L; y <= (y1 - 1u) >> L; ++y)
    for (hg_uint x = x0 >> L; x <= (x1 - 1u) >> L; ++x) {
      stx[n] = x | (L << 16u);
      sty[n] = y;
      n += 1u;
    }
  seen = 0u;
  while (n > 0u) {
    n -= 1u;
    hg_uint l = stx[n] >> 16u, x = stx[n] & 0xFFFFu, y = sty[n];
    hg_uint nx0 = x << l, ny0 = y << l;
    hg_uint nx1 = octMinU((x + 1u) << l, W), ny1 = octMinU((y + 1u) << l, H);
    bool inside = nx0 >= x0 && nx1 <= x1 && ny0 >= y0 && ny1 <= y1;
    hg_uint v = octVisit(HG_OCT_BUFS_ARG cb, pbase, l, x, y, inside, changes, seen);
    seen = v & 3u;
    if ((v >> 2u) == 1u) return changes != 0u ? 1u : HG_OCT_Q_MIXED;
    if ((v >> 2u) == 2u) {
      hg_uint cl = l - 1u;
      hg_uint lw = cam[cb + HG_OCT_CAM_LEVEL + 5u * cl], lh = cam[cb + HG_OCT_CAM_LEVEL + 5u * cl + 1u];
      for (hg_uint cy = 2u * y; cy < 2u * y + 2u; ++cy)
        for (hg_uint cx = 2u * x; cx < 2u * x + 2u; ++cx) {
          if (cx >= lw || cy >= lh) continue;
          hg_uint cx0 = cx << cl, cy0 = cy << cl;
          hg_uint cx1 = octMinU((cx + 1u) << cl, W), cy1 = octMinU((cy + 1u) << cl, H);
          if (cx1 <= x0 || cx0 >= x1 || cy1 <= y0 || cy0 >= y1) continue;
          stx[n] = cx | (cl << 16u);
          sty[n] = cy;
          n += 1u;
        }
    }
  }
  if (changes != 0u) return 0u;
  return seen == 2u ? HG_OCT_Q_FULL : HG_OCT_Q_EMPTY;
}

// Whether some pixel of r (clipped, non-empty) may have changed since the previous frame: the
// change bits of the pyramid nodes that r touches at HG_OCT_CHANGE_LEVELS levels below the
// level whose nodes are as large as r, so at most a few words in a few rows. It may answer yes
// for a change just outside r (those nodes overhang it), which only costs a check: a camera
// said changed votes afresh.
#ifndef HG_OCT_CHANGE_LEVELS
#define HG_OCT_CHANGE_LEVELS 2u
#endif
HG_FN bool octChanged(HG_OCT_BUFS_PARAM hg_uint cb, hg_uint pbase, OctRect r) {
  hg_uint levels = cam[cb + HG_OCT_CAM_LEVELS];
  hg_uint x0 = HG_U(r.x0), y0 = HG_U(r.y0), x1 = HG_U(r.x1), y1 = HG_U(r.y1);
  hg_uint ext = (x1 - x0) > (y1 - y0) ? (x1 - x0) : (y1 - y0);
  hg_uint L = 0u;
  while (L + 1u < levels && (1u << L) < ext) L += 1u;
  L = L > HG_OCT_CHANGE_LEVELS ? L - HG_OCT_CHANGE_LEVELS : 0u;
  hg_uint lb = cb + HG_OCT_CAM_LEVEL + 5u * L;
  hg_uint pitch = cam[lb + 2u];
  hg_uint base = pbase + cam[lb + 3u] + 2u * cam[lb + 4u];
  hg_uint nx0 = x0 >> L, nx1 = (x1 - 1u) >> L;
  hg_uint w0 = nx0 >> 5u, w1 = nx1 >> 5u;
  for (hg_uint y = y0 >> L; y <= (y1 - 1u) >> L; ++y)
    for (hg_uint wi = w0; wi <= w1; ++wi) {
      hg_uint lo = wi == w0 ? (nx0 & 31u) : 0u, hi = wi == w1 ? (nx1 & 31u) : 31u;
      hg_uint mask = (0xFFFFFFFFu >> (31u - hi)) & (0xFFFFFFFFu << lo);
      if ((pyr[base + y * pitch + wi] & mask) != 0u) return true;
    }
  return false;
}

// Whether a static obstacle hides some part of static node st from camera c.
HG_FN bool octPartlyHidden(HG_OCT_BUFS_PARAM hg_uint st, hg_uint c) { return ((sta[3u * st + 1u] >> c) & 1u) != 0u; }

// Camera c's vote on a node with touched pixels pr and static occlusion node st.
HG_FN hg_uint octVote(HG_OCT_BUFS_PARAM hg_uint c, OctRect pr, hg_uint st) {
  hg_uint cb = c * HG_OCT_CAM_WORDS;
  hg_uint flags = cam[cb + HG_OCT_CAM_FLAGS];
  if ((flags & HG_OCT_CAM_PRESENT) == 0u) return HG_OCT_V_ABSTAIN;
  if ((pr.flags & HG_OCT_P_BEHIND) != 0u) return HG_OCT_V_UNDECIDED;
  bool full = ((sta[3u * st + 2u] >> c) & 1u) != 0u;
  if ((pr.flags & HG_OCT_P_VISIBLE) == 0u || full) return HG_OCT_V_OUT;
  hg_uint s = octWalk(HG_OCT_BUFS_ARG cb, cam[cb + HG_OCT_CAM_SIL], pr, 0u);
  if (s == HG_OCT_Q_FULL) return HG_OCT_V_OCCUPIED;
  if (s == HG_OCT_Q_MIXED) return HG_OCT_V_MIXED;
  hg_uint robot =
      (flags & HG_OCT_CAM_ROBOT) != 0u ? octWalk(HG_OCT_BUFS_ARG cb, cam[cb + HG_OCT_CAM_ROBOT_OFF], pr, 0u) : HG_OCT_Q_EMPTY;
  // The camera's own abstentions (pixels its segmentation cannot tell from background) weigh
  // like the arm's: never free, and all of them over the node is no judgement at all.
  hg_uint unsure = (flags & HG_OCT_CAM_ABSTAIN) != 0u
                       ? octWalk(HG_OCT_BUFS_ARG cb, cam[cb + HG_OCT_CAM_ABSTAIN_OFF], pr, 0u)
                       : HG_OCT_Q_EMPTY;
  bool hidden = octPartlyHidden(HG_OCT_BUFS_ARG st, c);
  if ((pr.flags & HG_OCT_P_INSIDE) != 0u && robot == HG_OCT_Q_EMPTY && unsure == HG_OCT_Q_EMPTY && !hidden)
    return HG_OCT_V_FREE;
  // What no part of the node can escape: the arm or the camera's abstention over all of it, or a
  // static obstacle's shadow that the static octree does not resolve any finer.
  if (robot == HG_OCT_Q_FULL || unsure == HG_OCT_Q_FULL || (hidden && sta[3u * st] == 0u)) return HG_OCT_V_ABSTAIN;
  return HG_OCT_V_UNDECIDED;
}

// The pixels whose changes concern a node with children, or none (x0 == x1): the rectangle
// grown by 1 + 1/32 of its extent (or from its extent when out of view), so that it holds every
// descendant's touched pixels, which rounding may put a hair outside the node's own. Children
// then test only the cameras that had a change there (octCheckNode).
HG_FN OctRect octChangeRect(OctRect r, hg_int W, hg_int H) {
  hg_int ext = octMaxI(r.x1 - r.x0, r.y1 - r.y0);
  hg_int g = 1 + ext / 32;
  OctRect o;
  o.x0 = octMaxI(r.x0 - g, 0);
  o.y0 = octMaxI(r.y0 - g, 0);
  o.x1 = octMinI(r.x1 + g, W);
  o.y1 = octMinI(r.y1 + g, H);
  o.flags = HG_OCT_P_VISIBLE;
  if (o.x0 >= o.x1 || o.y0 >= o.y1) o.x1 = o.x0;
  return o;
}

// Whether camera c has a changed pixel under a node with projection r. A node across the
// camera's plane has no rectangle and the camera's vote on it ignores the image, but its
// children's votes do not: a node with children must see any change in that image, a leaf none.
// A node with children looks at octChangeRect, so that its answer holds for its descendants.
HG_FN bool octCameraChanged(HG_OCT_BUFS_PARAM hg_uint c, OctRect r, bool hasChildren) {
  hg_uint cb = c * HG_OCT_CAM_WORDS;
  hg_uint flags = cam[cb + HG_OCT_CAM_FLAGS];
  if ((flags & HG_OCT_CAM_PRESENT) == 0u) return false;
  hg_int W = HG_I(cam[cb + HG_OCT_CAM_WIDTH]), H = HG_I(cam[cb + HG_OCT_CAM_HEIGHT]);
  if ((r.flags & HG_OCT_P_BEHIND) != 0u) {
    if (!hasChildren) return false;
    r.x0 = 0;
    r.y0 = 0;
    r.x1 = W;
    r.y1 = H;
  } else if (hasChildren) {
    r = octChangeRect(r, W, H);
    if (r.x0 == r.x1) return false;
  } else if ((r.flags & HG_OCT_P_VISIBLE) == 0u) {
    return false;
  }
  // The silhouette pyramid's change plane holds the robot mask's changes too (OctreeInputs).
  return octChanged(HG_OCT_BUFS_ARG cb, cam[cb + HG_OCT_CAM_SIL], r);
}

// Cameras a node must test for changes: those its parent found changed (see octCheckNode);
// cameras from HG_OCT_MASK_CAMERAS on have no bit and are always tested.
HG_FN bool octCandidate(hg_uint cand, hg_uint c) { return c >= HG_OCT_MASK_CAMERAS || ((cand >> c) & 1u) != 0u; }
HG_FN hg_uint octMaskBit(hg_uint c) { return c < HG_OCT_MASK_CAMERAS ? (1u << c) : 0u; }

HG_FN bool octPresent(HG_OCT_BUFS_PARAM hg_uint c) {
  return (cam[c * HG_OCT_CAM_WORDS + HG_OCT_CAM_FLAGS] & HG_OCT_CAM_PRESENT) != 0u;
}

// The votes so far on one node.
HG_STRUCT(OctVotes) {
  hg_uint free;        // cameras that voted free
  hg_uint seers;       // cameras that judged all of it: free, occupied or mixed votes
  hg_uint evidence;    // a mixed vote over more than 2x2 pixels
  hg_uint visibility;  // an undecided vote
  hg_uint seen;        // some camera sees foreground on it
  hg_uint freeCam;     // the first camera that voted free, + 1 (0: none)
  hg_uint occupied;    // cameras that see foreground on all of it and no static obstacle over a
                       // part: they see foreground on every part too (octMayFree)
  hg_uint mayFree;     // cameras that may vote free on a part: free, mixed and undecided votes
};

HG_FN OctVotes octNoVotes() {
  OctVotes a;
  a.free = 0u;
  a.seers = 0u;
  a.evidence = 0u;
  a.visibility = 0u;
  a.seen = 0u;
  a.freeCam = 0u;
  a.occupied = 0u;
  a.mayFree = 0u;
  return a;
}

// A camera's vote as kept in a node's vote word: the HG_OCT_V_* value, with a MIXED vote over at
// most 2x2 pixels as HG_OCT_V_MIXED + 1 (children of such a node cannot be told apart any
// better in that camera, so it is no evidence for a split).
HG_FN hg_uint octVoteCode(HG_OCT_BUFS_PARAM hg_uint c, OctRect r, hg_uint st) {
  hg_uint v = octVote(HG_OCT_BUFS_ARG c, r, st);
  return (v == HG_OCT_V_MIXED && r.x1 - r.x0 <= 2 && r.y1 - r.y0 <= 2) ? v + 1u : v;
}

// `partlyHidden`: a static obstacle hides a part of the node from camera c (its static node's
// partial bit), so the camera may not see some part at all.
HG_FN OctVotes octAddVote(OctVotes a, hg_uint c, hg_uint code, bool partlyHidden) {
  if (code == HG_OCT_V_FREE) {
    if (a.free == 0u) a.freeCam = c + 1u;
    a.free += 1u;
    a.seers += 1u;
  }
  if (code == HG_OCT_V_MIXED) a.evidence = 1u;
  if (code == HG_OCT_V_MIXED || code == HG_OCT_V_MIXED + 1u || code == HG_OCT_V_OCCUPIED) {
    a.seen = 1u;
    a.seers += 1u;
  }
  if (code == HG_OCT_V_UNDECIDED) a.visibility = 1u;
  if (code == HG_OCT_V_OCCUPIED) {
    if (!partlyHidden) a.occupied += 1u;
  } else if (code == HG_OCT_V_FREE || code == HG_OCT_V_MIXED || code == HG_OCT_V_MIXED + 1u || code == HG_OCT_V_UNDECIDED)
    a.mayFree += 1u;
  return a;
}

HG_FN hg_uint octStoredVote(hg_uint votes, hg_uint c) {
  return c < HG_OCT_VOTE_CAMERAS ? (votes >> (HG_OCT_VOTE_BITS * c)) & 7u : HG_OCT_VOTE_NONE;
}
HG_FN hg_uint octStoreVote(hg_uint votes, hg_uint c, hg_uint code) {
  if (c >= HG_OCT_VOTE_CAMERAS) return votes;
  hg_uint sh = HG_OCT_VOTE_BITS * c;
  return (votes & ~(7u << sh)) | (code << sh);
}

// The votes a node with children keeps: HG_OCT_V_OUT as a plain abstention, since it says
// nothing of the children (a hair of a child may touch the image, a child's static node may
// not hide it).
HG_FN hg_uint octSplitVotes(hg_uint votes) {
  for (hg_uint c = 0u; c < HG_OCT_VOTE_CAMERAS; ++c)
    if (octStoredVote(votes, c) == HG_OCT_V_OUT) votes = octStoreVote(votes, c, HG_OCT_V_ABSTAIN);
  return votes;
}

// A vote a node's children take over without looking (cameras below HG_OCT_INHERIT_CAMERAS): free
// (all background, inside the image, nothing over it: so over every part), an abstention of a
// present camera (out of view, the arm or the camera's own abstention over all of it, a static
// obstacle's shadow the static octree resolves no finer: so over every part), or occupied wholly
// inside the image with no static obstacle over a part (all foreground, judged: so every part
// is; `occInside` bit c says the node's projection in camera c is inside the image, or that it
// took the vote over itself). A part's touched pixels are the node's give or take a hair of
// rounding, while the geometry it stands for lies inside the node's: taking the vote over is
// sound, and it spares the part's projection in that camera.
HG_FN bool octInheritable(HG_OCT_BUFS_PARAM hg_uint st, hg_uint c, hg_uint code, hg_uint occInside) {
  return c < HG_OCT_INHERIT_CAMERAS &&
         (code == HG_OCT_V_FREE || code == HG_OCT_V_ABSTAIN ||
          (code == HG_OCT_V_OCCUPIED && ((occInside >> c) & 1u) != 0u && !octPartlyHidden(HG_OCT_BUFS_ARG st, c)));
}

// The votes a node with children hands them (octree.emit writes the word into each child's
// HG_OCT_I_NEXT, which octree.check reads before its own use of it): the inheritable ones, the
// rest HG_OCT_VOTE_NONE.
HG_FN hg_uint octPassVotes(HG_OCT_BUFS_PARAM hg_uint votes, hg_uint st, hg_uint occInside) {
  hg_uint pass = HG_OCT_VOTES_NONE;
  for (hg_uint c = 0u; c < HG_OCT_INHERIT_CAMERAS; ++c)
    if (octInheritable(HG_OCT_BUFS_ARG st, c, octStoredVote(votes, c), occInside))
      pass = octStoreVote(pass, c, octStoredVote(votes, c));
  return pass;
}
HG_FN hg_uint octPassed(hg_uint pass, hg_uint c) { return c < HG_OCT_INHERIT_CAMERAS ? octStoredVote(pass, c) : HG_OCT_VOTE_NONE; }
// A child's vote in camera c taken over from its parent last time may be stale: the parent's
// vote stopped being inheritable this frame (bit HG_OCT_RESET_SHIFT + c of the child's candidates).
HG_FN bool octReset(hg_uint cand, hg_uint c) { return c < HG_OCT_INHERIT_CAMERAS && ((cand >> (HG_OCT_RESET_SHIFT + c)) & 1u) != 0u; }

// The votes taken over from the parent, counted first in camera order (they cost nothing and may
// settle the verdict alone; the pass word is also the node's vote word for those cameras).
HG_FN OctVotes octTakeOver(HG_OCT_BUFS_PARAM OctVotes a, hg_uint pass, hg_uint st) {
  for (hg_uint c = 0u; c < HG_OCT_INHERIT_CAMERAS; ++c)
    if (octPassed(pass, c) != HG_OCT_VOTE_NONE) a = octAddVote(a, c, octPassed(pass, c), octPartlyHidden(HG_OCT_BUFS_ARG st, c));
  return a;
}
HG_FN hg_uint octTakenCount(hg_uint pass) {
  hg_uint n = 0u;
  for (hg_uint c = 0u; c < HG_OCT_INHERIT_CAMERAS; ++c) n += octPassed(pass, c) != HG_OCT_VOTE_NONE ? 1u : 0u;
  return n;
}

// Whether the votes so far free the node: k free votes, or all of the cameras that judged it
// when fewer than k did (k = 1: one free vote, the paper's rule); with the majority rule the free
// votes must also outnumber the cameras that see foreground on it. Votes are taken in one order
// until the verdict is settled (octVotingDone), so every backend and the full re-evaluation stop
// at the same camera.
HG_FN bool octFreed(OctreeLevelParams p, OctVotes a) {
  return a.free != 0u && (a.free >= p.freeVotes || a.free >= a.seers) && (p.majority == 0u || 2u * a.free > a.seers);
}

// Whether a node, or some part of it, can still be freed when at most `mayFree` cameras may vote
// free on it and `occupied` see foreground on all of it with no static obstacle over a part (so
// they judge every part and see foreground there: a part's touched pixels are some of the node's,
// give or take a hair of rounding, which can only add a pixel and make the vote mixed). A part's
// free votes f then face at least f + occupied judges: it needs f >= k unless none sees it
// occupied, and with the majority rule f > occupied. Where this fails, no part of the node can be
// freed, so it does not split: the whole tree's verdicts, with fewer nodes.
HG_FN bool octMayFree(OctreeLevelParams p, hg_uint mayFree, hg_uint occupied) {
  return mayFree != 0u && (mayFree >= p.freeVotes || occupied == 0u) && (p.majority == 0u || mayFree > occupied);
}

// Whether the votes so far settle the verdict whatever the `remaining` cameras vote: k free votes
// that (with the majority rule) outnumber every other judge there could be, or foreground that
// no possible set of free votes can outvote (octMayFree). Votes are counted in one order on every
// backend and in the full re-evaluation alike (those taken over from the parent, then the others
// in camera order), and voting stops there.
HG_FN bool octVotingDone(OctreeLevelParams p, OctVotes a, hg_uint remaining) {
  if (a.free >= p.freeVotes && (p.majority == 0u || 2u * a.free > a.seers + remaining)) return true;
  return a.occupied != 0u && !octMayFree(p, a.mayFree + remaining, a.occupied);
}

// Whether a free node keeps only the vote of the camera that freed it (the paper's rule alone).
HG_FN bool octSingleFreeVote(OctreeLevelParams p) { return p.freeVotes == 1u && p.majority == 0u; }

// Whether the votes ask for a split: finer nodes could be told apart (octree.h). Nodes at
// `splitDepth` and below do not split (maxDepth, or where the node budget ran out).
HG_FN bool octSplitAsked(OctreeLevelParams p, OctVotes a, hg_uint splitDepth) {
  return p.depth < splitDepth && (a.evidence != 0u || (a.visibility != 0u && p.depth < p.unknownDepth));
}

// The node's new state from the votes (octree.h states the rules).
HG_FN hg_uint octVerdict(OctreeLevelParams p, OctVotes a, hg_uint splitDepth) {
  if (octFreed(p, a)) return HG_OCT_FREE;
  bool split = octSplitAsked(p, a, splitDepth) && octMayFree(p, a.mayFree, a.occupied);
  return split ? HG_OCT_MIXED : (a.seen != 0u ? HG_OCT_OCCUPIED : HG_OCT_UNKNOWN);
}

// The node decided afresh (the recursive reference walk's step), taking over the votes its parent
// passes: its state, and what it passes its own children if it splits.
HG_STRUCT(OctDecision) {
  hg_uint state;
  hg_uint pass;
};
HG_FN OctDecision octDecide(HG_OCT_BUFS_PARAM OctreeLevelParams p, hg_uint gx, hg_uint gy, hg_uint gz, hg_uint span,
                            hg_uint st, hg_uint pass) {
  // In octCheckNode's order: the votes taken over first, then the others until settled.
  OctVotes a = octTakeOver(HG_OCT_BUFS_ARG octNoVotes(), pass, st);
  hg_uint votes = pass;
  hg_uint occInside = 0u;
  for (hg_uint t = 0u; t < HG_OCT_INHERIT_CAMERAS; ++t)
    if (octPassed(pass, t) != HG_OCT_VOTE_NONE) occInside |= octMaskBit(t);
  hg_uint left = p.cameras - octTakenCount(pass);
  for (hg_uint c = 0u; c < p.cameras && !octVotingDone(p, a, left); ++c) {
    if (octPassed(pass, c) != HG_OCT_VOTE_NONE) continue;
    left -= 1u;
    if (!octPresent(HG_OCT_BUFS_ARG c)) continue;  // no vote, none handed down (as octCheckNode)
    OctRect r = octProject(HG_OCT_BUFS_ARG c * HG_OCT_CAM_WORDS, gx, gy, gz, span);
    hg_uint code = octVoteCode(HG_OCT_BUFS_ARG c, r, st);
    if ((r.flags & HG_OCT_P_INSIDE) != 0u) occInside |= octMaskBit(c);
    votes = octStoreVote(votes, c, code);
    a = octAddVote(a, c, code, octPartlyHidden(HG_OCT_BUFS_ARG st, c));
  }
  OctDecision d;
  d.state = octVerdict(p, a, p.maxDepth);
  d.pass = octPassVotes(HG_OCT_BUFS_ARG octSplitVotes(votes), st, occInside);
  return d;
}

HG_FN hg_uint octNodeBase(hg_uint i) { return HG_OCT_HEADER_WORDS + HG_OCT_NODE_WORDS * i; }
HG_FN hg_uint octItemBase(hg_uint i) { return HG_OCT_WH_WORDS + HG_OCT_ITEM_WORDS * i; }
// The ring of free blocks: after the pool of `capacity` nodes, one word per block it can hold.
HG_FN hg_uint octRingBlocks(hg_uint capacity) { return (capacity - 1u) / 8u; }
HG_FN hg_uint octRingBase(hg_uint capacity) { return HG_OCT_HEADER_WORDS + HG_OCT_NODE_WORDS * capacity; }

// A node's share of its level's leaf counts (HG_OCT_B_LEAF, _OCC, _UNK).
HG_FN hg_uint octLeafBits(hg_uint state, bool hasChildren) {
  if (hasChildren) return 0u;
  return HG_OCT_B_LEAF | (state == HG_OCT_OCCUPIED ? HG_OCT_B_OCC : 0u) | (state == HG_OCT_UNKNOWN ? HG_OCT_B_UNK : 0u);
}

// What a released block takes with it, as octree.scan reads it from the releasing item: its
// leaves, occupied and unknown leaves (HG_OCT_GONE_* fields), and which of its nodes have
// children of their own (bits 16..23): only those get items of their own, to release below.
#define HG_OCT_GONE_OCC_SHIFT 4u
#define HG_OCT_GONE_UNK_SHIFT 8u
#define HG_OCT_GONE_MASK_SHIFT 16u
HG_FN hg_uint octGone(HG_OCT_TREE_PARAM hg_uint first) {
  hg_uint leaves = 0u, occupied = 0u, unknown = 0u, mask = 0u;
  for (hg_uint k = 0u; k < 8u; ++k) {
    hg_uint nb = octNodeBase(first + k);
    if (tree[nb + HG_OCT_N_CHILD] != 0u) {
      mask |= 1u << k;
      continue;
    }
    hg_uint state = tree[nb + HG_OCT_N_RESULT] & 3u;
    leaves += 1u;
    occupied += state == HG_OCT_OCCUPIED ? 1u : 0u;
    unknown += state == HG_OCT_UNKNOWN ? 1u : 0u;
  }
  return leaves | (occupied << HG_OCT_GONE_OCC_SHIFT) | (unknown << HG_OCT_GONE_UNK_SHIFT) |
         (mask << HG_OCT_GONE_MASK_SHIFT);
}

HG_FN hg_uint octBitCount8(hg_uint m) {
  hg_uint n = 0u;
  for (hg_uint k = 0u; k < 8u; ++k) n += (m >> k) & 1u;
  return n;
}

// Items an item's action puts on the next level (act and gone: its HG_OCT_I_ACT and
// HG_OCT_I_NEXT words as octree.check left them).
HG_FN hg_uint octItemCount(hg_uint act, hg_uint gone) {
  if (act == HG_OCT_A_NONE) return 0u;
  return act == HG_OCT_A_RELEASE ? octBitCount8(gone >> HG_OCT_GONE_MASK_SHIFT) : 8u;
}

// octree.check for item `item` of level p.depth: the node's new state and votes, written in
// place, and in the item the action on its children and its statistic bits for octree.scan.
// A node with no changed pixel under it is not written at all: its subtree stays as it is.
//
// What a node re-uses from its previous self: a camera with no changed pixel under it votes as
// it did (its vote depends on nothing else; a camera that comes or goes makes OctreeUpdate check
// everything). Only cameras in the item's candidates (its parent's changed cameras) can have a
// change under it. With k = 1 a free node keeps only its freeing camera's vote: it is the only
// one tested while it stays free.
HG_FN void octCheckNode(HG_OCT_BUFS_PARAM HG_OCT_TREE_PARAM OctreeLevelParams p, hg_uint item) {
  if (item >= work[HG_OCT_WH_COUNT + p.depth]) return;
  hg_uint ib = octItemBase(work[HG_OCT_WH_START + p.depth] + item);
  hg_uint nb = octNodeBase(work[ib + HG_OCT_I_NODE]);
  hg_uint zf = work[ib + HG_OCT_I_ZF];
  hg_uint pass = work[ib + HG_OCT_I_NEXT];  // the parent's inheritable votes (octPassVotes)
  bool isNew = (zf & HG_OCT_F_FRESH) != 0u;
  hg_uint oldResult = isNew ? HG_OCT_UNKNOWN : tree[nb + HG_OCT_N_RESULT];
  hg_uint oldChild = isNew ? 0u : tree[nb + HG_OCT_N_CHILD];
  hg_uint oldState = oldResult & 3u;
  bool hasChildren = oldChild != 0u;
  hg_uint oldBits = isNew ? 0u : (octLeafBits(oldState, hasChildren) << HG_OCT_B_OLD_SHIFT);
  if ((zf & HG_OCT_F_RELEASE) != 0u) {
    // In a subtree that goes, and with children (leaves are counted out by their parent's item):
    // its block goes too.
    work[ib + HG_OCT_I_ACT] = HG_OCT_A_RELEASE;
    work[ib + HG_OCT_I_NEXT] = octGone(HG_OCT_TREE_ARG oldChild);
    return;
  }
  if (p.depth == work[HG_OCT_WH_SPLIT] && item >= work[HG_OCT_WH_ROOM]) {
    // Past the node budget: unknown and whole, without a check (see octScanFinish).
    hg_uint bits = octLeafBits(HG_OCT_UNKNOWN, false) | oldBits;
    if (isNew || oldState != HG_OCT_UNKNOWN || hasChildren) bits |= HG_OCT_B_CHANGED;
    hg_uint act = hasChildren ? HG_OCT_A_RELEASE : HG_OCT_A_NONE;
    tree[nb + HG_OCT_N_RESULT] = HG_OCT_UNKNOWN;
    tree[nb + HG_OCT_N_VOTES] = HG_OCT_VOTES_NONE;
    work[ib + HG_OCT_I_ACT] = act | (bits << 2u);
    work[ib + HG_OCT_I_NEXT] = hasChildren ? octGone(HG_OCT_TREE_ARG oldChild) : 0u;
    return;
  }
  hg_uint xy = work[ib + HG_OCT_I_XY];
  hg_uint span = 1u << (p.maxDepth - p.depth);
  hg_uint gx = (xy & 0xFFFFu) * span, gy = (xy >> 16u) * span, gz = (zf & 0xFFFFu) * span;
  hg_uint votes = isNew ? HG_OCT_VOTES_NONE : tree[nb + HG_OCT_N_VOTES];
  hg_uint oldVotes = votes;
  hg_uint state = oldState;
  hg_uint freeCam = (oldResult >> HG_OCT_R_FREE_CAM_SHIFT) & 63u;
  hg_uint cand = work[ib + HG_OCT_I_CAND];
  hg_uint changedMask = 0u;
  // Each camera's projection at most once, and only where a change test or a vote needs it.
  OctRect rs[HG_OCT_MAX_CAMERAS];
  hg_uint projected = 0u;
  bool fresh = (zf & HG_OCT_F_FORCE) != 0u || isNew;
  bool changed = fresh;
  hg_uint changedCams = 0u;  // cameras 0..31 with a change under the node
  if (!fresh && oldState == HG_OCT_FREE && freeCam != 0u && octSingleFreeVote(p)) {
    // A free node stays free while the camera that freed it sees nothing new there: that
    // camera's vote alone decides, whatever the others see. (A free node has no children.)
    hg_uint c = freeCam - 1u;
    if (octPassed(pass, c) != HG_OCT_VOTE_NONE) {
      changed = octPassed(pass, c) != octStoredVote(votes, c);
    } else if (octReset(cand, c)) {
      changed = true;
    } else if (octCandidate(cand, c)) {
      rs[c] = HG_OCT_PROJECT(HG_OCT_BUFS_ARG c * HG_OCT_CAM_WORDS, gx, gy, gz, span);
      projected |= 1u << c;
      changed = octCameraChanged(HG_OCT_BUFS_ARG c, rs[c], hasChildren);
    }
    // The other cameras' votes were not kept up to date.
    votes = octStoreVote(HG_OCT_VOTES_NONE, c, changed ? HG_OCT_VOTE_NONE : octStoredVote(votes, c));
  } else if (!fresh) {
    for (hg_uint c = 0u; c < p.cameras; ++c) {
      if (!octPresent(HG_OCT_BUFS_ARG c)) continue;
      hg_uint old = octStoredVote(votes, c);
      // A vote taken over from the parent changes with the parent's, whatever the pixels do
      // (and is always counted: see the voting below).
      bool taken = octPassed(pass, c) != HG_OCT_VOTE_NONE;
      // Nothing changes a leaf's verdict in a camera its voting stopped before (no stored vote,
      // octVotingDone): the cameras before it settle it again as long as none of them changes.
      bool unread = !hasChildren && c < HG_OCT_VOTE_CAMERAS && old == HG_OCT_VOTE_NONE;
      if (taken || (octReset(cand, c) && !unread)) {
        if (!taken || octPassed(pass, c) != old) {
          changed = true;
          changedCams |= 1u << c;
        }
        continue;
      }
      // A leaf out of the camera's sight: nothing the camera shows changes its vote.
      if (unread || !octCandidate(cand, c) || (!hasChildren && old == HG_OCT_V_OUT)) continue;
      rs[c] = HG_OCT_PROJECT(HG_OCT_BUFS_ARG c * HG_OCT_CAM_WORDS, gx, gy, gz, span);
      projected |= 1u << c;
      if (octCameraChanged(HG_OCT_BUFS_ARG c, rs[c], hasChildren)) {
        changed = true;
        changedCams |= 1u << c;
        changedMask |= octMaskBit(c);
      }
    }
  }
  if (!changed) {
    work[ib + HG_OCT_I_ACT] = HG_OCT_A_NONE | (HG_OCT_B_KEPT << 2u);
    work[ib + HG_OCT_I_NEXT] = 0u;
    return;
  }
  hg_uint st = work[ib + HG_OCT_I_STATIC];
  // The votes taken over from the parent first, then the others in camera order until settled.
  OctVotes a = octTakeOver(HG_OCT_BUFS_ARG octNoVotes(), pass, st);
  hg_uint newVotes = pass;
  hg_uint left = p.cameras - octTakenCount(pass);  // cameras yet to vote
  for (hg_uint c = 0u; c < p.cameras && !octVotingDone(p, a, left); ++c) {
    if (octPassed(pass, c) != HG_OCT_VOTE_NONE) continue;
    left -= 1u;
    if (!octPresent(HG_OCT_BUFS_ARG c)) continue;
    hg_uint code = (fresh || ((changedCams >> c) & 1u) != 0u) ? HG_OCT_VOTE_NONE : octStoredVote(votes, c);
    if (code == HG_OCT_VOTE_NONE) {
      if (((projected >> c) & 1u) == 0u) {
        rs[c] = HG_OCT_PROJECT(HG_OCT_BUFS_ARG c * HG_OCT_CAM_WORDS, gx, gy, gz, span);
        projected |= 1u << c;
      }
      code = octVoteCode(HG_OCT_BUFS_ARG c, rs[c], st);
    }
    newVotes = octStoreVote(newVotes, c, code);
    a = octAddVote(a, c, code, octPartlyHidden(HG_OCT_BUFS_ARG st, c));
  }
  hg_uint splitDepth = work[HG_OCT_WH_SPLIT] < p.maxDepth ? work[HG_OCT_WH_SPLIT] : p.maxDepth;
  state = octVerdict(p, a, splitDepth);
  freeCam = a.freeCam;
  // Unless k cameras freed it, every present camera voted (absent ones are none: a camera that
  // comes back makes the frame check everything). With k = 1 a free node keeps only its freeing
  // camera's vote; with more, it keeps all and is tested like any other node, since a camera
  // that starts to see it may raise the votes it needs.
  bool split = state == HG_OCT_MIXED;
  votes = state == HG_OCT_FREE && octSingleFreeVote(p) ? octStoreVote(HG_OCT_VOTES_NONE, freeCam - 1u, HG_OCT_V_FREE)
                                                    : (split ? octSplitVotes(newVotes) : newVotes);
  hg_uint act = split ? (hasChildren ? HG_OCT_A_CHECK : HG_OCT_A_FRESH) : (hasChildren ? HG_OCT_A_RELEASE : HG_OCT_A_NONE);
  hg_uint bits = HG_OCT_B_CHECKED | octLeafBits(state, split) | oldBits;
  if (isNew || state != oldState || hasChildren != split) bits |= HG_OCT_B_CHANGED;
  if (isNew) bits |= HG_OCT_B_NEW;
  if (split) bits |= a.evidence != 0u ? HG_OCT_B_SPLIT_MIXED : HG_OCT_B_SPLIT_VIS;
  else if (state != HG_OCT_FREE && octSplitAsked(p, a, splitDepth)) bits |= HG_OCT_B_PRUNED;
  if (left != 0u) bits |= HG_OCT_B_EARLY;
  bits |= (changedCams & ((1u << HG_OCT_STAT_CAMERAS) - 1u)) << HG_OCT_B_CAM_SHIFT;
  tree[nb + HG_OCT_N_RESULT] = state | (state == HG_OCT_FREE ? freeCam << HG_OCT_R_FREE_CAM_SHIFT : 0u);
  tree[nb + HG_OCT_N_VOTES] = votes;
  // Which of its occupied votes it may hand its children (octInheritable): those it took over,
  // and its own where it lies inside the camera's image (kept in its item for octree.emit).
  hg_uint occInside = 0u;
  if (split) {
    for (hg_uint r = 0u; r < HG_OCT_INHERIT_CAMERAS && r < p.cameras; ++r) {
      if (octStoredVote(votes, r) != HG_OCT_V_OCCUPIED || octPartlyHidden(HG_OCT_BUFS_ARG st, r)) continue;
      if (octPassed(pass, r) == HG_OCT_V_OCCUPIED) {
        occInside |= 1u << r;
        continue;
      }
      if (((projected >> r) & 1u) == 0u) {
        rs[r] = HG_OCT_PROJECT(HG_OCT_BUFS_ARG r * HG_OCT_CAM_WORDS, gx, gy, gz, span);
        projected |= 1u << r;
      }
      if ((rs[r].flags & HG_OCT_P_INSIDE) != 0u) occInside |= 1u << r;
    }
    work[ib + HG_OCT_I_ZF] = (zf & ((1u << HG_OCT_ZF_OCC_SHIFT) - 1u)) | (occInside << HG_OCT_ZF_OCC_SHIFT);
  }
  if (act == HG_OCT_A_CHECK) {
    // Children checked against their previous selves test only the cameras changed near this
    // one, and re-vote in those whose vote they may have taken over from this one when it is no
    // longer inheritable (a node's projection, so whether it is inside the image, does not
    // change between frames; its static node does not either).
    hg_uint reset = 0u;
    for (hg_uint r = 0u; r < HG_OCT_INHERIT_CAMERAS; ++r) {
      hg_uint o = octStoredVote(oldVotes, r), n = octStoredVote(votes, r);
      bool mayHaveTaken = o == HG_OCT_V_FREE || o == HG_OCT_V_ABSTAIN ||
                          (o == HG_OCT_V_OCCUPIED && !octPartlyHidden(HG_OCT_BUFS_ARG st, r));
      if (o != n && mayHaveTaken && !octInheritable(HG_OCT_BUFS_ARG st, r, n, occInside))
        reset |= 1u << (HG_OCT_RESET_SHIFT + r);
    }
    work[ib + HG_OCT_I_CAND] = changedMask | reset;
  }
  work[ib + HG_OCT_I_ACT] = act | (bits << 2u);
  work[ib + HG_OCT_I_NEXT] = act == HG_OCT_A_RELEASE ? octGone(HG_OCT_TREE_ARG oldChild) : 0u;
}

// The block a frame's allocation number `ord` takes: free blocks from the ring first (released
// in earlier frames only, so nothing this frame still reads them), then new ones.
HG_FN hg_uint octAllocBlock(HG_OCT_TREE_PARAM OctreeLevelParams p, hg_uint ord) {
  hg_uint free0 = tree[HG_OCT_H_FREE];
  if (ord < free0) return tree[octRingBase(p.capacity) + (tree[HG_OCT_H_HEAD] + ord) % octRingBlocks(p.capacity)];
  return tree[HG_OCT_H_BLOCKS] + (ord - free0);
}

// octree.emit for item `item` of level p.depth (after octree.scan): the items of its children
// for the next level, and the block they live in allocated or released.
HG_FN void octEmitNode(HG_OCT_BUFS_PARAM HG_OCT_TREE_PARAM OctreeLevelParams p, hg_uint item) {
  if (item >= work[HG_OCT_WH_COUNT + p.depth] || tree[HG_OCT_H_OVERFLOW] != 0u) return;
  hg_uint ib = octItemBase(work[HG_OCT_WH_START + p.depth] + item);
  hg_uint a = work[ib + HG_OCT_I_ACT];
  hg_uint act = a & 3u, ord = a >> 2u;
  if (act == HG_OCT_A_NONE) return;
  hg_uint keep = ord >> 22u;  // a release: the mask of its block's nodes with children
  if (act == HG_OCT_A_RELEASE) ord &= 0x3FFFFFu;
  hg_uint nb = octNodeBase(work[ib + HG_OCT_I_NODE]);
  hg_uint xy = work[ib + HG_OCT_I_XY], zf = work[ib + HG_OCT_I_ZF];
  hg_uint st = work[ib + HG_OCT_I_STATIC];
  hg_uint stChild = sta[3u * st];
  hg_uint first = 0u, flags = 0u, cand = 0u;
  if (act == HG_OCT_A_FRESH) {
    first = 1u + 8u * octAllocBlock(HG_OCT_TREE_ARG p, ord);
    tree[nb + HG_OCT_N_CHILD] = first;
    flags = HG_OCT_F_FRESH | (zf & HG_OCT_F_FORCE);
  } else if (act == HG_OCT_A_RELEASE) {
    first = tree[nb + HG_OCT_N_CHILD];
    // Appended behind the ring's free blocks (see octree.scan: it never reaches those in use).
    hg_uint pos = (tree[HG_OCT_H_HEAD] + tree[HG_OCT_H_FREE] + ord) % octRingBlocks(p.capacity);
    tree[octRingBase(p.capacity) + pos] = (first - 1u) / 8u;
    tree[nb + HG_OCT_N_CHILD] = 0u;
    flags = HG_OCT_F_RELEASE;
  } else {
    first = tree[nb + HG_OCT_N_CHILD];
    flags = zf & HG_OCT_F_FORCE;
    cand = work[ib + HG_OCT_I_CAND];
  }
  hg_uint next = work[ib + HG_OCT_I_NEXT];
  hg_uint x = xy & 0xFFFFu, y = xy >> 16u, z = zf & 0xFFFFu;
  // The votes the children take over (a released block's items read none).
  hg_uint pass = act == HG_OCT_A_RELEASE ? HG_OCT_VOTES_NONE
                                          : octPassVotes(HG_OCT_BUFS_ARG tree[nb + HG_OCT_N_VOTES], st, zf >> HG_OCT_ZF_OCC_SHIFT);
  // A released block's nodes with children of their own (octree.scan numbered only those).
  if (act != HG_OCT_A_RELEASE) keep = 255u;
  for (hg_uint k = 0u; k < 8u; ++k) {
    if (((keep >> k) & 1u) == 0u) continue;
    hg_uint cb = octItemBase(next);
    next += 1u;
    work[cb + HG_OCT_I_NODE] = first + k;
    work[cb + HG_OCT_I_XY] = (2u * x + (k & 1u)) | ((2u * y + ((k >> 1u) & 1u)) << 16u);
    work[cb + HG_OCT_I_ZF] = (2u * z + (k >> 2u)) | flags;
    work[cb + HG_OCT_I_STATIC] = stChild != 0u ? stChild + k : st;
    work[cb + HG_OCT_I_CAND] = cand;
    work[cb + HG_OCT_I_NEXT] = pass;
    if (act == HG_OCT_A_FRESH) tree[octNodeBase(first + k) + HG_OCT_N_CHILD] = 0u;
  }
}

// octree.scan's per-item step, in item order: the item's children's items start at `next`, its
// allocation or release is number `ord` of the frame. A release also keeps the mask of its
// block's nodes with children (22 bits number the 4 M blocks of the largest pool, 2^25 nodes).
HG_FN void octScanItem(HG_OCT_TREE_PARAM hg_uint i, hg_uint next, hg_uint ord) {
  hg_uint ib = octItemBase(i);
  hg_uint act = work[ib + HG_OCT_I_ACT] & 3u;
  hg_uint gone = work[ib + HG_OCT_I_NEXT];
  if (act == HG_OCT_A_RELEASE) ord |= ((gone >> HG_OCT_GONE_MASK_SHIFT) & 255u) << 22u;
  else if (act != HG_OCT_A_FRESH) ord = 0u;
  work[ib + HG_OCT_I_NEXT] = next;
  work[ib + HG_OCT_I_ACT] = act | (ord << 2u);
}

// octree.scan's last step. The level's statistics: checked, kept and changed are its items'
// bits; its leaf counts move by what its items added and removed (unsigned arithmetic), the
// next level's by the leaves of the blocks it released (gone*). Level p.depth + 1: `items` items
// from item `next`, unless the work list or the pool would overflow (then the tree is marked
// incomplete and the descent stops). On the deepest level, the pool's bookkeeping for the next
// frame: `allocs` and `releases` are the frame's totals.
HG_FN void octScanFinish(HG_OCT_TREE_PARAM OctreeLevelParams p, hg_uint next, hg_uint items, hg_uint allocs,
                          hg_uint releases, hg_uint checked, hg_uint kept, hg_uint changed, hg_uint leaves,
                          hg_uint occupied, hg_uint unknown, hg_uint goneLeaves, hg_uint goneOccupied,
                          hg_uint goneUnknown) {
  hg_uint sb = HG_OCT_H_STATS + HG_OCT_STAT_WORDS * p.depth;
  tree[sb + HG_OCT_S_CHECKED] = checked;
  tree[sb + HG_OCT_S_KEPT] = kept;
  tree[sb + HG_OCT_S_CHANGED] = changed;
  tree[sb + HG_OCT_S_LEAVES] += leaves;
  tree[sb + HG_OCT_S_OCCUPIED] += occupied;
  tree[sb + HG_OCT_S_UNKNOWN] += unknown;
  if (p.depth < p.maxDepth) {
    tree[sb + HG_OCT_STAT_WORDS + HG_OCT_S_LEAVES] -= goneLeaves;
    tree[sb + HG_OCT_STAT_WORDS + HG_OCT_S_OCCUPIED] -= goneOccupied;
    tree[sb + HG_OCT_STAT_WORDS + HG_OCT_S_UNKNOWN] -= goneUnknown;
  }
  hg_uint d = p.depth + 1u;
  hg_uint free0 = tree[HG_OCT_H_FREE];
  hg_uint grown = allocs > free0 ? allocs - free0 : 0u;  // blocks beyond the ring's
  bool overWork = items > p.items - next;
  bool overPool = grown > octRingBlocks(p.capacity) - tree[HG_OCT_H_BLOCKS];
  bool over = overWork || overPool;
  if (over) tree[HG_OCT_H_OVERFLOW] |= (overWork ? HG_OCT_OVER_WORK : 0u) | (overPool ? HG_OCT_OVER_POOL : 0u);
  // The node budget: when the next level would take the frame's checks past it, that level is
  // the last one refined: its first items up to the budget decide without splitting (occupied
  // where a camera sees foreground, else unknown: never free for want of a split), the rest are
  // left unknown without a check. So a frame checks at most the budget.
  hg_uint checkedSoFar = work[HG_OCT_WH_CHECKED] + checked;
  work[HG_OCT_WH_CHECKED] = checkedSoFar;
  if (p.budget != 0u && d <= p.maxDepth && work[HG_OCT_WH_ROOM] == 0xFFFFFFFFu &&
      (checkedSoFar >= p.budget || items > p.budget - checkedSoFar)) {
    work[HG_OCT_WH_SPLIT] = d;
    work[HG_OCT_WH_ROOM] = checkedSoFar >= p.budget ? 0u : p.budget - checkedSoFar;
  }
  work[HG_OCT_WH_ALLOCS] = allocs;
  work[HG_OCT_WH_RELEASES] = releases;
  work[HG_OCT_WH_START + d] = next;
  work[HG_OCT_WH_COUNT + d] = over ? 0u : items;
  work[HG_OCT_WH_ARGS + 3u * d] = over ? 0u : (items + HG_OCT_LOCAL_X - 1u) / HG_OCT_LOCAL_X;
  work[HG_OCT_WH_ARGS + 3u * d + 1u] = 1u;
  work[HG_OCT_WH_ARGS + 3u * d + 2u] = 1u;
  if (p.depth != p.maxDepth || tree[HG_OCT_H_OVERFLOW] != 0u) return;
  tree[HG_OCT_H_COARSE] = work[HG_OCT_WH_ROOM] != 0xFFFFFFFFu ? work[HG_OCT_WH_SPLIT] : 0u;
  hg_uint used = allocs < free0 ? allocs : free0;
  hg_uint blocks = tree[HG_OCT_H_BLOCKS] + grown;
  hg_uint freeNow = free0 - used + releases;
  tree[HG_OCT_H_HEAD] = (tree[HG_OCT_H_HEAD] + used) % octRingBlocks(p.capacity);
  tree[HG_OCT_H_FREE] = freeNow;
  tree[HG_OCT_H_BLOCKS] = blocks;
  tree[HG_OCT_H_EXTENT] = 1u + 8u * blocks;
  tree[HG_OCT_H_TAKEN] = allocs;
  tree[HG_OCT_H_NODES] = 1u + 8u * (blocks - freeNow);
}

// What octree.scan counts over a run of items [b, e): the next level's items, blocks taken and
// released, the statistic bits (HG_OCT_B_*) and the leaves of released blocks (3).
HG_STRUCT(OctScanCounts) {
  hg_uint items;
  hg_uint allocs;
  hg_uint releases;
  hg_uint bits[HG_OCT_STAT_BITS];
  hg_uint gone[3];
};

HG_FN OctScanCounts octScanCount(HG_OCT_TREE_PARAM hg_uint b, hg_uint e) {
  OctScanCounts n;
  n.items = 0u;
  n.allocs = 0u;
  n.releases = 0u;
  for (hg_uint k = 0u; k < HG_OCT_STAT_BITS; ++k) n.bits[k] = 0u;
  for (hg_uint k = 0u; k < 3u; ++k) n.gone[k] = 0u;
  for (hg_uint i = b; i < e; ++i) {
    hg_uint a = work[octItemBase(i) + HG_OCT_I_ACT];
    hg_uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    hg_uint act = a & 3u;
    n.items += octItemCount(act, g);
    n.allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    n.releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
    // Only the bits that are set (a few of the 24): the lowest set bit's index is the count of
    // the bits below it.
    for (hg_uint m = (a >> 2u) & ((1u << HG_OCT_STAT_BITS) - 1u); m != 0u; m &= m - 1u)
      n.bits[HG_POPCOUNT((m & (0u - m)) - 1u)] += 1u;
    for (hg_uint k = 0u; k < 3u; ++k) n.gone[k] += (g >> (4u * k)) & 15u;
  }
  return n;
}

// Numbers the actions of items [b, e), whose children's items start at item `next` and whose
// allocations and releases are numbered from `allocs` and `releases`.
HG_FN void octScanNumber(HG_OCT_TREE_PARAM hg_uint b, hg_uint e, hg_uint next, hg_uint allocs, hg_uint releases) {
  for (hg_uint i = b; i < e; ++i) {
    hg_uint act = work[octItemBase(i) + HG_OCT_I_ACT] & 3u;
    hg_uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    octScanItem(HG_OCT_TREE_ARG i, next, act == HG_OCT_A_FRESH ? allocs : releases);
    next += octItemCount(act, g);
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
  }
}

// octree.scan's last step for the level's totals n (allocs and releases counted from the frame's
// start), its items ending at item `next`.
HG_FN void octScanLevel(HG_OCT_TREE_PARAM OctreeLevelParams p, hg_uint next, OctScanCounts n) {
  hg_uint sb = HG_OCT_H_STATS + HG_OCT_STAT_WORDS * p.depth;
  for (hg_uint k = 0u; k < 5u + HG_OCT_STAT_CAMERAS; ++k) tree[sb + HG_OCT_S_NEW + k] = n.bits[9u + k];
  octScanFinish(HG_OCT_TREE_ARG p, next, n.items, n.allocs, n.releases, n.bits[0], n.bits[1], n.bits[2],
                n.bits[3] - n.bits[6], n.bits[4] - n.bits[7], n.bits[5] - n.bits[8], n.gone[0], n.gone[1], n.gone[2]);
}

HG_CORE_END

#endif
