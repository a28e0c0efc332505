#version 450
// The segment family in GLSL: buffer access around segment_core.h, which holds the arithmetic
// shared with the reference (segment_ref.cpp) and the OpenCL version. See segment_params.h for
// the layout.
#extension GL_GOOGLE_include_directive : require
#include "segment/segment_core.h"

layout(local_size_x = HG_SEGMENT_LOCAL_X, local_size_y = 1, local_size_z = 1) in;

uint byteOf(uint w, uint j) { return (w >> (8u * j)) & 255u; }
uint setByte(uint w, uint j, uint v) { return (w & ~(255u << (8u * j))) | (v << (8u * j)); }

#if defined(KERNEL_BNN)
layout(std430, binding = 0) readonly buffer Frame { uint frameWords[]; };
layout(std430, binding = 1) readonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 2) readonly buffer Prev { uint prevWords[]; };
layout(std430, binding = 3) buffer Model { uint model[]; };
layout(std430, binding = 4) writeonly buffer Prob { uint probWords[]; };
layout(std430, binding = 5) readonly buffer Gains { uint gainWords[]; };
layout(push_constant) uniform P { SegmentBnnParams p; };

void main() {
  const uint g = gl_GlobalInvocationID.x;
  if (g >= p.groups) return;
  const uint f[3] = uint[3](frameWords[3u * g], frameWords[3u * g + 1u], frameWords[3u * g + 2u]);
  const uint maskW = p.hasMask != 0u ? maskWords[g] : 0u;
  const uint prevW = p.hasPrevious != 0u ? prevWords[g] : 0u;
  const bool event = p.lightEvent != 0u && gainWords[p.eventWord] != 0u;
  const uint K = p.patterns;
  uint cw[HG_SEGMENT_MAX_PATTERNS * 3];
  uint ww[HG_SEGMENT_MAX_PATTERNS * 2];
  for (uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    for (uint c = 0u; c < 3u; ++c) cw[3u * k + c] = k < K ? model[(3u * k + c) * p.groups + g] : 0u;
    for (uint h = 0u; h < 2u; ++h) ww[2u * k + h] = k < K ? model[(3u * K + 2u * k) * p.groups + 2u * g + h] : 0u;
  }
  uint prob = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    if (4u * g + j >= p.pixels) continue;
    SegPixel m;
    for (uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
      m.r[k] = byteOf(cw[3u * k], j);
      m.g[k] = byteOf(cw[3u * k + 1u], j);
      m.b[k] = byteOf(cw[3u * k + 2u], j);
      m.w[k] = (ww[2u * k + (j >> 1u)] >> (16u * (j & 1u))) & 0xffffu;
    }
    const uint n = 3u * j;
    const uint r = byteOf(f[n >> 2u], n & 3u);
    const uint gr = byteOf(f[(n + 1u) >> 2u], (n + 1u) & 3u);
    const uint b = byteOf(f[(n + 2u) >> 2u], (n + 2u) & 3u);
    const SegResult res = segmentPixel(p, m, r, gr, b, byteOf(maskW, j) != 0u, byteOf(prevW, j) != 0u, event);
    for (uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
      cw[3u * k] = setByte(cw[3u * k], j, res.model.r[k]);
      cw[3u * k + 1u] = setByte(cw[3u * k + 1u], j, res.model.g[k]);
      cw[3u * k + 2u] = setByte(cw[3u * k + 2u], j, res.model.b[k]);
      const uint s = 16u * (j & 1u);
      const uint h = 2u * k + (j >> 1u);
      ww[h] = (ww[h] & ~(0xffffu << s)) | (res.model.w[k] << s);
    }
    prob |= res.prob << (8u * j);
  }
  for (uint k = 0u; k < K; ++k) {
    for (uint c = 0u; c < 3u; ++c) model[(3u * k + c) * p.groups + g] = cw[3u * k + c];
    for (uint h = 0u; h < 2u; ++h) model[(3u * K + 2u * k) * p.groups + 2u * g + h] = ww[2u * k + h];
  }
  probWords[g] = prob;
}

