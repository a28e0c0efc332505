// CPU reference of the quadtree family (the specification the GLSL and OpenCL versions match
// bit for bit), the CPU backend's faster level-0 path, and the family's registration.
#include <cstring>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "quadtree/quadtree.cl.h"
#include "quadtree/quadtree.h"
#if HG_HAVE_SPIRV
#include "quadtree/quadtree_base.spv.h"
#include "quadtree/quadtree_reduce.spv.h"
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace hg {
namespace {

// ---- the reference: one function per invocation, exactly what each GPU thread computes ----

uint32_t validBits(uint32_t n) { return n >= 32 ? 0xffffffffu : ((1u << n) - 1u); }

void baseInvocation(const QuadtreeBaseParams& p, const uint8_t* mask, const uint32_t* prev,
                    uint32_t* out, uint32_t wx, uint32_t y) {
  if (wx >= p.pitch || y >= p.height) return;
  const uint32_t x0 = wx * 32;
  const uint32_t n = std::min(32u, p.width - x0);
  uint32_t set = 0;
  for (uint32_t i = 0; i < n; ++i)
    if (mask[size_t(y) * p.width + x0 + i] != 0) set |= 1u << i;
  const uint32_t valid = validBits(n);
  const uint32_t word = y * p.pitch + wx;
  out[word] = set;                 // any
  out[p.plane + word] = set | ~valid;  // all: padding is neutral (1)
  out[2 * p.plane + word] = p.hasPrevious ? (set ^ prev[word]) : valid;  // chg
}

// Gathers the even bits of x into the low 16 bits.
uint32_t evenBits(uint32_t x) {
  x &= 0x55555555u;
  x = (x | (x >> 1)) & 0x33333333u;
  x = (x | (x >> 2)) & 0x0f0f0f0fu;
  x = (x | (x >> 4)) & 0x00ff00ffu;
  x = (x | (x >> 8)) & 0x0000ffffu;
  return x;
}

void reduceInvocation(const QuadtreeReduceParams& p, uint32_t* pyr, uint32_t wx, uint32_t y) {
  if (wx >= p.dstPitch || y >= p.dstHeight) return;
  auto src = [&](uint32_t plane, uint32_t sx, uint32_t sy, uint32_t neutral) {
    if (sx >= p.srcPitch || sy >= p.srcHeight) return neutral;
    return pyr[p.srcOffset + plane * p.srcPlane + sy * p.srcPitch + sx];
  };
  uint32_t out[3];
  for (uint32_t plane = 0; plane < 3; ++plane) {
    const bool isAll = plane == 1;  // `all` combines with AND, `any` and `chg` with OR
    const uint32_t neutral = isAll ? 0xffffffffu : 0u;
    uint32_t halves[2];
    for (uint32_t h = 0; h < 2; ++h) {
      const uint32_t a = src(plane, 2 * wx + h, 2 * y, neutral);
      const uint32_t b = src(plane, 2 * wx + h, 2 * y + 1, neutral);
      uint32_t v = isAll ? (a & b) : (a | b);      // the two child rows
      v = isAll ? (v & (v >> 1)) : (v | (v >> 1));  // horizontal pairs land on even bits
      halves[h] = evenBits(v);
    }
    out[plane] = halves[0] | (halves[1] << 16);
  }
  const uint32_t word = p.dstOffset + y * p.dstPitch + wx;
  pyr[word] = out[0];
  pyr[word + p.dstPlane] = out[1];
  pyr[word + 2 * p.dstPlane] = out[2];
}

template <class F>
void forEachInvocation2D(const CpuKernelArgs& a, F&& f) {
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const auto id = a.groupId(g);
    for (uint32_t ly = 0; ly < a.localSize[1]; ++ly)
      for (uint32_t lx = 0; lx < a.localSize[0]; ++lx)
        f(id[0] * a.localSize[0] + lx, id[1] * a.localSize[1] + ly);
  }
}

void baseRef(const CpuKernelArgs& a) {
  const auto& p = a.param<QuadtreeBaseParams>();
  forEachInvocation2D(a, [&](uint32_t wx, uint32_t y) {
    baseInvocation(p, a.buffers[0].as<const uint8_t>(), a.buffers[1].as<const uint32_t>(),
                   a.buffers[2].as<uint32_t>(), wx, y);
  });
}

void reduceRef(const CpuKernelArgs& a) {
  const auto& p = a.param<QuadtreeReduceParams>();
  forEachInvocation2D(a, [&](uint32_t wx, uint32_t y) {
    reduceInvocation(p, a.buffers[0].as<uint32_t>(), wx, y);
  });
}

// ---- the CPU backend's level-0 path: same results, 16 mask bytes per instruction ----

// One bit per non-zero byte of mask[0..31].
uint32_t packNonZero32(const uint8_t* m) {
#if defined(__SSE2__)
  const __m128i zero = _mm_setzero_si128();
  const __m128i lo = _mm_loadu_si128(reinterpret_cast<const __m128i*>(m));
  const __m128i hi = _mm_loadu_si128(reinterpret_cast<const __m128i*>(m + 16));
  const uint32_t zlo = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(lo, zero)));
  const uint32_t zhi = static_cast<uint32_t>(_mm_movemask_epi8(_mm_cmpeq_epi8(hi, zero)));
  return ~(zlo | (zhi << 16));
