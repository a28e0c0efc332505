// The CPU backend's octree.check: octree_core.h as it is, with the projection of a node's eight
// corners in the eight lanes of AVX2 registers. Lane k performs exactly the scalar operations
// of corner k (the same products and sums in the same order, IEEE single precision, no fused
// multiply-adds), so the rectangles, and so the trees, are the reference's bit for bit; the
// conformance suite checks it like any backend. Projection is about 80% of a check in scalar
// code.
#include <immintrin.h>

#include <bit>
#include <cmath>

#include "engine/kernel_registry.h"
#include "octree/octree_fast.h"
#include "octree/octree_params.h"

// A namespace of its own: these inline functions differ from the reference's in what
// octCheckNode calls, so they must not share its names.
namespace octfast {
#define HG_OCT_FAST_PROJECT octProjectAvx2
#include "octree/octree_core.h"
#undef HG_OCT_FAST_PROJECT
}  // namespace octfast

namespace octfast::hg {

#define HG_AVX2 __attribute__((target("avx2")))

namespace {

// Lane-wise octPixelLo: the largest i with (i - C_LO) * w <= x, clamped to [-1, W], from the guess.
HG_AVX2 __m256i pixelLo(__m256 x, __m256 w, __m256 guess, int W) {
  const __m256 cLo = _mm256_set1_ps(HG_OCT_C_LO);
  __m256 g = _mm256_add_ps(guess, cLo);
  g = _mm256_max_ps(g, _mm256_set1_ps(-2.0f));
  g = _mm256_min_ps(g, _mm256_set1_ps(float(W + 1)));
  __m256i i = _mm256_cvttps_epi32(_mm256_floor_ps(g));
  const __m256i lo = _mm256_set1_epi32(-1), hi = _mm256_set1_epi32(W);
  i = _mm256_max_epi32(lo, _mm256_min_epi32(hi, i));
  for (;;) {  // down while (i - C_LO) * w > x
    const __m256 t = _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(i), cLo), w);
    const __m256i m = _mm256_and_si256(_mm256_cmpgt_epi32(i, lo), _mm256_castps_si256(_mm256_cmp_ps(t, x, _CMP_GT_OQ)));
    if (_mm256_testz_si256(m, m)) break;
    i = _mm256_add_epi32(i, m);  // m is -1 where the lane steps down
  }
  const __m256i one = _mm256_set1_epi32(1);
  for (;;) {  // up while (i + 1 - C_LO) * w <= x
    const __m256i next = _mm256_add_epi32(i, one);
    const __m256 t = _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(next), cLo), w);
    const __m256i m = _mm256_and_si256(_mm256_cmpgt_epi32(hi, i), _mm256_castps_si256(_mm256_cmp_ps(t, x, _CMP_LE_OQ)));
    if (_mm256_testz_si256(m, m)) break;
    i = _mm256_sub_epi32(i, m);
  }
  return i;
}

// Lane-wise octPixelHi.
HG_AVX2 __m256i pixelHi(__m256 x, __m256 w, __m256i lo, int W) {
  const __m256i next = _mm256_add_epi32(lo, _mm256_set1_epi32(1));
  const __m256 t = _mm256_mul_ps(_mm256_sub_ps(_mm256_cvtepi32_ps(next), _mm256_set1_ps(HG_OCT_C_HI)), w);
  const __m256i m = _mm256_and_si256(_mm256_cmpgt_epi32(_mm256_set1_epi32(W), lo),
                                     _mm256_castps_si256(_mm256_cmp_ps(t, x, _CMP_LE_OQ)));
  return _mm256_sub_epi32(lo, m);
}

HG_AVX2 int hmin(__m256i v) {
  __m128i m = _mm_min_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, 0x4E));
  m = _mm_min_epi32(m, _mm_shuffle_epi32(m, 0xB1));
  return _mm_cvtsi128_si32(m);
}
HG_AVX2 int hmax(__m256i v) {
  __m128i m = _mm_max_epi32(_mm256_castsi256_si128(v), _mm256_extracti128_si256(v, 1));
  m = _mm_max_epi32(m, _mm_shuffle_epi32(m, 0x4E));
  m = _mm_max_epi32(m, _mm_shuffle_epi32(m, 0xB1));
  return _mm_cvtsi128_si32(m);
}

// One row of the projection for every corner: ((p[0] x + p[1] y) + p[2] z) + p[3].
HG_AVX2 __m256 row(const hg_uint* p, __m256 fx, __m256 fy, __m256 fz) {
  const __m256 a = _mm256_set1_ps(std::bit_cast<float>(p[0])), b = _mm256_set1_ps(std::bit_cast<float>(p[1]));
  const __m256 c = _mm256_set1_ps(std::bit_cast<float>(p[2])), d = _mm256_set1_ps(std::bit_cast<float>(p[3]));
  return _mm256_add_ps(_mm256_add_ps(_mm256_add_ps(_mm256_mul_ps(a, fx), _mm256_mul_ps(b, fy)), _mm256_mul_ps(c, fz)), d);
}

}  // namespace

