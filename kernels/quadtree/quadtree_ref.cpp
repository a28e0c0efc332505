// CPU reference of the quadtree family (the specification the GLSL and OpenCL versions match
// bit for bit), the CPU backend's faster level-0 path, and the family's registration.
#include <cstring>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "quadtree/quadtree.cl.h"
#include "quadtree/quadtree.h"
#include "quadtree/quadtree_core.h"
#if HG_HAVE_SPIRV
#include "quadtree/quadtree_base.spv.h"
#include "quadtree/quadtree_reduce.spv.h"
#endif
#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace hg {
namespace {

// ---- the reference: one function per invocation, exactly what each GPU thread computes ----

uint32_t validBits(uint32_t n) { return n >= 32 ? 0xffffffffu : ((1u << n) - 1u); }

using Word3 = QtWord3;

// Level-0 word (wx, y): 32 pixels, one at a time (the specification qtLevel0Word's byte tricks
// are checked against); the neutral value outside the level.
Word3 level0Word(const QuadtreeBaseParams& p, const uint8_t* mask, const uint32_t* prev,
                 uint32_t wx, uint32_t y) {
  if (wx >= p.pitch || y >= p.height) return qtNeutral();
  const uint32_t x0 = wx * 32;
  const uint32_t n = std::min(32u, p.width - x0);
  uint32_t set = 0;
  for (uint32_t i = 0; i < n; ++i)
    if (mask[size_t(y) * p.width + x0 + i] != 0) set |= 1u << i;
  const uint32_t valid = validBits(n);
  return {set,                                                   // any
          set | ~valid,                                          // all: padding is neutral (1)
          p.hasPrevious ? (set ^ prev[y * p.pitch + wx]) : valid};  // chg
}

// Invocation (wx, y) of quadtree.base: level-0 words (2wx..2wx+1, 2y..2y+1) and level-1 word
// (wx, y) when level 1 exists.
void baseInvocation(const QuadtreeBaseParams& p, const uint8_t* mask, const uint32_t* prev,
                    uint32_t* out, uint32_t wx, uint32_t y) {
  if (wx * 2 >= p.pitch || y * 2 >= p.height) return;
  Word3 w[2][2];
  for (uint32_t r = 0; r < 2; ++r)
    for (uint32_t h = 0; h < 2; ++h) {
      const uint32_t cx = 2 * wx + h, cy = 2 * y + r;
      w[r][h] = level0Word(p, mask, prev, cx, cy);
      if (cx < p.pitch && cy < p.height) HG_QT_STORE(out, cy * p.pitch + cx, p.plane, w[r][h]);
    }
  if (p.level1Pitch == 0) return;
  HG_QT_STORE(out, p.level1Offset + y * p.level1Pitch + wx, p.level1Pitch * p.level1Height,
              qtParentWord3(w[0][0], w[0][1], w[1][0], w[1][1]));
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
    qtReduce(a.buffers[0].as<uint32_t>(), p, wx, y);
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

// Level 0 of one row: words [wx0, wx1) of row y, all of them whole (32 in-image pixels).
// Compiled twice: for the baseline ISA and for AVX2, chosen at run time (one 32-byte compare
// per word instead of two 16-byte ones).
#define HG_BASE_ROW_BODY                                                         \
  for (uint32_t wx = wx0; wx < wx1; ++wx) {                                      \
    const uint32_t set = PACK(row + size_t(wx) * 32);                            \
    out[wx] = set;                                                               \
    outAll[wx] = set;                                                            \
    outChg[wx] = prev ? (set ^ prev[wx]) : 0xffffffffu;                          \
  }

#define PACK packNonZero32
void baseRowsGeneric(const uint8_t* row, const uint32_t* prev, uint32_t* out, uint32_t* outAll,
                     uint32_t* outChg, uint32_t wx0, uint32_t wx1) {
  HG_BASE_ROW_BODY
}
#undef PACK

#if defined(__x86_64__)
__attribute__((target("avx2"))) inline uint32_t packNonZero32Avx2(const uint8_t* m) {
  const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(m));
  return ~static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(v, _mm256_setzero_si256())));
}
#define PACK packNonZero32Avx2
__attribute__((target("avx2"))) void baseRowsAvx2(const uint8_t* row, const uint32_t* prev,
                                                  uint32_t* out, uint32_t* outAll,
                                                  uint32_t* outChg, uint32_t wx0, uint32_t wx1) {
  HG_BASE_ROW_BODY
}
#undef PACK
#endif
#undef HG_BASE_ROW_BODY