#elif defined(KERNEL_SPATIAL)
layout(std430, binding = 0) readonly buffer In { uint inWords[]; };
layout(std430, binding = 1) writeonly buffer Out { uint outWords[]; };
layout(std430, binding = 2) readonly buffer Table { uint tableWords[]; };
layout(std430, binding = 3) writeonly buffer Sil { uint silWords[]; };
layout(push_constant) uniform P { SegmentSpatialParams p; };

uint probAt(int x, int y) {
  const uint i = uint(clamp(y, 0, int(p.height) - 1)) * p.width + uint(clamp(x, 0, int(p.width) - 1));
  return byteOf(inWords[i >> 2u], i & 3u);
}

void main() {
  const uint g = gl_GlobalInvocationID.x;
  if (g >= p.groups) return;
  uint outW = 0u, silW = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    const uint i = 4u * g + j;
    if (i >= p.pixels) continue;
    const int x = int(i % p.width), y = int(i / p.width);
    uint v;
    if (p.passThrough != 0u) {
      v = probAt(x, y);
    } else {
      uint sum = 0u;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          sum += uint((dx == 0 ? 2 : 1) * (dy == 0 ? 2 : 1)) * probAt(x + dx, y + dy);
      const uint idx = (sum + 8u) >> 4u;
      v = byteOf(tableWords[idx >> 2u], idx & 3u);
    }
    outW |= v << (8u * j);
    if (v >= p.fgThreshold) silW |= 255u << (8u * j);
  }
  outWords[g] = outW;
  if (p.writeSilhouette != 0u) silWords[g] = silW;
}
#elif defined(KERNEL_ABSTAIN)
layout(std430, binding = 0) readonly buffer Frame { uint frameWords[]; };
layout(std430, binding = 1) readonly buffer Model { uint model[]; };
layout(std430, binding = 2) readonly buffer Prob { uint probWords[]; };
layout(std430, binding = 3) readonly buffer Sil { uint silWords[]; };
layout(std430, binding = 4) writeonly buffer Out { uint outWords[]; };
layout(std430, binding = 5) readonly buffer Gains { uint gains[]; };
layout(push_constant) uniform P { SegmentAbstainParams p; };

uint correction(uint i, uint ch) {
  if (p.tileShift == 0u) return HG_SEGMENT_GAIN_ONE;
  const SegGainAxis ax = segGainAxis(i % p.width, p.tileShift, p.tilesX);
  const SegGainAxis ay = segGainAxis(i / p.width, p.tileShift, p.tilesY);
  const uint W = HG_SEGMENT_GAIN_WORDS;
  return segGainMix(ax, ay, p.tileShift, gains[(ay.t0 * p.tilesX + ax.t0) * W + ch], gains[(ay.t0 * p.tilesX + ax.t1) * W + ch],
                    gains[(ay.t1 * p.tilesX + ax.t0) * W + ch], gains[(ay.t1 * p.tilesX + ax.t1) * W + ch]);
}

void main() {
  const uint g = gl_GlobalInvocationID.x;
  if (g >= p.groups) return;
  const uint K = p.patterns;
  const uint f[3] = uint[3](frameWords[3u * g], frameWords[3u * g + 1u], frameWords[3u * g + 2u]);
  const uint probW = probWords[g], silW = silWords[g];
  uint outW = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    if (4u * g + j >= p.pixels) continue;
    SegPixel m;
    for (uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
      const bool used = k < K;
      m.r[k] = used ? byteOf(model[(3u * k) * p.groups + g], j) : 0u;
      m.g[k] = used ? byteOf(model[(3u * k + 1u) * p.groups + g], j) : 0u;
      m.b[k] = used ? byteOf(model[(3u * k + 2u) * p.groups + g], j) : 0u;
      m.w[k] = used ? (model[(3u * K + 2u * k) * p.groups + 2u * g + (j >> 1u)] >> (16u * (j & 1u))) & 0xffffu : 0u;
    }
    const uint n = 3u * j;
    const uint r = byteOf(f[n >> 2u], n & 3u);
    const uint gr = byteOf(f[(n + 1u) >> 2u], (n + 1u) & 3u);
    const uint b = byteOf(f[(n + 2u) >> 2u], (n + 2u) & 3u);
    const uint i = 4u * g + j;
    if (segAbstains(p, m, r, gr, b, byteOf(probW, j), byteOf(silW, j) != 0u, correction(i, 0u), correction(i, 1u),
                    correction(i, 2u)))
      outW |= 255u << (8u * j);
  }
  outWords[g] = outW;
}
#elif defined(KERNEL_GAIN)
layout(std430, binding = 0) readonly buffer Frame { uint frameWords[]; };
layout(std430, binding = 1) readonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 2) readonly buffer Prev { uint prevWords[]; };
layout(std430, binding = 3) readonly buffer Model { uint model[]; };
layout(std430, binding = 4) buffer Gains { uint gains[]; };
layout(push_constant) uniform P { SegmentGainParams p; };

