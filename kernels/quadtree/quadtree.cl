// The quadtree family in OpenCL C; see quadtree_params.h for the layout and quadtree_ref.cpp
// for the reference these must match bit for bit.
#include "quadtree/quadtree_params.h"

// One bit per non-zero byte of w, in byte order: the high bit of each byte after adding 0x7f
// to its low seven bits, gathered to bits 21..24 by a carry-free multiply.
inline uint nonZeroBytes(uint w) {
  const uint t = ((((w & 0x7f7f7f7fu) + 0x7f7f7f7fu) | w) & 0x80808080u) >> 7;
  return ((t * 0x00204081u) >> 21) & 0xfu;
}

__attribute__((reqd_work_group_size(HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1)))
kernel void quadtree_base(global const uint* maskWords, global const uint* prevWords,
                          global uint* outWords, const QuadtreeBaseParams p) {
  const uint wx = get_global_id(0);
  const uint y = get_global_id(1);
  if (wx >= p.pitch || y >= p.height) return;
  const uint x0 = wx * 32u;
  const uint n = min(32u, p.width - x0);
  // The 32 bytes start anywhere in a word (odd widths); funnel-shift pairs of words into place.
  // Bytes past the row are masked off below; reads past the mask's last word return 0.
  const uint first = y * p.width + x0;
  const uint lastWord = (p.width * p.height - 1u) >> 2;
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
  const uint word = y * p.pitch + wx;
  outWords[word] = setBits;
  outWords[p.plane + word] = setBits | ~valid;
  outWords[2u * p.plane + word] = p.hasPrevious != 0u ? (setBits ^ prevWords[word]) : valid;
}

// Gathers the even bits of x into the low 16 bits.
inline uint evenBits(uint x) {
  x &= 0x55555555u;
  x = (x | (x >> 1)) & 0x33333333u;
  x = (x | (x >> 2)) & 0x0f0f0f0fu;
  x = (x | (x >> 4)) & 0x00ff00ffu;
  x = (x | (x >> 8)) & 0x0000ffffu;
  return x;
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
    const uint neutral = plane == 1u ? 0xffffffffu : 0u;
    uint halves[2];
    for (uint h = 0u; h < 2u; ++h) {
      const uint a = srcWord(pyr, &p, plane, 2u * wx + h, 2u * y, neutral);
      const uint b = srcWord(pyr, &p, plane, 2u * wx + h, 2u * y + 1u, neutral);
      uint v = plane == 1u ? (a & b) : (a | b);
      v = plane == 1u ? (v & (v >> 1)) : (v | (v >> 1));
      halves[h] = evenBits(v);
    }
    outv[plane] = halves[0] | (halves[1] << 16);
  }
  const uint word = p.dstOffset + y * p.dstPitch + wx;
  pyr[word] = outv[0];
  pyr[word + p.dstPlane] = outv[1];
  pyr[word + 2u * p.dstPlane] = outv[2];
}