using BaseRowsFn = void (*)(const uint8_t*, const uint32_t*, uint32_t*, uint32_t*, uint32_t*,
                            uint32_t, uint32_t);
BaseRowsFn pickBaseRows() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) return baseRowsAvx2;
#endif
  return baseRowsGeneric;
}

// Even bits of a 64-bit word gathered into 32: one output word from both source words at once.
uint32_t evenBits64(uint64_t x) {
  x &= 0x5555555555555555ull;
  x = (x | (x >> 1)) & 0x3333333333333333ull;
  x = (x | (x >> 2)) & 0x0f0f0f0f0f0f0f0full;
  x = (x | (x >> 4)) & 0x00ff00ff00ff00ffull;
  x = (x | (x >> 8)) & 0x0000ffff0000ffffull;
  x = (x | (x >> 16)) & 0x00000000ffffffffull;
  return static_cast<uint32_t>(x);
}

// One plane of one destination row. A missing second source row behaves like a copy of the
// first (x|x = x, x&x = x), which keeps the interior loop free of branches so the compiler
// vectorises it; only a trailing odd source word needs the neutral value.
template <bool All>
__attribute__((always_inline)) inline void reduceRow(const uint32_t* r0, const uint32_t* r1,
                                                     uint32_t* out, uint32_t wx0, uint32_t wx1,
                                                     uint32_t srcPitch) {
  const uint32_t interior = std::min(wx1, srcPitch / 2);
  for (uint32_t wx = wx0; wx < interior; ++wx) {
    uint64_t a, b;
    std::memcpy(&a, r0 + 2 * wx, 8);
    std::memcpy(&b, r1 + 2 * wx, 8);
    uint64_t v = All ? (a & b) : (a | b);
    v = All ? (v & (v >> 1)) : (v | (v >> 1));
    out[wx] = evenBits64(v);
  }
  for (uint32_t wx = std::max(wx0, interior); wx < wx1; ++wx) {
    const uint64_t neutralHi = All ? 0xffffffff00000000ull : 0;
    const uint64_t a = r0[2 * wx] | neutralHi, b = r1[2 * wx] | neutralHi;
    uint64_t v = All ? (a & b) : (a | b);
    v = All ? (v & (v >> 1)) : (v | (v >> 1));
    out[wx] = evenBits64(v);
  }
}

#define HG_REDUCE_ROWS_BODY                                                           \
  for (uint32_t plane = 0; plane < 3; ++plane) {                                      \
    const uint32_t* r0 = pyr + p.srcOffset + plane * p.srcPlane + 2 * y * p.srcPitch; \
    const uint32_t* r1 = 2 * y + 1 < p.srcHeight ? r0 + p.srcPitch : r0;              \
    uint32_t* out = pyr + p.dstOffset + plane * p.dstPlane + y * p.dstPitch;          \
    if (plane == 1)                                                                   \
      reduceRow<true>(r0, r1, out, wx0, wx1, p.srcPitch);                             \
    else                                                                              \
      reduceRow<false>(r0, r1, out, wx0, wx1, p.srcPitch);                            \
  }

void reduceRowsGeneric(const QuadtreeReduceParams& p, uint32_t* pyr, uint32_t y, uint32_t wx0,
                       uint32_t wx1) {
  HG_REDUCE_ROWS_BODY
}
#if defined(__x86_64__)
__attribute__((target("avx2"))) void reduceRowsAvx2(const QuadtreeReduceParams& p, uint32_t* pyr,
                                                    uint32_t y, uint32_t wx0, uint32_t wx1) {
  HG_REDUCE_ROWS_BODY
}
#endif
#undef HG_REDUCE_ROWS_BODY

using ReduceRowsFn = void (*)(const QuadtreeReduceParams&, uint32_t*, uint32_t, uint32_t, uint32_t);
ReduceRowsFn pickReduceRows() {
#if defined(__x86_64__)
  if (__builtin_cpu_supports("avx2")) return reduceRowsAvx2;
#endif
  return reduceRowsGeneric;
}

