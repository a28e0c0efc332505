// The CPU backend's segment kernels. The AVX2 paths re-express segment_core.h lane by lane in
// 16-bit arithmetic (the core's values all fit: activations, weights and sums saturate at 65535
// exactly as the core's min() does), and the conformance suite checks them against the
// reference like any other backend. Chunks the vector path does not cover (the first frame,
// pixels under the robot, the tail of the image) run the core itself.
#include "segment/segment_fast.h"

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <vector>

#include "segment/segment.h"
#include "segment/segment_core.h"
#include "segment/segment_params.h"
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace hg {
namespace {

struct BnnPlanes {
  const uint8_t* rgb;
  const uint8_t* mask;
  const uint8_t* prev;
  uint8_t* colour[HG_SEGMENT_MAX_PATTERNS][3];
  uint16_t* weight[HG_SEGMENT_MAX_PATTERNS];
  uint8_t* prob;
};

BnnPlanes bnnPlanes(const CpuKernelArgs& a, const SegmentBnnParams& p) {
  BnnPlanes b{};
  b.rgb = a.buffers[0].as<const uint8_t>();
  b.mask = a.buffers[1].as<const uint8_t>();
  b.prev = a.buffers[2].as<const uint8_t>();
  uint8_t* model = a.buffers[3].as<uint8_t>();
  const size_t plane = size_t(p.groups) * 4;
  for (uint32_t k = 0; k < p.patterns; ++k) {
    for (uint32_t c = 0; c < 3; ++c) b.colour[k][c] = model + (3 * k + c) * plane;
    b.weight[k] = reinterpret_cast<uint16_t*>(model + 3 * size_t(p.patterns) * plane) + k * plane;
  }
  b.prob = a.buffers[4].as<uint8_t>();
  return b;
}

void bnnScalarWith(const SegmentBnnParams& p, const BnnPlanes& b, size_t i0, size_t i1, bool event) {
  for (size_t i = i0; i < i1; ++i) {
    if (i >= p.pixels) {
      b.prob[i] = 0;
      continue;
    }
    SegPixel m{};
    for (uint32_t k = 0; k < p.patterns; ++k) {
      m.r[k] = b.colour[k][0][i];
      m.g[k] = b.colour[k][1][i];
      m.b[k] = b.colour[k][2][i];
      m.w[k] = b.weight[k][i];
    }
    const bool robot = p.hasMask != 0 && b.mask[i] != 0;
    const bool prevFg = p.hasPrevious != 0 && b.prev[i] != 0;
    const SegResult res = segmentPixel(p, m, b.rgb[3 * i], b.rgb[3 * i + 1], b.rgb[3 * i + 2], robot, prevFg, event);
    for (uint32_t k = 0; k < p.patterns; ++k) {
      b.colour[k][0][i] = uint8_t(res.model.r[k]);
      b.colour[k][1][i] = uint8_t(res.model.g[k]);
      b.colour[k][2][i] = uint8_t(res.model.b[k]);
      b.weight[k][i] = uint16_t(res.model.w[k]);
    }
    b.prob[i] = uint8_t(res.prob);
  }
}

void bnnScalar(const SegmentBnnParams& p, const BnnPlanes& b, size_t i0, size_t i1) { bnnScalarWith(p, b, i0, i1, false); }

#if defined(__x86_64__)
#define HG_AVX2 __attribute__((target("avx2")))

HG_AVX2 inline __m256i gtU16(__m256i a, __m256i b) {  // a > b, unsigned
  return _mm256_xor_si256(_mm256_cmpeq_epi16(_mm256_min_epu16(a, b), a), _mm256_set1_epi16(-1));
}
HG_AVX2 inline __m256i ltU16(__m256i a, __m256i b) {  // a < b, unsigned
  return _mm256_xor_si256(_mm256_cmpeq_epi16(_mm256_max_epu16(a, b), a), _mm256_set1_epi16(-1));
}
HG_AVX2 inline __m256i load16(const uint8_t* p) {
  return _mm256_cvtepu8_epi16(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}
HG_AVX2 inline void store16(uint8_t* p, __m256i v) {
  const __m256i packed = _mm256_permute4x64_epi64(_mm256_packus_epi16(v, v), 0xD8);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm256_castsi256_si128(packed));
}
HG_AVX2 inline __m256i follow16(__m256i c, __m256i x, __m128i shift) {
  const __m256i one = _mm256_set1_epi16(1);
  const __m256i up = _mm256_subs_epu16(x, c), down = _mm256_subs_epu16(c, x);
  const __m256i su = _mm256_max_epu16(_mm256_srl_epi16(up, shift), _mm256_min_epu16(up, one));
  const __m256i sd = _mm256_max_epu16(_mm256_srl_epi16(down, shift), _mm256_min_epu16(down, one));
  return _mm256_sub_epi16(_mm256_add_epi16(c, su), sd);
}
// (255 F + den / 2) / den for eight 32-bit lanes: a correctly rounded float quotient is within
// one of the integer one (numerator < 2^24), so one correction each way makes it exact.
HG_AVX2 inline __m256i divide8(__m256i n, __m256i den) {
  __m256i q = _mm256_cvttps_epi32(_mm256_div_ps(_mm256_cvtepi32_ps(n), _mm256_cvtepi32_ps(den)));
  const __m256i q1 = _mm256_add_epi32(q, _mm256_set1_epi32(1));
  q = _mm256_blendv_epi8(q1, q, _mm256_cmpgt_epi32(_mm256_mullo_epi32(q1, den), n));
  return _mm256_add_epi32(q, _mm256_cmpgt_epi32(_mm256_mullo_epi32(q, den), n));
}

template <uint32_t K>
HG_AVX2 void bnnAvx2(const SegmentBnnParams& p, const BnnPlanes& b, size_t i0, size_t i1) {
  __m128i shuf[3][3];
  for (int c = 0; c < 3; ++c)
    for (int q = 0; q < 3; ++q) {
      alignas(16) int8_t m[16];
      for (int j = 0; j < 16; ++j) {
        const int s = 3 * j + c - 16 * q;
        m[j] = int8_t(s >= 0 && s < 16 ? s : -128);
      }
      shuf[c][q] = _mm_load_si128(reinterpret_cast<const __m128i*>(m));
    }
  const __m256i ones = _mm256_set1_epi16(-1), zero = _mm256_setzero_si256(), one = _mm256_set1_epi16(1);
  const __m256i clampDiff = _mm256_set1_epi16(int16_t(p.clampDiff));
  const __m256i kernelMul = _mm256_set1_epi16(int16_t(p.kernelMul));
  const __m256i actMin = _mm256_set1_epi16(int16_t(p.activationMin));
  const __m256i thrMinus1 = _mm256_set1_epi16(int16_t(int(p.fgThreshold) - 1));
  const __m256i betaFast = _mm256_set1_epi16(int16_t(p.betaFast)), betaSlow = _mm256_set1_epi16(int16_t(p.betaSlow));
  const __m256i newWeight = _mm256_set1_epi16(int16_t(p.newWeight));
  const __m256i prior32 = _mm256_set1_epi32(int(p.fgPrior)), prior255 = _mm256_set1_epi32(int(255 * p.fgPrior));
  const __m128i shift = _mm_cvtsi32_si128(int(p.followShift));
  const size_t vecEnd = i0 + (std::min<size_t>(i1, p.pixels) - std::min<size_t>(i0, p.pixels)) / 16 * 16;
  size_t i = i0;
  for (; i < vecEnd; i += 16) {
    if (p.hasMask) {
      const __m128i m = _mm_loadu_si128(reinterpret_cast<const __m128i*>(b.mask + i));
      if (!_mm_testz_si128(m, m)) {
        bnnScalar(p, b, i, i + 16);
        continue;
      }
    }
    const uint8_t* src = b.rgb + 3 * i;
    const __m128i q0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src));
    const __m128i q1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 16));
    const __m128i q2 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(src + 32));
    __m256i x[3];
    for (int c = 0; c < 3; ++c)
      x[c] = _mm256_cvtepu8_epi16(_mm_or_si128(_mm_or_si128(_mm_shuffle_epi8(q0, shuf[c][0]), _mm_shuffle_epi8(q1, shuf[c][1])),
                                               _mm_shuffle_epi8(q2, shuf[c][2])));
    __m256i col[K][3], w[K];
    __m256i sum = zero, best = zero, bestAct = zero, weakest = zero, weakestW = zero;
    for (uint32_t k = 0; k < K; ++k) {
      __m256i d2 = zero;
      for (int c = 0; c < 3; ++c) {
        col[k][c] = load16(b.colour[k][c] + i);
        __m256i d = _mm256_or_si256(_mm256_subs_epu16(x[c], col[k][c]), _mm256_subs_epu16(col[k][c], x[c]));
        d = _mm256_min_epu16(d, clampDiff);
        d2 = _mm256_add_epi16(d2, _mm256_mullo_epi16(d, d));
      }
      w[k] = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(b.weight[k] + i));
      const __m256i saturated = _mm256_cmpeq_epi16(_mm256_mulhi_epu16(d2, kernelMul), zero);
      __m256i t = _mm256_xor_si256(_mm256_blendv_epi8(ones, _mm256_mullo_epi16(d2, kernelMul), saturated), ones);
      t = _mm256_mulhi_epu16(t, t);
      t = _mm256_mulhi_epu16(t, t);
      t = _mm256_mulhi_epu16(t, t);
      sum = _mm256_adds_epu16(sum, _mm256_mulhi_epu16(w[k], t));
      if (k == 0) {
        bestAct = t;
        weakestW = w[k];
      } else {
        const __m256i kk = _mm256_set1_epi16(int16_t(k));
        best = _mm256_blendv_epi8(best, kk, gtU16(t, bestAct));
        bestAct = _mm256_max_epu16(bestAct, t);
        weakest = _mm256_blendv_epi8(weakest, kk, ltU16(w[k], weakestW));
        weakestW = _mm256_min_epu16(weakestW, w[k]);
      }
    }
    // A lane no neuron fires for may be a blend (segment_core.h): the core decides those blocks,
    // before anything is stored.
    if (p.blendWeightMin != 0 && !p.training &&
        _mm256_movemask_epi8(_mm256_cmpeq_epi16(_mm256_max_epu16(bestAct, actMin), bestAct)) != -1) {
      bnnScalar(p, b, i, i + 16);
      continue;
    }
    const __m256i denLo = _mm256_add_epi32(prior32, _mm256_cvtepu16_epi32(_mm256_castsi256_si128(sum)));
    const __m256i denHi = _mm256_add_epi32(prior32, _mm256_cvtepu16_epi32(_mm256_extracti128_si256(sum, 1)));
    const __m256i probLo = divide8(_mm256_add_epi32(prior255, _mm256_srli_epi32(denLo, 1)), denLo);
    const __m256i probHi = divide8(_mm256_add_epi32(prior255, _mm256_srli_epi32(denHi, 1)), denHi);
    const __m256i prob = _mm256_permute4x64_epi64(_mm256_packus_epi32(probLo, probHi), 0xD8);
    store16(b.prob + i, prob);
    __m256i judged = zero, slow = zero;
    if (!p.training) {
      judged = slow = _mm256_cmpgt_epi16(prob, thrMinus1);
      if (p.hasPrevious) judged = _mm256_or_si256(judged, _mm256_xor_si256(_mm256_cmpeq_epi16(load16(b.prev + i), zero), ones));
      if (!p.weightGateOwn) slow = judged;
    }
    const __m256i beta = _mm256_blendv_epi8(betaFast, betaSlow, slow);
    const __m256i matched = _mm256_cmpeq_epi16(_mm256_max_epu16(bestAct, actMin), bestAct);
    const __m256i target = _mm256_blendv_epi8(weakest, best, matched);
    for (uint32_t k = 0; k < K; ++k) {
      const __m256i isTarget = _mm256_cmpeq_epi16(target, _mm256_set1_epi16(int16_t(k)));
      const __m256i decayed = _mm256_subs_epu16(w[k], _mm256_add_epi16(_mm256_mulhi_epu16(w[k], beta), one));
      const __m256i grown = _mm256_add_epi16(w[k], _mm256_mulhi_epu16(_mm256_xor_si256(w[k], ones), beta));
      const __m256i targetW = _mm256_blendv_epi8(newWeight, grown, matched);
      _mm256_storeu_si256(reinterpret_cast<__m256i*>(b.weight[k] + i), _mm256_blendv_epi8(decayed, targetW, isTarget));
      for (int c = 0; c < 3; ++c) {
        const __m256i moved = _mm256_blendv_epi8(follow16(col[k][c], x[c], shift), col[k][c], judged);
        const __m256i targetC = _mm256_blendv_epi8(x[c], moved, matched);
        store16(b.colour[k][c] + i, _mm256_blendv_epi8(col[k][c], targetC, isTarget));
      }
    }
  }
  bnnScalar(p, b, i, i1);
}
#endif

