// The per-pixel arithmetic of the segment family, written once in the common subset of C++,
// OpenCL C and GLSL (like the parameter blocks) so the reference, both GPU kernels and the CPU
// backend's fast path compute it from one text. Only buffer access and the grouping of pixels
// differ between them. Integers throughout: outputs are bit-exact across backends.
// The algorithm and its sources are described in segment.h.
#ifndef HG_SEGMENT_CORE_H
#define HG_SEGMENT_CORE_H
#include "common/hg_port.h"
#include "segment/segment_params.h"

HG_CORE_BEGIN

// One pixel's background model: K stored colour patterns and their weights (the connections of
// the pattern neurons to the background summation neuron).
HG_STRUCT(SegPixel) {
  hg_uint r[HG_SEGMENT_MAX_PATTERNS];
  hg_uint g[HG_SEGMENT_MAX_PATTERNS];
  hg_uint b[HG_SEGMENT_MAX_PATTERNS];
  hg_uint w[HG_SEGMENT_MAX_PATTERNS];
};

HG_STRUCT(SegResult) {
  SegPixel model;
  hg_uint prob;  // foreground probability * 255
};

HG_FN hg_uint segMulHi(hg_uint a, hg_uint b) { return (a * b) >> 16u; }
HG_FN hg_uint segMin(hg_uint a, hg_uint b) { return a < b ? a : b; }
HG_FN hg_uint segMax(hg_uint a, hg_uint b) { return a > b ? a : b; }
HG_FN hg_uint segAbsDiff(hg_uint a, hg_uint b) { return a > b ? a - b : b - a; }

// Pattern neuron activation of 65535: the Gaussian exp(-d^2 / (2 sigma^2)) approximated by
// (1 - d^2 / (16 sigma^2))^8, three squarings in 16-bit fixed point. It is within 0.04 of the
// Gaussian everywhere and reaches zero at d = 4 sigma, which bounds the integer range.
HG_FN hg_uint segActivation(SegmentBnnParams p, hg_uint dr, hg_uint dg, hg_uint db) {
  dr = segMin(dr, p.clampDiff);
  dg = segMin(dg, p.clampDiff);
  db = segMin(db, p.clampDiff);
  const hg_uint d2 = dr * dr + dg * dg + db * db;
  hg_uint t = 65535u - segMin(d2 * p.kernelMul, 65535u);
  t = (t * t) >> 16u;
  t = (t * t) >> 16u;
  t = (t * t) >> 16u;
  return t;
}

// The robot's hue model: the pixel's direction in the opponent colour plane
// (2R - G - B, sqrt(3) (G - B)), with sqrt(3) ~ 7/4, lies within the hue tolerance of the
// robot's, and the pixel is saturated and bright enough for its hue to mean something.
HG_FN bool segRobotLike(SegmentBnnParams p, hg_uint r, hg_uint g, hg_uint b) {
  const hg_uint mx = segMax(r, segMax(g, b));
  const hg_uint mn = segMin(r, segMin(g, b));
  if (mx < p.valueMin || (mx - mn) * 256u < mx * p.satMin) return false;
  const hg_int hx = 4 * (2 * HG_I(r) - HG_I(g) - HG_I(b));
  const hg_int hy = 7 * (HG_I(g) - HG_I(b));
  const hg_int dotp = hx * p.robotX + hy * p.robotY;
  if (dotp <= 0) return false;
  hg_int cross = hx * p.robotY - hy * p.robotX;
  if (cross < 0) cross = -cross;
  return cross * 256 <= dotp * HG_I(p.hueTan);
}

// A background winner's stored colour follows the input: 1/2^shift of the way, at least one
// level, so it tracks lighting drift without a fractional part.
HG_FN hg_uint segFollow(hg_uint c, hg_uint x, hg_uint shift) {
  if (x > c) return c + segMax(1u, (x - c) >> shift);
  if (x < c) return c - segMax(1u, (c - x) >> shift);
  return c;
}

