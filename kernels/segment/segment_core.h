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
HG_FN hg_uint segActivationOf(SegmentBnnParams p, hg_uint d2) {
  hg_uint t = 65535u - segMin(d2 * p.kernelMul, 65535u);
  t = (t * t) >> 16u;
  t = (t * t) >> 16u;
  t = (t * t) >> 16u;
  return t;
}

HG_FN hg_uint segActivation(SegmentBnnParams p, hg_uint dr, hg_uint dg, hg_uint db) {
  dr = segMin(dr, p.clampDiff);
  dg = segMin(dg, p.clampDiff);
  db = segMin(db, p.clampDiff);
  return segActivationOf(p, dr * dr + dg * dg + db * db);
}

HG_FN hg_int segAbsI(hg_int v) { return v < 0 ? -v : v; }

// The squared distance (levels^2) from colour (r, g, b) to the nearest blend of two of the
// model's patterns, both held with weight >= weightMin and more than sqrt(sep2) apart, strictly
// between them (at either end the pattern's own neuron answers); 0xFFFFFFFF where no pair
// qualifies. A pixel that straddles an edge between two background surfaces records the
// area-weighted mix of their colours, and a texture swaying over the pixel sweeps such an edge
// across it: its patterns hold the two surfaces, the mixes between them are no new object.
// The foot of the perpendicular is found at 1/256 of the segment; the residual is rounded per
// channel.
HG_FN hg_uint segBlendDistance2(SegPixel m, hg_uint patterns, hg_uint weightMin, hg_uint sep2, hg_uint r, hg_uint g,
                                hg_uint b) {
  hg_uint bestD2 = 0xFFFFFFFFu;
  for (hg_uint i = 0u; i < HG_SEGMENT_MAX_PATTERNS; ++i) {
    for (hg_uint j = i + 1u; j < HG_SEGMENT_MAX_PATTERNS; ++j) {
      if (j < patterns && m.w[i] >= weightMin && m.w[j] >= weightMin) {
        const hg_int er = HG_I(m.r[j]) - HG_I(m.r[i]), eg = HG_I(m.g[j]) - HG_I(m.g[i]), eb = HG_I(m.b[j]) - HG_I(m.b[i]);
        const hg_int dr = HG_I(r) - HG_I(m.r[i]), dg = HG_I(g) - HG_I(m.g[i]), db = HG_I(b) - HG_I(m.b[i]);
        const hg_int ee = er * er + eg * eg + eb * eb;
        const hg_int de = dr * er + dg * eg + db * eb;
        if (ee > HG_I(sep2) && de > 0 && de < ee) {
          const hg_int t = (de * 256 + ee / 2) / ee;
          const hg_uint qr = HG_U((segAbsI(dr * 256 - t * er) + 128) >> 8);
          const hg_uint qg = HG_U((segAbsI(dg * 256 - t * eg) + 128) >> 8);
          const hg_uint qb = HG_U((segAbsI(db * 256 - t * eb) + 128) >> 8);
          bestD2 = segMin(bestD2, qr * qr + qg * qg + qb * qb);
        }
      }
    }
  }
  return bestD2;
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

// Whether colour (r, g, b) is pattern (pr, pg, pb) under other light: the same chromaticity
// within HG_SEGMENT_RELEARN_CHROMA / 256 per channel, the brightness within [1/8, 4] of it; an
// input too dark for a chromaticity passes on brightness alone (the dark abstention rule then
// judges the re-learned pattern).
HG_FN bool segRelit(hg_uint r, hg_uint g, hg_uint b, hg_uint pr, hg_uint pg, hg_uint pb) {
  const hg_uint li = r + g + b, lp = pr + pg + pb;
  if (lp == 0u || li * 8u < lp || li > 4u * lp) return false;
  if (li < HG_SEGMENT_RELEARN_DARK) return true;
  const hg_uint tol = HG_SEGMENT_RELEARN_CHROMA * li * lp;
  return segAbsDiff(r * lp, pr * li) * 256u <= tol && segAbsDiff(g * lp, pg * li) * 256u <= tol &&
         segAbsDiff(b * lp, pb * li) * 256u <= tol;
}

// One frame at one pixel: classification (pattern, summation and output neurons), then the
// online update of the model. `robot`: inside the robot's occlusion mask; `prevFg`: the pixel
// was foreground in the previous frame's final silhouette; `lightEvent`: segment.event found the
// light changed at once over the view this frame (segment_params.h).
HG_FN SegResult segmentPixel(SegmentBnnParams p, SegPixel m, hg_uint r, hg_uint g, hg_uint b, bool robot,
                             bool prevFg, bool lightEvent) {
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
  hg_uint den = p.fgPrior + sum;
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
  if (lightEvent && !prevFg && p.training == 0u) {
    hg_uint s = 0u;
    for (hg_uint k = 1u; k < HG_SEGMENT_MAX_PATTERNS; ++k)
      if (k < p.patterns && m.w[k] > m.w[s]) s = k;
    if (m.w[s] != 0u && segRelit(r, g, b, m.r[s], m.g[s], m.b[s])) {
      res.model.r[s] = r;
      res.model.g[s] = g;
      res.model.b[s] = b;
      res.prob = 0u;
      return res;
    }
  }
  if (p.blendWeightMin != 0u && p.training == 0u && bestAct < p.activationMin) {
    // No neuron fires: a blend of two background patterns is classified by one more neuron at
    // the blend and neither replaces nor moves a pattern, so the two surfaces stay learned.
    const hg_uint d2 = segBlendDistance2(m, p.patterns, p.blendWeightMin, p.blendSep2, r, g, b);
    if (d2 <= p.blendD2) {
      den = p.fgPrior + segMin(sum + segMulHi(p.blendWeightMin, segActivationOf(p, d2)), 65535u);
      res.prob = (255u * p.fgPrior + den / 2u) / den;
      return res;
    }
  }
  const bool ownFg = bnnProb >= p.fgThreshold;
  const bool judgedFg = p.training == 0u && (ownFg || prevFg);
  const hg_uint beta = (judgedFg && (p.weightGateOwn == 0u || ownFg)) ? p.betaSlow : p.betaFast;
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

// Whether colour (r, g, b) is explained by a blend only: farther than sqrt(d2max) from every
// pattern held with weight >= weightMin, within it of a blend of two of them.
HG_FN bool segByBlendOnly(SegPixel m, hg_uint patterns, hg_uint weightMin, hg_uint sep2, hg_uint d2max, hg_uint r,
                          hg_uint g, hg_uint b) {
  hg_uint nearest = 0xFFFFFFFFu;
  for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    if (k < patterns && m.w[k] >= weightMin) {
      const hg_uint dr = segAbsDiff(r, m.r[k]), dg = segAbsDiff(g, m.g[k]), db = segAbsDiff(b, m.b[k]);
      nearest = segMin(nearest, dr * dr + dg * dg + db * db);
    }
  }
  return nearest > d2max && segBlendDistance2(m, patterns, weightMin, sep2, r, g, b) <= d2max;
}

// Whether a pixel abstains (segment_params.h, segment.abstain): background by the silhouette but
// not confidently so after the spatial network; matched only loosely (no pattern the model holds
// with weight lies within the tight radius: a person of a similar colour looks like that); or
// learned against a background at either end of the sensor's range (dark, or clipped in two
// channels, which leaves one to tell colours apart: a person's lit skin clips to the same two).
// The patterns move 1/2^followShift of the way a frame, so the range tests do not flicker with
// the sensor's noise as tests of the input pixel would. The range is the sensor's: a pattern
// channel v under correction c (of HG_SEGMENT_GAIN_ONE) reads v / c at the sensor, so a lamp
// switched off makes the patterns it darkened dark even though compensation restores the frame.
HG_FN bool segAbstains(SegmentAbstainParams p, SegPixel m, hg_uint r, hg_uint g, hg_uint b, hg_uint prob,
                       bool silhouette, hg_uint cr, hg_uint cg, hg_uint cb) {
  if (silhouette) return false;
  if (prob >= p.probMin) return true;
  hg_uint strongest = 0u;
  hg_uint dark = 0u;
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
        const hg_uint vr = m.r[k] * HG_SEGMENT_GAIN_ONE, vg = m.g[k] * HG_SEGMENT_GAIN_ONE, vb = m.b[k] * HG_SEGMENT_GAIN_ONE;
        dark = (vr < p.darkMax * cr && vg < p.darkMax * cg && vb < p.darkMax * cb) ? 1u : 0u;
        clipped = (vr >= p.clipMin * cr ? 1u : 0u) + (vg >= p.clipMin * cg ? 1u : 0u) + (vb >= p.clipMin * cb ? 1u : 0u);
      }
    }
  }
  if (p.looseMin2 != 0xFFFFFFFFu && nearest > p.looseMin2) return true;
  if (p.blendWeightMin != 0u && segByBlendOnly(m, p.patterns, p.blendWeightMin, p.blendSep2, p.blendD2, r, g, b))
    return true;
  return strongest != 0u && (dark != 0u || clipped >= 2u);
}