using BnnFn = void (*)(const SegmentBnnParams&, const BnnPlanes&, size_t, size_t);
BnnFn pickBnn(uint32_t patterns) {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) switch (patterns) {
      case 1: return bnnAvx2<1>;
      case 2: return bnnAvx2<2>;
      case 3: return bnnAvx2<3>;
      case 4: return bnnAvx2<4>;
      default: break;
    }
#endif
  return bnnScalar;
}

// ---- spatial network: separable 1 2 1 sums a row at a time, then the sigmoid table ----

#if defined(__x86_64__)
// table[idx] for 32 indices at once: sixteen 16-entry shuffles, each kept where idx's high
// nibble selects it.
HG_AVX2 void lookupAvx2(const uint8_t* table, const uint8_t* idx, uint8_t* out, size_t n) {
  __m256i t[16];
  for (int h = 0; h < 16; ++h)
    t[h] = _mm256_broadcastsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(table + 16 * h)));
  const __m256i low = _mm256_set1_epi8(0x0f);
  size_t i = 0;
  for (; i + 32 <= n; i += 32) {
    const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx + i));
    const __m256i lo = _mm256_and_si256(v, low);
    const __m256i hi = _mm256_and_si256(_mm256_srli_epi16(v, 4), low);
    __m256i r = _mm256_setzero_si256();
    for (int h = 0; h < 16; ++h)
      r = _mm256_or_si256(r, _mm256_and_si256(_mm256_shuffle_epi8(t[h], lo), _mm256_cmpeq_epi8(hi, _mm256_set1_epi8(char(h)))));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + i), r);
  }
  for (; i < n; ++i) out[i] = table[idx[i]];
}
#endif

