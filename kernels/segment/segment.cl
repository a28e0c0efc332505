// The segment family in OpenCL C: buffer access around segment_core.h, which holds the
// arithmetic shared with the reference (segment_ref.cpp) and the GLSL version. See
// segment_params.h for the layout.
#include "segment/segment_core.h"

inline uint byteOf(uint w, uint j) { return (w >> (8u * j)) & 255u; }
inline uint setByte(uint w, uint j, uint v) { return (w & ~(255u << (8u * j))) | (v << (8u * j)); }

__attribute__((reqd_work_group_size(HG_SEGMENT_LOCAL_X, 1, 1)))
kernel void segment_bnn(global const uint* frameWords, global const uint* maskWords, global const uint* prevWords,
                        global uint* model, global uint* probWords, const SegmentBnnParams p) {
  const uint g = get_global_id(0);
  if (g >= p.groups) return;
  const uint f[3] = {frameWords[3u * g], frameWords[3u * g + 1u], frameWords[3u * g + 2u]};
  const uint maskW = p.hasMask != 0u ? maskWords[g] : 0u;
  const uint prevW = p.hasPrevious != 0u ? prevWords[g] : 0u;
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
    const SegResult res = segmentPixel(p, m, r, gr, b, byteOf(maskW, j) != 0u, byteOf(prevW, j) != 0u);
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

inline uint probAt(global const uint* inWords, const SegmentSpatialParams* p, int x, int y) {
  const uint i = (uint)clamp(y, 0, (int)p->height - 1) * p->width + (uint)clamp(x, 0, (int)p->width - 1);
  return byteOf(inWords[i >> 2u], i & 3u);
}

__attribute__((reqd_work_group_size(HG_SEGMENT_LOCAL_X, 1, 1)))
kernel void segment_spatial(global const uint* inWords, global uint* outWords, global const uint* tableWords,
                            global uint* silWords, const SegmentSpatialParams p) {
  const uint g = get_global_id(0);
  if (g >= p.groups) return;
  uint outW = 0u, silW = 0u;
  for (uint j = 0u; j < 4u; ++j) {
    const uint i = 4u * g + j;
    if (i >= p.pixels) continue;
    const int x = (int)(i % p.width), y = (int)(i / p.width);
    uint v;
    if (p.passThrough != 0u) {
      v = probAt(inWords, &p, x, y);
    } else {
      uint sum = 0u;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          sum += (uint)((dx == 0 ? 2 : 1) * (dy == 0 ? 2 : 1)) * probAt(inWords, &p, x + dx, y + dy);
      const uint idx = (sum + 8u) >> 4u;
      v = byteOf(tableWords[idx >> 2u], idx & 3u);
    }
    outW |= v << (8u * j);
    if (v >= p.fgThreshold) silW |= 255u << (8u * j);
  }
  outWords[g] = outW;
  if (p.writeSilhouette != 0u) silWords[g] = silW;
}

__attribute__((reqd_work_group_size(HG_SEGMENT_LOCAL_X, 1, 1)))
kernel void segment_abstain(global const uint* frameWords, global const uint* model, global const uint* probWords,
                            global const uint* silWords, global uint* outWords, const SegmentAbstainParams p) {
  const uint g = get_global_id(0);
  if (g >= p.groups) return;
  const uint K = p.patterns;
  const uint f[3] = {frameWords[3u * g], frameWords[3u * g + 1u], frameWords[3u * g + 2u]};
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
    if (segAbstains(p, m, r, gr, b, byteOf(probW, j), byteOf(silW, j) != 0u)) outW |= 255u << (8u * j);
  }
  outWords[g] = outW;
}