HG_AVX2 OctRect octProjectAvx2(const hg_uint* cam, const hg_uint*, const hg_uint*, hg_uint cb, hg_uint gx, hg_uint gy,
                               hg_uint gz, hg_uint span) {
  OctRect r{0, 0, 0, 0, 0u};
  const int W = int(cam[cb + HG_OCT_CAM_WIDTH]), H = int(cam[cb + HG_OCT_CAM_HEIGHT]);
  // Corner k = (k & 1, k >> 1 & 1, k >> 2) in lane k.
  const float x0 = float(gx), x1 = float(gx + span), y0 = float(gy), y1 = float(gy + span);
  const float z0 = float(gz), z1 = float(gz + span);
  const __m256 fx = _mm256_setr_ps(x0, x1, x0, x1, x0, x1, x0, x1);
  const __m256 fy = _mm256_setr_ps(y0, y0, y1, y1, y0, y0, y1, y1);
  const __m256 fz = _mm256_setr_ps(z0, z0, z0, z0, z1, z1, z1, z1);
  const __m256 w = row(cam + cb + 8, fx, fy, fz);
  if (_mm256_movemask_ps(_mm256_cmp_ps(w, _mm256_set1_ps(0.001f), _CMP_GT_OQ)) != 0xFF) {
    r.flags = HG_OCT_P_BEHIND;
    return r;
  }
  const __m256 u = row(cam + cb + 0, fx, fy, fz), v = row(cam + cb + 4, fx, fy, fz);
  const __m256 inv = _mm256_div_ps(_mm256_set1_ps(1.0f), w);
  const __m256i ulo = pixelLo(u, w, _mm256_mul_ps(u, inv), W);
  const __m256i vlo = pixelLo(v, w, _mm256_mul_ps(v, inv), H);
  const int xmin = hmin(ulo), xmax = hmax(pixelHi(u, w, ulo, W));
  const int ymin = hmin(vlo), ymax = hmax(pixelHi(v, w, vlo, H));
  if (xmax < 0 || ymax < 0 || xmin > W - 1 || ymin > H - 1) {
    r = {xmin, ymin, xmax + 1, ymax + 1, 0u};  // as octProject: the extent out of view
    return r;
  }
  r.flags = HG_OCT_P_VISIBLE;
  if (xmin >= 0 && ymin >= 0 && xmax <= W - 1 && ymax <= H - 1) r.flags |= HG_OCT_P_INSIDE;
  r.x0 = std::max(xmin, 0);
  r.y0 = std::max(ymin, 0);
  r.x1 = std::min(xmax, W - 1) + 1;
  r.y1 = std::min(ymax, H - 1) + 1;
  return r;
}

}  // namespace octfast::hg

namespace hg {

namespace {

void checkAvx2(const CpuKernelArgs& a) {
  const auto* cam = a.buffers[0].as<const uint32_t>();
  const auto* pyr = a.buffers[1].as<const uint32_t>();
  const auto* sta = a.buffers[2].as<const uint32_t>();
  auto* work = a.buffers[3].as<uint32_t>();
  auto* tree = a.buffers[4].as<uint32_t>();
  const auto& p = a.param<OctreeLevelParams>();
  // The nodes an item reads are scattered over the pool (blocks are reused from a ring): fetch
  // the record a few items ahead while this one is checked, as a GPU's many warps would hide it.
  const uint32_t count = work[HG_OCT_WH_COUNT + p.depth], first = work[HG_OCT_WH_START + p.depth];
  constexpr uint32_t kAhead = 8;
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const uint32_t base = a.groupId(g)[0] * a.localSize[0];
    for (uint32_t l = 0; l < a.localSize[0]; ++l) {
      const uint32_t i = base + l;
      if (i + kAhead < count) {
        const uint32_t ahead = work[octfast::hg::octItemBase(first + i + kAhead) + HG_OCT_I_NODE];
        __builtin_prefetch(&tree[octfast::hg::octNodeBase(ahead)]);
      }
      octfast::hg::octCheckNode(cam, pyr, sta, work, tree, p, i);
    }
  }
}

}  // namespace

CpuKernelFn octreeCheckFast() {
  static const bool avx2 = __builtin_cpu_supports("avx2");
  return avx2 ? checkAvx2 : nullptr;
}

}  // namespace hg