void lookup(const uint8_t* table, const uint8_t* idx, uint8_t* out, size_t n) {
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return lookupAvx2(table, idx, out, n);
#endif
  for (size_t i = 0; i < n; ++i) out[i] = table[idx[i]];
}

// The table index (the neighbourhood mean) of pixel x of a row, edges clamped: the reference's
// arithmetic, for the border columns and the tails the vector loop leaves.
inline uint8_t meanAt(const uint8_t* up, const uint8_t* mid, const uint8_t* dn, uint32_t x, uint32_t width) {
  const uint32_t l = x > 0 ? x - 1 : 0, r = x + 1 < width ? x + 1 : x;
  auto col = [&](uint32_t c) { return uint32_t(up[c]) + 2u * mid[c] + dn[c]; };
  return uint8_t((col(l) + 2 * col(x) + col(r) + 8) >> 4);
}

#if defined(__x86_64__)
// Means of pixels [x, x + n) of a row, n a multiple of 32, all with both neighbours in the row:
// the separable 1 2 1 sums in 16-bit lanes.
HG_AVX2 inline __m256i column16(const uint8_t* up, const uint8_t* mid, const uint8_t* dn, uint32_t at) {
  return _mm256_add_epi16(_mm256_add_epi16(load16(up + at), load16(dn + at)), _mm256_slli_epi16(load16(mid + at), 1));
}
HG_AVX2 void meansAvx2(const uint8_t* up, const uint8_t* mid, const uint8_t* dn, uint8_t* idx, uint32_t x, uint32_t n) {
  const __m256i eight = _mm256_set1_epi16(8);
  for (uint32_t j = 0; j < n; j += 16) {
    const uint32_t at = x + j;
    const __m256i sum = _mm256_add_epi16(_mm256_add_epi16(column16(up, mid, dn, at - 1), column16(up, mid, dn, at + 1)),
                                         _mm256_slli_epi16(column16(up, mid, dn, at), 1));
    store16(idx + j, _mm256_srli_epi16(_mm256_add_epi16(sum, eight), 4));
  }
}
#endif