// Gain compensation (segment_params.h). The bin of a brightness ratio lumRaw / lumModel on a log
// scale of 2^(1/4) steps: edges E_1 = 1/8 (128 of 1024), E_{i+1} = E_i * 1218 / 1024, so E_13 = 1
// and E_23 = 5.7; bin b holds [E_b, E_{b+1}).
HG_FN hg_uint segGainBin(hg_uint lumRaw, hg_uint lumModel) {
  hg_uint bin = 0u;
  hg_uint edge = 128u;
  const hg_uint x = lumRaw * 1024u;
  for (hg_uint i = 1u; i < HG_SEGMENT_GAIN_BINS; ++i) {
    if (x >= lumModel * edge) bin = i;
    edge = (edge * 1218u + 512u) >> 10u;
  }
  return bin;
}

// A pixel's sample for its tile: the model's strongest pattern, if it vouches for the background
// (weight, brightness, not clipped) and the pixel was background last frame, outside the robot,
// unclipped now. ok = 0: not a sample.
HG_STRUCT(SegGainSample) {
  hg_uint ok;
  hg_uint r;
  hg_uint g;
  hg_uint b;
};

HG_FN SegGainSample segGainSample(SegmentGainParams p, SegPixel m, hg_uint r, hg_uint g, hg_uint b, bool robot,
                                  bool prevFg) {
  SegGainSample s;
  s.ok = 0u;
  s.r = 0u;
  s.g = 0u;
  s.b = 0u;
  hg_uint strongest = 0u;
  for (hg_uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    if (k < p.patterns && m.w[k] > strongest) {
      strongest = m.w[k];
      s.r = m.r[k];
      s.g = m.g[k];
      s.b = m.b[k];
    }
  }
  const hg_uint hi = segMax(segMax(r, g), segMax(b, segMax(s.r, segMax(s.g, s.b))));
  if (!robot && !prevFg && strongest >= p.weightMin && s.r + s.g + s.b >= p.lumMin && hi < p.clipMax) s.ok = 1u;
  return s;
}

