// The quadtree family in OpenCL C; see quadtree_params.h for the layout and quadtree_ref.cpp
// for the reference these must match bit for bit.
#include "quadtree/quadtree_params.h"

// Gathers the even bits of x into the low 16 bits.
inline uint evenBits(uint x) {
  x &= 0x55555555u;
  x = (x | (x >> 1)) & 0x33333333u;
  x = (x | (x >> 2)) & 0x0f0f0f0fu;
  x = (x | (x >> 4)) & 0x00ff00ffu;
  x = (x | (x >> 8)) & 0x0000ffffu;
  return x;
}

// One parent word from its 2x2 child words: `all` combines with AND, `any` and `chg` with OR,
// vertically, then in horizontal pairs that land on even bits.
inline uint parentWord(uint r0lo, uint r0hi, uint r1lo, uint r1hi, bool isAll) {
  uint lo = isAll ? (r0lo & r1lo) : (r0lo | r1lo);
  uint hi = isAll ? (r0hi & r1hi) : (r0hi | r1hi);
  lo = isAll ? (lo & (lo >> 1)) : (lo | (lo >> 1));
  hi = isAll ? (hi & (hi >> 1)) : (hi | (hi >> 1));
  return evenBits(lo) | (evenBits(hi) << 16);
}

// One bit per non-zero byte of w, in byte order: the high bit of each byte after adding 0x7f
// to its low seven bits, gathered to bits 21..24 by a carry-free multiply.
inline uint nonZeroBytes(uint w) {
  const uint t = ((((w & 0x7f7f7f7fu) + 0x7f7f7f7fu) | w) & 0x80808080u) >> 7;
  return ((t * 0x00204081u) >> 21) & 0xfu;
}

// Level-0 word (wx, y) as (any, all, chg), stored; the neutral value outside the level.
inline uint3 level0Word(global const uint* maskWords, global const uint* prevWords,
                        global uint* outWords, const QuadtreeBaseParams* p, uint wx, uint y) {
  if (wx >= p->pitch || y >= p->height) return (uint3)(0u, 0xffffffffu, 0u);
  const uint x0 = wx * 32u;
  const uint n = min(32u, p->width - x0);
  // The 32 bytes start anywhere in a word (odd widths); funnel-shift pairs of words into place.
  // Bytes past the row are masked off below; reads past the mask's last word return 0.
  const uint first = y * p->width + x0;
  const uint lastWord = (p->width * p->height - 1u) >> 2;
  const uint w0 = first >> 2;
  const uint shift = (first & 3u) * 8u;
  uint setBits = 0u;
  uint cur = maskWords[w0];
  for (uint k = 0u; k < 8u; ++k) {
    const uint next = w0 + k + 1u <= lastWord ? maskWords[w0 + k + 1u] : 0u;
    const uint w = shift == 0u ? cur : ((cur >> shift) | (next << (32u - shift)));
    setBits |= nonZeroBytes(w) << (4u * k);
    cur = next;
  }
  const uint valid = n == 32u ? 0xffffffffu : ((1u << n) - 1u);
  setBits &= valid;
  const uint word = y * p->pitch + wx;
  const uint3 r = (uint3)(setBits, setBits | ~valid,
                          p->hasPrevious != 0u ? (setBits ^ prevWords[word]) : valid);
  outWords[word] = r.x;
  outWords[p->plane + word] = r.y;
  outWords[2u * p->plane + word] = r.z;
  return r;
}

__attribute__((reqd_work_group_size(HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1)))
kernel void quadtree_base(global const uint* maskWords, global const uint* prevWords,
                          global uint* outWords, const QuadtreeBaseParams p) {
  const uint wx = get_global_id(0);
  const uint y = get_global_id(1);
  if (2u * wx >= p.pitch || 2u * y >= p.height) return;
  const uint3 a = level0Word(maskWords, prevWords, outWords, &p, 2u * wx, 2u * y);
  const uint3 b = level0Word(maskWords, prevWords, outWords, &p, 2u * wx + 1u, 2u * y);
  const uint3 c = level0Word(maskWords, prevWords, outWords, &p, 2u * wx, 2u * y + 1u);
  const uint3 d = level0Word(maskWords, prevWords, outWords, &p, 2u * wx + 1u, 2u * y + 1u);
  if (p.level1Pitch == 0u) return;
  const uint plane1 = p.level1Pitch * p.level1Height;
  const uint word = p.level1Offset + y * p.level1Pitch + wx;
  outWords[word] = parentWord(a.x, b.x, c.x, d.x, false);
  outWords[word + plane1] = parentWord(a.y, b.y, c.y, d.y, true);
  outWords[word + 2u * plane1] = parentWord(a.z, b.z, c.z, d.z, false);
}

inline uint srcWord(global const uint* pyr, const QuadtreeReduceParams* p, uint plane, uint wx,
                    uint y, uint neutral) {
  if (wx >= p->srcPitch || y >= p->srcHeight) return neutral;
  return pyr[p->srcOffset + plane * p->srcPlane + y * p->srcPitch + wx];
}

__attribute__((reqd_work_group_size(HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1)))
kernel void quadtree_reduce(global uint* pyr, const QuadtreeReduceParams p) {
  const uint wx = get_global_id(0);
  const uint y = get_global_id(1);
  if (wx >= p.dstPitch || y >= p.dstHeight) return;
  uint outv[3];
  for (uint plane = 0u; plane < 3u; ++plane) {
    const bool isAll = plane == 1u;
    const uint neutral = isAll ? 0xffffffffu : 0u;
    outv[plane] = parentWord(srcWord(pyr, &p, plane, 2u * wx, 2u * y, neutral),
                             srcWord(pyr, &p, plane, 2u * wx + 1u, 2u * y, neutral),
                             srcWord(pyr, &p, plane, 2u * wx, 2u * y + 1u, neutral),
                             srcWord(pyr, &p, plane, 2u * wx + 1u, 2u * y + 1u, neutral), isAll);
  }
  const uint word = p.dstOffset + y * p.dstPitch + wx;
  pyr[word] = outv[0];
  pyr[word + p.dstPlane] = outv[1];
  pyr[word + 2u * p.dstPlane] = outv[2];
}