// Pixels [x0, x1) of row y: the neighbourhood means, then the table.
void spatialRow(const SegmentSpatialParams& p, const uint8_t* in, const uint8_t* table, uint8_t* out, uint8_t* sil,
                uint32_t y, uint32_t x0, uint32_t x1, std::vector<uint8_t>& idx) {
  const size_t W = p.width;
  const uint8_t* mid = in + y * W;
  uint8_t* o = out + y * W;
  if (p.passThrough) {
    std::memcpy(o + x0, mid + x0, x1 - x0);
  } else {
    const uint8_t* up = in + size_t(y > 0 ? y - 1 : 0) * W;
    const uint8_t* dn = in + size_t(y + 1 < p.height ? y + 1 : y) * W;
    idx.resize(x1 - x0);
    uint32_t x = x0;
#if defined(__x86_64__)
    static const bool avx2 = __builtin_cpu_supports("avx2");
    if (avx2) {
      if (x == 0 && x < x1) idx[0] = meanAt(up, mid, dn, 0, p.width), x = 1;
      const uint32_t interiorEnd = std::min(x1, p.width - 1);
      if (interiorEnd > x) {
        const uint32_t n = (interiorEnd - x) / 32 * 32;
        meansAvx2(up, mid, dn, idx.data() + (x - x0), x, n);
        x += n;
      }
    }
#endif
    for (; x < x1; ++x) idx[x - x0] = meanAt(up, mid, dn, x, p.width);
    lookup(table, idx.data(), o + x0, x1 - x0);
  }
  if (p.writeSilhouette) {
    uint8_t* s = sil + y * W;
    const uint8_t thr = uint8_t(std::min(p.fgThreshold, 255u));
    for (uint32_t x = x0; x < x1; ++x) s[x] = (p.fgThreshold <= 255 && o[x] >= thr) ? 255 : 0;
  }
}

}  // namespace