#else
  uint32_t set = 0;
  for (uint32_t i = 0; i < 32; ++i)
    if (m[i]) set |= 1u << i;
  return set;
#endif
}

void baseFast(const CpuKernelArgs& a) {
  const auto& p = a.param<QuadtreeBaseParams>();
  const uint8_t* mask = a.buffers[0].as<const uint8_t>();
  const uint32_t* prev = a.buffers[1].as<const uint32_t>();
  uint32_t* out = a.buffers[2].as<uint32_t>();
  const uint32_t fullWords = p.width / 32;
  // Whole rows per workgroup row-band keep the loads sequential.
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const auto id = a.groupId(g);
    const uint32_t wx0 = id[0] * a.localSize[0];
    const uint32_t wx1 = std::min(p.pitch, wx0 + a.localSize[0]);
    for (uint32_t ly = 0; ly < a.localSize[1]; ++ly) {
      const uint32_t y = id[1] * a.localSize[1] + ly;
      if (y >= p.height) break;
      const uint8_t* row = mask + size_t(y) * p.width;
      for (uint32_t wx = wx0; wx < wx1; ++wx) {
        if (wx >= fullWords) {
          baseInvocation(p, mask, prev, out, wx, y);
          continue;
        }
        const uint32_t set = packNonZero32(row + wx * 32);
        const uint32_t word = y * p.pitch + wx;
        out[word] = set;
        out[p.plane + word] = set;
        out[2 * p.plane + word] = p.hasPrevious ? (set ^ prev[word]) : 0xffffffffu;
      }
    }
  }
}

}  // namespace

std::vector<uint32_t> quadtreeReference(const QuadtreeLayout& layout, const uint8_t* mask,
                                        const uint32_t* previous) {
  std::vector<uint32_t> out(layout.words(), 0);
  const QuadtreeBaseParams bp = layout.baseParams(previous != nullptr);
  const QuadtreeLevel& l0 = layout.level(0);
  for (uint32_t y = 0; y < l0.height; ++y)
    for (uint32_t wx = 0; wx < l0.pitch; ++wx)
      baseInvocation(bp, mask, previous, out.data(), wx, y);
  for (uint32_t l = 1; l < layout.levelCount(); ++l) {
    const QuadtreeReduceParams rp = layout.reduceParams(l);
    for (uint32_t y = 0; y < rp.dstHeight; ++y)
      for (uint32_t wx = 0; wx < rp.dstPitch; ++wx) reduceInvocation(rp, out.data(), wx, y);
  }
  return out;
}

void registerQuadtreeKernels(KernelRegistry& r) {
  KernelDesc base;
  base.name = "quadtree.base";
  base.bufferCount = 3;
  base.paramBytes = sizeof(QuadtreeBaseParams);
  base.localSize = {HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1};
  base.cpuReference = baseRef;
  base.cpuFast = baseFast;
  base.openclSource = hg_cl_quadtree;
  base.openclEntry = "quadtree_base";
  KernelDesc reduce = base;
  reduce.name = "quadtree.reduce";
  reduce.bufferCount = 1;
  reduce.paramBytes = sizeof(QuadtreeReduceParams);
  reduce.cpuReference = reduceRef;
  reduce.cpuFast = nullptr;
  reduce.openclEntry = "quadtree_reduce";
#if HG_HAVE_SPIRV
  base.spirv = hg_spv_quadtree_base;
  reduce.spirv = hg_spv_quadtree_reduce;
#endif
  r.add(std::move(base));
  r.add(std::move(reduce));
}

}  // namespace hg