uint frameByte(uint n) { return byteOf(frameWords[n >> 2u], n & 3u); }

// Pixel i's sample for its tile, and the bin of its brightness ratio.
SegGainSample sampleAt(uint i, out uint bin) {
  const uint K = p.patterns;
  SegPixel m;
  for (uint k = 0u; k < HG_SEGMENT_MAX_PATTERNS; ++k) {
    const bool used = k < K;
    m.r[k] = used ? byteOf(model[(3u * k) * p.groups + (i >> 2u)], i & 3u) : 0u;
    m.g[k] = used ? byteOf(model[(3u * k + 1u) * p.groups + (i >> 2u)], i & 3u) : 0u;
    m.b[k] = used ? byteOf(model[(3u * k + 2u) * p.groups + (i >> 2u)], i & 3u) : 0u;
    m.w[k] = used ? (model[(3u * K + 2u * k) * p.groups + (i >> 1u)] >> (16u * (i & 1u))) & 0xffffu : 0u;
  }
  const uint r = frameByte(3u * i), gr = frameByte(3u * i + 1u), b = frameByte(3u * i + 2u);
  const bool robot = p.hasMask != 0u && byteOf(maskWords[i >> 2u], i & 3u) != 0u;
  const bool prevFg = p.hasPrevious != 0u && byteOf(prevWords[i >> 2u], i & 3u) != 0u;
  const SegGainSample s = segGainSample(p, m, r, gr, b, robot, prevFg);
  bin = segGainBin(r + gr + b, s.r + s.g + s.b);
  return s;
}

void main() {
  const uint t = gl_GlobalInvocationID.x;
  if (t >= p.tilesX * p.tilesY) return;
  const uint o = t * HG_SEGMENT_GAIN_WORDS;
  if (p.firstFrame != 0u) {
    gains[o] = HG_SEGMENT_GAIN_ONE;
    gains[o + 1u] = HG_SEGMENT_GAIN_ONE;
    gains[o + 2u] = HG_SEGMENT_GAIN_ONE;
    gains[o + 3u] = 0u;
    gains[o + 4u] = 0u;
    return;
  }
  const uint T = 1u << p.tileShift, step = 1u << p.sampleShift;
  const uint x0 = (t % p.tilesX) * T, y0 = (t / p.tilesX) * T;
  const uint x1 = min(p.width, x0 + T), y1 = min(p.height, y0 + T);
  SegGainHist h;
  for (uint i = 0u; i < HG_SEGMENT_GAIN_BINS; ++i) h.n[i] = 0u;
  uint count = 0u;
  for (uint y = y0; y < y1; y += step)
    for (uint x = x0; x < x1; x += step) {
      uint bin;
      const SegGainSample s = sampleAt(y * p.width + x, bin);
      if (s.ok != 0u) {
        h.n[bin] += 1u;
        count += 1u;
      }
    }
  gains[o + 3u] = 0u;
  gains[o + 4u] = 0u;
  if (count < p.countMin) return;
  const uint med = segGainMedian(h, count);
  gains[o + 4u] = med + 1u;
  uint n = 0u, sm0 = 0u, sm1 = 0u, sm2 = 0u, sr0 = 0u, sr1 = 0u, sr2 = 0u;
  for (uint y = y0; y < y1; y += step)
    for (uint x = x0; x < x1; x += step) {
      const uint i = y * p.width + x;
      uint bin;
      const SegGainSample s = sampleAt(i, bin);
      if (s.ok == 0u || bin + 1u < med || bin > med + 1u) continue;
      n += 1u;
      sm0 += s.r;
      sm1 += s.g;
      sm2 += s.b;
      sr0 += frameByte(3u * i);
      sr1 += frameByte(3u * i + 1u);
      sr2 += frameByte(3u * i + 2u);
    }
  const uint lumRaw = sr0 + sr1 + sr2;
  if (lumRaw < 24u * n || 4u * n < 3u * count) return;
  const uint lum = segGainCorrection(sm0 + sm1 + sm2, lumRaw, 3u * n, HG_SEGMENT_GAIN_ONE);
  gains[o] = segGainCorrection(sm0, sr0, n, lum);
  gains[o + 1u] = segGainCorrection(sm1, sr1, n, lum);
  gains[o + 2u] = segGainCorrection(sm2, sr2, n, lum);
  gains[o + 3u] = n;
}
#elif defined(KERNEL_EVENT)
layout(std430, binding = 0) buffer Gains { uint gains[]; };
layout(push_constant) uniform P { SegmentGainParams p; };