void reduceFast(const CpuKernelArgs& a) {
  static const ReduceRowsFn reduceRows = pickReduceRows();
  const auto& p = a.param<QuadtreeReduceParams>();
  uint32_t* pyr = a.buffers[0].as<uint32_t>();
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const auto id = a.groupId(g);
    const uint32_t wx0 = id[0] * a.localSize[0];
    const uint32_t wx1 = std::min(p.dstPitch, wx0 + a.localSize[0]);
    for (uint32_t ly = 0; ly < a.localSize[1]; ++ly) {
      const uint32_t y = id[1] * a.localSize[1] + ly;
      if (y >= p.dstHeight) break;
      reduceRows(p, pyr, y, wx0, wx1);
    }
  }
}

// Level 0 a row at a time (whole words packed 32 bytes per compare), then level 1 of the same
// tile from the words just written, while they are still in L1.
void baseFast(const CpuKernelArgs& a) {
  static const BaseRowsFn baseRows = pickBaseRows();
  static const ReduceRowsFn reduceRows = pickReduceRows();
  const auto& p = a.param<QuadtreeBaseParams>();
  const uint8_t* mask = a.buffers[0].as<const uint8_t>();
  const uint32_t* prev = a.buffers[1].as<const uint32_t>();
  uint32_t* out = a.buffers[2].as<uint32_t>();
  const uint32_t fullWords = p.width / 32;
  const QuadtreeReduceParams level1{0, p.pitch, p.height, p.plane, p.level1Offset,
                                    p.level1Pitch, p.level1Height,
                                    p.level1Pitch * p.level1Height};
  const QuadtreeBaseParams rowParams = p;
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const auto id = a.groupId(g);
    const uint32_t wx0 = id[0] * a.localSize[0];                     // level-1 words
    const uint32_t wx1 = std::min((p.pitch + 1) / 2, wx0 + a.localSize[0]);
    const uint32_t cx0 = 2 * wx0, cx1 = std::min(p.pitch, 2 * wx1);  // level-0 words
    const uint32_t whole = std::min(cx1, std::max(cx0, fullWords));
    for (uint32_t ly = 0; ly < a.localSize[1]; ++ly) {
      const uint32_t y1 = id[1] * a.localSize[1] + ly;
      if (2 * y1 >= p.height) break;
      for (uint32_t y = 2 * y1; y < std::min(p.height, 2 * y1 + 2); ++y) {
        const size_t w0 = size_t(y) * p.pitch;
        baseRows(mask + size_t(y) * p.width, p.hasPrevious ? prev + w0 : nullptr, out + w0,
                 out + p.plane + w0, out + 2 * p.plane + w0, cx0, whole);
        for (uint32_t cx = whole; cx < cx1; ++cx)
          HG_QT_STORE(out, uint32_t(w0) + cx, p.plane, level0Word(rowParams, mask, prev, cx, y));
      }
      if (p.level1Pitch) reduceRows(level1, out, y1, wx0, wx1);
    }
  }
}

}  // namespace

std::vector<uint32_t> quadtreeReference(const QuadtreeLayout& layout, const uint8_t* mask,
                                        const uint32_t* previous) {
  std::vector<uint32_t> out(layout.words(), 0);
  const QuadtreeBaseParams bp = layout.baseParams(previous != nullptr);
  const auto grid = layout.baseGrid();
  for (uint32_t y = 0; y < grid[1]; ++y)
    for (uint32_t wx = 0; wx < grid[0]; ++wx) baseInvocation(bp, mask, previous, out.data(), wx, y);
  for (uint32_t l = 2; l < layout.levelCount(); ++l) {
    const QuadtreeReduceParams rp = layout.reduceParams(l);
    for (uint32_t y = 0; y < rp.dstHeight; ++y)
      for (uint32_t wx = 0; wx < rp.dstPitch; ++wx) qtReduce(out.data(), rp, wx, y);
  }
  return out;
}

namespace {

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
  reduce.cpuFast = reduceFast;
  reduce.openclEntry = "quadtree_reduce";
#if HG_HAVE_SPIRV
  base.spirv = hg_spv_quadtree_base;
  reduce.spirv = hg_spv_quadtree_reduce;
#endif
  r.add(std::move(base));
  r.add(std::move(reduce));
}

}  // namespace

HG_KERNEL_FAMILY(quadtree, registerQuadtreeKernels);

}  // namespace hg