void segmentBnnFast(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentBnnParams>();
  const BnnPlanes b = bnnPlanes(a, p);
  const size_t per = size_t(a.localSize[0]) * 4;  // pixels per workgroup
  const size_t i0 = size_t(a.groupBegin) * per;
  const size_t i1 = std::min(size_t(a.groupEnd) * per, size_t(p.groups) * 4);
  if (i0 >= i1) return;
  if (p.firstFrame) return bnnScalar(p, b, i0, i1);
  // A light event's frame (rare) re-learns through the core's own branch.
  if (p.lightEvent != 0 && a.buffers[5].as<const uint32_t>()[p.eventWord] != 0) return bnnScalarWith(p, b, i0, i1, true);
  pickBnn(p.patterns)(p, b, i0, i1);
}

void segmentSpatialFast(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentSpatialParams>();
  const uint8_t* in = a.buffers[0].as<const uint8_t>();
  uint8_t* out = a.buffers[1].as<uint8_t>();
  const uint8_t* table = a.buffers[2].as<const uint8_t>();
  uint8_t* sil = a.buffers[3].as<uint8_t>();
  const size_t per = size_t(a.localSize[0]) * 4;
  const size_t i0 = size_t(a.groupBegin) * per;
  const size_t end = std::min(size_t(a.groupEnd) * per, size_t(p.groups) * 4);
  const size_t i1 = std::min<size_t>(end, p.pixels);
  thread_local std::vector<uint8_t> idx;
  for (size_t i = i0; i < i1;) {
    const uint32_t y = uint32_t(i / p.width), x0 = uint32_t(i % p.width);
    const uint32_t x1 = uint32_t(std::min<size_t>(p.width, x0 + (i1 - i)));
    spatialRow(p, in, table, out, sil, y, x0, x1, idx);
    i += x1 - x0;
  }
  for (size_t i = std::max(i0, i1); i < end; ++i) {
    out[i] = 0;
    if (p.writeSilhouette) sil[i] = 0;
  }
}

namespace {

// Pixel corrections of row y, columns [x0, x1), channel by channel (segGainMix row by row: the
// vertical mix of each tile column once, then the horizontal one per pixel; the same integers).
void gainRow(const uint32_t* gains, uint32_t shift, uint32_t tilesX, uint32_t tilesY, uint32_t y, uint32_t x0,
             uint32_t x1, uint16_t* out[3], std::vector<uint32_t>& column) {
  const SegGainAxis ay = segGainAxis(y, shift, tilesY);
  const uint32_t T = 1u << shift;
  column.resize(size_t(tilesX) * 3);
  for (uint32_t tx = 0; tx < tilesX; ++tx)
    for (uint32_t ch = 0; ch < 3; ++ch)
      column[3 * tx + ch] = gains[(ay.t0 * tilesX + tx) * HG_SEGMENT_GAIN_WORDS + ch] * (T - ay.w) +
                            gains[(ay.t1 * tilesX + tx) * HG_SEGMENT_GAIN_WORDS + ch] * ay.w;
  const uint32_t half = 1u << (2 * shift - 1);
  for (uint32_t x = x0; x < x1; ++x) {
    const SegGainAxis ax = segGainAxis(x, shift, tilesX);
    for (uint32_t ch = 0; ch < 3; ++ch)
      out[ch][x - x0] =
          uint16_t((column[3 * ax.t0 + ch] * (T - ax.w) + column[3 * ax.t1 + ch] * ax.w + half) >> (2 * shift));
  }
}

// Calls f(i, x0, x1, y) for the row pieces of pixels [i0, i1) of an image `width` wide.
template <class F>
void forRowPieces(size_t i0, size_t i1, uint32_t width, F&& f) {
  for (size_t i = i0; i < i1;) {
    const uint32_t y = uint32_t(i / width), x0 = uint32_t(i % width);
    const uint32_t x1 = uint32_t(std::min<size_t>(width, x0 + (i1 - i)));
    f(i, x0, x1, y);
    i += x1 - x0;
  }
}

// Calls f(i, x0, x1, corr) for the row pieces of pixels [i0, i1) with the pieces' corrections
// (corr[channel][x - x0], gainRow), in buffers kept per thread.
template <class F>
void forCorrectedRows(const uint32_t* gains, uint32_t shift, uint32_t tilesX, uint32_t tilesY, uint32_t width,
                      size_t i0, size_t i1, F&& f) {
  thread_local std::vector<uint16_t> corr;
  thread_local std::vector<uint32_t> column;
  corr.resize(size_t(width) * 3);
  uint16_t* c[3] = {corr.data(), corr.data() + width, corr.data() + 2 * size_t(width)};
  forRowPieces(i0, i1, width, [&](size_t i, uint32_t x0, uint32_t x1, uint32_t y) {
    gainRow(gains, shift, tilesX, tilesY, y, x0, x1, c, column);
    f(i, x0, x1, c);
  });
}

}  // namespace