HG_STRUCT(SegGainHist) { hg_uint n[HG_SEGMENT_GAIN_BINS]; };

// The median bin of a tile's samples (the lower one at a tie).
HG_FN hg_uint segGainMedian(SegGainHist h, hg_uint count) {
  hg_uint acc = 0u;
  hg_uint med = 0u;
  bool found = false;
  for (hg_uint i = 0u; i < HG_SEGMENT_GAIN_BINS; ++i) {
    acc += h.n[i];
    if (!found && 2u * acc >= count) {
      med = i;
      found = true;
    }
  }
  return med;
}

// One channel's correction from the sums over a tile's samples near the median: model / sensor,
// of HG_SEGMENT_GAIN_ONE, clamped; a channel too dark in the sensor to give a ratio takes `fallback`.
HG_FN hg_uint segGainCorrection(hg_uint sumModel, hg_uint sumRaw, hg_uint count, hg_uint fallback) {
  if (sumRaw < 8u * count) return fallback;
  const hg_uint c = (sumModel * HG_SEGMENT_GAIN_ONE + sumRaw / 2u) / sumRaw;
  return segMin(segMax(c, HG_SEGMENT_GAIN_MIN), HG_SEGMENT_GAIN_MAX);
}

// Where pixel (x, y) lies between tile centres: the tiles t0 (left / top) and t1 along each
// axis, and the weights of t1 (of 2^shift).
HG_STRUCT(SegGainAxis) {
  hg_uint t0;
  hg_uint t1;
  hg_uint w;
};

HG_FN SegGainAxis segGainAxis(hg_uint v, hg_uint shift, hg_uint tiles) {
  SegGainAxis a;
  const hg_uint mid = 1u << (shift - 1u);
  if (v < mid) {
    a.t0 = 0u;
    a.w = 0u;
  } else {
    a.t0 = (v - mid) >> shift;
    a.w = (v - mid) & ((1u << shift) - 1u);
  }
  if (a.t0 + 1u >= tiles) {
    a.t0 = tiles - 1u;
    a.w = 0u;
  }
  a.t1 = segMin(a.t0 + 1u, tiles - 1u);
  return a;
}

// Bilinear mix of four corrections (c00 at (x0, y0), c10 at (x1, y0), ...), exact in integers.
HG_FN hg_uint segGainMix(SegGainAxis ax, SegGainAxis ay, hg_uint shift, hg_uint c00, hg_uint c10, hg_uint c01,
                         hg_uint c11) {
  const hg_uint T = 1u << shift;
  const hg_uint top = c00 * (T - ax.w) + c10 * ax.w;
  const hg_uint bottom = c01 * (T - ax.w) + c11 * ax.w;
  return (top * (T - ay.w) + bottom * ay.w + (1u << (2u * shift - 1u))) >> (2u * shift);
}

// segment.event's verdict from the tiles' median bins: at least half the tiles have a median, and
// three quarters of those moved the same way, beyond [2^-1/2, 2^1/2]. A person covers a part of
// the view and moves some tiles' medians; only a change of the light moves nearly all of them.
HG_FN bool segEventFires(hg_uint estimated, hg_uint darker, hg_uint brighter, hg_uint tiles) {
  return estimated != 0u && 2u * estimated >= tiles && 4u * segMax(darker, brighter) >= 3u * estimated;
}

HG_FN hg_uint segCompensate(hg_uint v, hg_uint c) { return segMin(255u, (v * c + HG_SEGMENT_GAIN_ONE / 2u) >> 10u); }

HG_CORE_END

#endif