void main() {
  if (gl_GlobalInvocationID.x != 0u) return;
  const uint tiles = p.tilesX * p.tilesY;
  uint estimated = 0u, darker = 0u, brighter = 0u;
  for (uint t = 0u; t < tiles; ++t) {
    const uint m = gains[t * HG_SEGMENT_GAIN_WORDS + 4u];
    if (m == 0u) continue;
    estimated += 1u;
    if (m - 1u < HG_SEGMENT_EVENT_NEAR_LO) darker += 1u;
    if (m - 1u > HG_SEGMENT_EVENT_NEAR_HI) brighter += 1u;
  }
  const uint o = tiles * HG_SEGMENT_GAIN_WORDS;
  gains[o] = segEventFires(estimated, darker, brighter, tiles) ? 1u : 0u;
  gains[o + 1u] = darker;
  gains[o + 2u] = brighter;
  gains[o + 3u] = estimated;
}
#elif defined(KERNEL_COMPENSATE)
layout(std430, binding = 0) readonly buffer Frame { uint frameWords[]; };
layout(std430, binding = 1) readonly buffer Gains { uint gains[]; };
layout(std430, binding = 2) writeonly buffer Out { uint outWords[]; };
layout(push_constant) uniform P { SegmentGainParams p; };

void main() {
  const uint g = gl_GlobalInvocationID.x;
  if (g >= p.groups) return;
  const uint W = HG_SEGMENT_GAIN_WORDS;
  uint o[3] = uint[3](0u, 0u, 0u);
  for (uint j = 0u; j < 4u; ++j) {
    const uint i = 4u * g + j;
    if (i >= p.pixels) continue;
    const SegGainAxis ax = segGainAxis(i % p.width, p.tileShift, p.tilesX);
    const SegGainAxis ay = segGainAxis(i / p.width, p.tileShift, p.tilesY);
    for (uint ch = 0u; ch < 3u; ++ch) {
      const uint c = segGainMix(ax, ay, p.tileShift, gains[(ay.t0 * p.tilesX + ax.t0) * W + ch],
                                gains[(ay.t0 * p.tilesX + ax.t1) * W + ch], gains[(ay.t1 * p.tilesX + ax.t0) * W + ch],
                                gains[(ay.t1 * p.tilesX + ax.t1) * W + ch]);
      const uint n = 3u * j + ch;
      o[n >> 2u] |= segCompensate(byteOf(frameWords[3u * g + (n >> 2u)], n & 3u), c) << (8u * (n & 3u));
    }
  }
  outWords[3u * g] = o[0];
  outWords[3u * g + 1u] = o[1];
  outWords[3u * g + 2u] = o[2];
}
#endif