void segmentCompensateFast(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentGainParams>();
  const size_t per = size_t(a.localSize[0]) * 4;
  const size_t i0 = size_t(a.groupBegin) * per;
  const size_t end = std::min(size_t(a.groupEnd) * per, size_t(p.groups) * 4);
  const size_t i1 = std::max(i0, std::min<size_t>(end, p.pixels));
  const uint8_t* rgb = a.buffers[0].as<const uint8_t>();
  const uint32_t* gains = a.buffers[1].as<const uint32_t>();
  uint8_t* out = a.buffers[2].as<uint8_t>();
  forCorrectedRows(gains, p.tileShift, p.tilesX, p.tilesY, p.width, i0, i1,
                   [&](size_t i, uint32_t x0, uint32_t x1, uint16_t* const* c) {
    const uint8_t* __restrict in = rgb + 3 * i;
    uint8_t* __restrict o = out + 3 * i;
    for (uint32_t k = 0; k < x1 - x0; ++k)
      for (uint32_t ch = 0; ch < 3; ++ch) o[3 * k + ch] = uint8_t(segCompensate(in[3 * k + ch], c[ch][k]));
  });
  std::memset(out + 3 * i1, 0, 3 * (end - i1));
}

namespace {

// segment.abstain over pixels [i0, i1): segAbstains written branch-free over whole planes, so that
// the compiler vectorises it (the reference gathers each pixel's patterns into a struct first).
// Loose: the tight-match rule is on (it reads the frame; the others read only the model). Gain:
// the range rules scale by the pixels' corrections corr[channel][i - i0]. Blend: a background
// pixel no other rule takes that lies farther than sqrt(blendD2) from every pattern held with the
// blend weight is marked 1 in `out`, for segmentAbstainFast to decide by the core's pair search.
// Inlined into an AVX2 and a plain instantiation below (GCC's and clang's target attributes; clang
// has no target_clones on templates).
template <uint32_t K, bool Loose, bool Gain, bool Blend>
__attribute__((always_inline)) inline void abstainRange(const SegmentAbstainParams& p, const uint8_t* __restrict rgb,
                                                        const uint8_t* model, const uint8_t* __restrict prob,
                                                        const uint8_t* __restrict sil, const uint16_t* const* corr,
                                                        uint8_t* __restrict out, size_t i0, size_t i1) {
  const size_t plane = size_t(p.groups) * 4;
  const uint8_t* __restrict col[K][3];
  const uint16_t* __restrict wt[K];
  for (uint32_t k = 0; k < K; ++k) {
    for (uint32_t c = 0; c < 3; ++c) col[k][c] = model + (3 * k + c) * plane;
    wt[k] = reinterpret_cast<const uint16_t*>(model + 3 * size_t(K) * plane) + k * plane;
  }
  const uint16_t* __restrict c0 = Gain ? corr[0] - i0 : nullptr;
  const uint16_t* __restrict c1 = Gain ? corr[1] - i0 : nullptr;
  const uint16_t* __restrict c2 = Gain ? corr[2] - i0 : nullptr;
  const uint32_t probMin = p.probMin, darkMax = p.darkMax, clipMin = p.clipMin, loose = p.looseMin2,
                 weightMin = p.weightMin, blendWeightMin = p.blendWeightMin, blendD2 = p.blendD2;
  constexpr bool Frame = Loose || Blend;
  for (size_t i = i0; i < i1; ++i) {
    const uint32_t x0 = Frame ? rgb[3 * i] : 0, x1 = Frame ? rgb[3 * i + 1] : 0, x2 = Frame ? rgb[3 * i + 2] : 0;
    const uint32_t g0 = Gain ? c0[i] : HG_SEGMENT_GAIN_ONE, g1 = Gain ? c1[i] : HG_SEGMENT_GAIN_ONE,
                   g2 = Gain ? c2[i] : HG_SEGMENT_GAIN_ONE;
    const uint32_t dark0 = darkMax * g0, dark1 = darkMax * g1, dark2 = darkMax * g2;
    const uint32_t clip0 = clipMin * g0, clip1 = clipMin * g1, clip2 = clipMin * g2;
    uint32_t strongest = 0, dark = 0, clipped = 0, nearest = 0xFFFFFFFFu, nearestHeld = 0xFFFFFFFFu;
#pragma GCC unroll 4
    for (uint32_t k = 0; k < K; ++k) {
      const uint32_t w = wt[k][i];
      const uint32_t v0 = col[k][0][i], v1 = col[k][1][i], v2 = col[k][2][i];
      const uint32_t d0 = v0 > x0 ? v0 - x0 : x0 - v0, d1 = v1 > x1 ? v1 - x1 : x1 - v1, d2 = v2 > x2 ? v2 - x2 : x2 - v2;
      const uint32_t dd = d0 * d0 + d1 * d1 + d2 * d2;
      const uint32_t s0 = v0 * HG_SEGMENT_GAIN_ONE, s1 = v1 * HG_SEGMENT_GAIN_ONE, s2 = v2 * HG_SEGMENT_GAIN_ONE;
      const uint32_t dk = (s0 < dark0 && s1 < dark1 && s2 < dark2) ? 1u : 0u;
      const uint32_t cl = (s0 >= clip0 ? 1u : 0u) + (s1 >= clip1 ? 1u : 0u) + (s2 >= clip2 ? 1u : 0u);
      const uint32_t cand = w >= weightMin ? dd : 0xFFFFFFFFu;
      nearest = std::min(nearest, cand);
      if (Blend) nearestHeld = std::min(nearestHeld, w >= blendWeightMin ? dd : 0xFFFFFFFFu);
      const bool stronger = w > strongest;
      strongest = stronger ? w : strongest;
      dark = stronger ? dk : dark;
      clipped = stronger ? cl : clipped;
    }
    const bool range = strongest != 0 && (dark != 0 || clipped >= 2);
    const bool unsure = prob[i] >= probMin || (Loose && nearest > loose) || range;
    // 255 | 1 = 255: a pixel another rule takes stays 255.
    const uint32_t o = (unsure ? 255u : 0u) | ((Blend && nearestHeld > blendD2) ? 1u : 0u);
    out[i] = uint8_t(sil[i] == 0 ? o : 0u);
  }
}

template <uint32_t K, bool Loose, bool Gain, bool Blend>
void abstainPlain(const SegmentAbstainParams& p, const uint8_t* rgb, const uint8_t* model, const uint8_t* prob,
                  const uint8_t* sil, const uint16_t* const* corr, uint8_t* out, size_t i0, size_t i1) {
  abstainRange<K, Loose, Gain, Blend>(p, rgb, model, prob, sil, corr, out, i0, i1);
}

#if defined(__x86_64__)
// The rules that read only the model (probability, dark, clipped), 16 pixels in 16-bit lanes:
// the default configuration, which GCC does not vectorise from abstainRange. The strongest
// pattern is the first of the largest weight, as in segAbstains.
template <uint32_t K>
HG_AVX2 size_t abstainModelRulesAvx2(const SegmentAbstainParams& p, const uint8_t* model, const uint8_t* prob,
                                     const uint8_t* sil, uint8_t* out, size_t i0, size_t i1) {
  const size_t plane = size_t(p.groups) * 4;
  const uint16_t* wt = reinterpret_cast<const uint16_t*>(model + 3 * size_t(K) * plane);
  const __m256i zero = _mm256_setzero_si256(), ones = _mm256_set1_epi16(-1), one = _mm256_set1_epi16(1);
  const __m256i probMin1 = _mm256_set1_epi16(int16_t(int(p.probMin) - 1));  // prob >= probMin: prob > probMin - 1
  const __m256i darkMax = _mm256_set1_epi16(int16_t(p.darkMax));
  const __m256i clipMin1 = _mm256_set1_epi16(int16_t(int(p.clipMin) - 1));
  size_t i = i0;
  for (; i + 16 <= i1; i += 16) {
    __m256i strongest = zero, flag = zero;
    for (uint32_t k = 0; k < K; ++k) {
      const __m256i w = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(wt + k * plane + i));
      __m256i dark = ones, clipped = zero;
      for (uint32_t c = 0; c < 3; ++c) {
        const __m256i v = load16(model + (3 * k + c) * plane + i);
        dark = _mm256_and_si256(dark, ltU16(v, darkMax));
        clipped = _mm256_sub_epi16(clipped, _mm256_cmpgt_epi16(v, clipMin1));  // +1 per clipped channel
      }
      const __m256i f = _mm256_or_si256(dark, _mm256_cmpgt_epi16(clipped, one));  // two or more clipped
      const __m256i stronger = gtU16(w, strongest);
      strongest = _mm256_max_epu16(strongest, w);
      flag = _mm256_blendv_epi8(flag, f, stronger);
    }
    const __m256i range = _mm256_andnot_si256(_mm256_cmpeq_epi16(strongest, zero), flag);
    const __m256i unsure = _mm256_or_si256(_mm256_cmpgt_epi16(load16(prob + i), probMin1), range);
    const __m256i background = _mm256_cmpeq_epi16(load16(sil + i), zero);
    store16(out + i, _mm256_and_si256(_mm256_and_si256(unsure, background), _mm256_set1_epi16(255)));
  }
  return i;
}