// One frame at one pixel: classification (pattern, summation and output neurons), then the
// online update of the model. `robot`: inside the robot's occlusion mask; `prevFg`: the pixel
// was foreground in the previous frame's final silhouette.
HG_FN SegResult segmentPixel(SegmentBnnParams p, SegPixel m, hg_uint r, hg_uint g, hg_uint b, bool robot,
                             bool prevFg) {
  if (p.firstFrame != 0u) {
    // Pixels under the robot start with no background knowledge: the robot is never learned.
    for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
      m.r[k] = r;
      m.g[k] = g;
      m.b[k] = b;
      m.w[k] = (k == 0u && !robot) ? p.firstWeight : 0u;
    }
  }
  // Pattern layer and the background summation neuron.
  hg_uint sum = 0u;
  hg_uint best = 0u;
  hg_uint bestAct = 0u;
  hg_uint weakest = 0u;
  hg_uint weakestW = 0xffffffffu;
  for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    if (k < p.patterns) {
      const hg_uint a = segActivation(p, segAbsDiff(r, m.r[k]), segAbsDiff(g, m.g[k]), segAbsDiff(b, m.b[k]));
      sum += segMulHi(m.w[k], a);
      if (a > bestAct) {
        bestAct = a;
        best = k;
      }
      if (m.w[k] < weakestW) {
        weakestW = m.w[k];
        weakest = k;
      }
    }
  }
  sum = segMin(sum, 65535u);
  // Output neuron: P(foreground | x) = F / (F + sum), the foreground density taken as uniform.
  const hg_uint den = p.fgPrior + sum;
  const hg_uint bnnProb = (255u * p.fgPrior + den / 2u) / den;

  SegResult res;
  res.model = m;
  res.prob = bnnProb;
  if (robot) {
    // Inside the robot's mask: foreground only where neither the robot's hue nor the background
    // model explains the colour; the model does not learn here.
    if (segRobotLike(p, r, g, b)) res.prob = 0u;
    return res;
  }
  if (p.firstFrame != 0u) return res;
  const bool judgedFg = p.training == 0u && (bnnProb >= p.fgThreshold || prevFg);
  const hg_uint beta = judgedFg ? p.betaSlow : p.betaFast;
  const bool matched = bestAct >= p.activationMin;
  const hg_uint target = matched ? best : weakest;
  for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    if (k < p.patterns) {
      const hg_uint w = res.model.w[k];
      if (k != target) {
        res.model.w[k] = w - segMin(w, segMulHi(w, beta) + 1u);  // decays to 0, never below
      } else if (matched) {
        res.model.w[k] = w + segMulHi(65535u - w, beta);
        if (!judgedFg) {
          res.model.r[k] = segFollow(res.model.r[k], r, p.followShift);
          res.model.g[k] = segFollow(res.model.g[k], g, p.followShift);
          res.model.b[k] = segFollow(res.model.b[k], b, p.followShift);
        }
      } else {
        res.model.r[k] = r;
        res.model.g[k] = g;
        res.model.b[k] = b;
        res.model.w[k] = p.newWeight;
      }
    }
  }
  return res;
}

// Whether a pixel abstains (segment_params.h, segment.abstain): background by the silhouette but
// not confidently so after the spatial network; matched only loosely (no pattern the model holds
// with weight lies within the tight radius: a person of a similar colour looks like that); or
// learned against a background at either end of the sensor's range (dark, or clipped in two
// channels, which leaves one to tell colours apart: a person's lit skin clips to the same two).
// The patterns move 1/2^followShift of the way a frame, so the range tests do not flicker with
// the sensor's noise as tests of the input pixel would.
HG_FN bool segAbstains(SegmentAbstainParams p, SegPixel m, hg_uint r, hg_uint g, hg_uint b, hg_uint prob,
                       bool silhouette) {
  if (silhouette) return false;
  if (prob >= p.probMin) return true;
  hg_uint strongest = 0u;
  hg_uint hi = 0u;
  hg_uint clipped = 0u;
  hg_uint nearest = 0xFFFFFFFFu;
  for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    if (k < p.patterns) {
      if (m.w[k] >= p.weightMin) {
        const hg_uint dr = segAbsDiff(r, m.r[k]), dg = segAbsDiff(g, m.g[k]), db = segAbsDiff(b, m.b[k]);
        nearest = segMin(nearest, dr * dr + dg * dg + db * db);
      }
      if (m.w[k] > strongest) {
        strongest = m.w[k];
        hi = segMax(m.r[k], segMax(m.g[k], m.b[k]));
        clipped = (m.r[k] >= p.clipMin ? 1u : 0u) + (m.g[k] >= p.clipMin ? 1u : 0u) + (m.b[k] >= p.clipMin ? 1u : 0u);
      }
    }
  }
  if (p.looseMin2 != 0xFFFFFFFFu && nearest > p.looseMin2) return true;
  return strongest != 0u && (hi < p.darkMax || clipped >= 2u);
}

HG_CORE_END

#endif