template <uint32_t K, bool Loose, bool Gain, bool Blend>
__attribute__((target("avx2"))) void abstainAvx2(const SegmentAbstainParams& p, const uint8_t* rgb,
                                                 const uint8_t* model, const uint8_t* prob, const uint8_t* sil,
                                                 const uint16_t* const* corr, uint8_t* out, size_t i0, size_t i1) {
  if constexpr (!Loose && !Gain && !Blend) i0 = abstainModelRulesAvx2<K>(p, model, prob, sil, out, i0, i1);
  abstainRange<K, Loose, Gain, Blend>(p, rgb, model, prob, sil, corr, out, i0, i1);
}
#endif

template <uint32_t K, bool Loose, bool Gain, bool Blend>
void abstainChoose(bool avx2, const SegmentAbstainParams& p, const uint8_t* rgb, const uint8_t* model,
                   const uint8_t* prob, const uint8_t* sil, const uint16_t* const* corr, uint8_t* out, size_t i0,
                   size_t i1) {
#if defined(__x86_64__)
  if (avx2) return abstainAvx2<K, Loose, Gain, Blend>(p, rgb, model, prob, sil, corr, out, i0, i1);
#endif
  (void)avx2;
  abstainPlain<K, Loose, Gain, Blend>(p, rgb, model, prob, sil, corr, out, i0, i1);
}

}  // namespace

void segmentAbstainFast(const CpuKernelArgs& a) {
  const auto& p = a.param<SegmentAbstainParams>();
  const size_t per = size_t(a.localSize[0]) * 4;
  const size_t i0 = size_t(a.groupBegin) * per;
  const size_t end = std::min(size_t(a.groupEnd) * per, size_t(p.groups) * 4);
  const size_t i1 = std::max(i0, std::min<size_t>(end, p.pixels));
  const uint8_t* rgb = a.buffers[0].as<const uint8_t>();
  const uint8_t* model = a.buffers[1].as<const uint8_t>();
  const uint8_t* prob = a.buffers[2].as<const uint8_t>();
  const uint8_t* sil = a.buffers[3].as<const uint8_t>();
  uint8_t* out = a.buffers[4].as<uint8_t>();
#if defined(__x86_64__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
#else
  constexpr bool avx2 = false;
#endif
  const bool loose = p.looseMin2 != 0xFFFFFFFFu, blend = p.blendWeightMin != 0;
  auto run = [&](auto k) {
    constexpr uint32_t K = decltype(k)::value;
    using Fn = void (*)(bool, const SegmentAbstainParams&, const uint8_t*, const uint8_t*, const uint8_t*,
                        const uint8_t*, const uint16_t* const*, uint8_t*, size_t, size_t);
    // [loose][gain][blend]
    static constexpr Fn fns[2][2][2] = {
        {{abstainChoose<K, false, false, false>, abstainChoose<K, false, false, true>},
         {abstainChoose<K, false, true, false>, abstainChoose<K, false, true, true>}},
        {{abstainChoose<K, true, false, false>, abstainChoose<K, true, false, true>},
         {abstainChoose<K, true, true, false>, abstainChoose<K, true, true, true>}}};
    if (p.tileShift == 0) {
      fns[loose][0][blend](avx2, p, rgb, model, prob, sil, nullptr, out, i0, i1);
      return;
    }
    const uint32_t* gains = a.buffers[5].as<const uint32_t>();
    forCorrectedRows(gains, p.tileShift, p.tilesX, p.tilesY, p.width, i0, i1,
                     [&](size_t i, uint32_t x0, uint32_t x1, uint16_t* const* c) {
      fns[loose][1][blend](avx2, p, rgb, model, prob, sil, c, out, i, i + (x1 - x0));
    });
  };
  switch (p.patterns) {
    case 1: run(std::integral_constant<uint32_t, 1>{}); break;
    case 2: run(std::integral_constant<uint32_t, 2>{}); break;
    case 3: run(std::integral_constant<uint32_t, 3>{}); break;
    default: run(std::integral_constant<uint32_t, 4>{}); break;
  }
  if (blend) {
    // The pixels abstainRange marked 1 (far from every held pattern: few on a still background):
    // the core's pair search decides them.
    const size_t plane = size_t(p.groups) * 4;
    for (size_t i = i0; i < i1; ++i)
      if (out[i] == 1)
        out[i] = segBlendDistance2(segmentLoadPixel(model, plane, p.patterns, i), p.patterns, p.blendWeightMin,
                                   p.blendSep2, rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]) <= p.blendD2
                     ? 255
                     : 0;
  }
  for (size_t i = i1; i < end; ++i) out[i] = 0;
}

}  // namespace hg
