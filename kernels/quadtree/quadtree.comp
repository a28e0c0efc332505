#version 450
// The quadtree family in GLSL; see quadtree_params.h for the layout and quadtree_ref.cpp for
// the reference these must match bit for bit.
#extension GL_GOOGLE_include_directive : require
#include "quadtree/quadtree_params.h"

layout(local_size_x = HG_QUADTREE_LOCAL_X, local_size_y = HG_QUADTREE_LOCAL_Y, local_size_z = 1) in;

// Gathers the even bits of x into the low 16 bits.
uint evenBits(uint x) {
  x &= 0x55555555u;
  x = (x | (x >> 1)) & 0x33333333u;
  x = (x | (x >> 2)) & 0x0f0f0f0fu;
  x = (x | (x >> 4)) & 0x00ff00ffu;
  x = (x | (x >> 8)) & 0x0000ffffu;
  return x;
}

// One parent word from its 2x2 child words: `all` (plane 1) combines with AND, `any` and `chg`
// with OR, vertically, then in horizontal pairs that land on even bits.
uint parentWord(uint r0lo, uint r0hi, uint r1lo, uint r1hi, bool isAll) {
  uint lo = isAll ? (r0lo & r1lo) : (r0lo | r1lo);
  uint hi = isAll ? (r0hi & r1hi) : (r0hi | r1hi);
  lo = isAll ? (lo & (lo >> 1)) : (lo | (lo >> 1));
  hi = isAll ? (hi & (hi >> 1)) : (hi | (hi >> 1));
  return evenBits(lo) | (evenBits(hi) << 16);
}

#if defined(KERNEL_BASE)
layout(std430, binding = 0) readonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 1) readonly buffer Prev { uint prevWords[]; };
layout(std430, binding = 2) writeonly buffer Out { uint outWords[]; };
layout(push_constant) uniform P { QuadtreeBaseParams p; };

// One bit per non-zero byte of w, in byte order: the high bit of each byte after adding 0x7f
// to its low seven bits, gathered to bits 21..24 by a carry-free multiply.
uint nonZeroBytes(uint w) {
  const uint t = ((((w & 0x7f7f7f7fu) + 0x7f7f7f7fu) | w) & 0x80808080u) >> 7;
  return ((t * 0x00204081u) >> 21) & 0xfu;
}

uint maskWord(uint i, uint lastWord) { return i <= lastWord ? maskWords[i] : 0u; }

// Level-0 word (wx, y) as (any, all, chg), stored; the neutral value outside the level.
uvec3 level0Word(uint wx, uint y) {
  if (wx >= p.pitch || y >= p.height) return uvec3(0u, 0xffffffffu, 0u);
  const uint x0 = wx * 32u;
  const uint n = min(32u, p.width - x0);
  // The 32 bytes start anywhere in a word (odd widths); funnel-shift pairs of words into place.
  // Bytes past the row are masked off below; reads past the mask's last word return 0.
  const uint first = y * p.width + x0;
  const uint lastWord = (p.width * p.height - 1u) >> 2;
  const uint w0 = first >> 2;
  const uint shift = (first & 3u) * 8u;
  uint setBits = 0u;
  uint cur = maskWord(w0, lastWord);
  for (uint k = 0u; k < 8u; ++k) {
    const uint next = maskWord(w0 + k + 1u, lastWord);
    const uint w = shift == 0u ? cur : ((cur >> shift) | (next << (32u - shift)));
    setBits |= nonZeroBytes(w) << (4u * k);
    cur = next;
  }
  const uint valid = n == 32u ? 0xffffffffu : ((1u << n) - 1u);
  setBits &= valid;
  const uint word = y * p.pitch + wx;
  const uvec3 r = uvec3(setBits, setBits | ~valid,
                        p.hasPrevious != 0u ? (setBits ^ prevWords[word]) : valid);
  outWords[word] = r.x;
  outWords[p.plane + word] = r.y;
  outWords[2u * p.plane + word] = r.z;
  return r;
}

void main() {
  const uint wx = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  if (2u * wx >= p.pitch || 2u * y >= p.height) return;
  const uvec3 a = level0Word(2u * wx, 2u * y);
  const uvec3 b = level0Word(2u * wx + 1u, 2u * y);
  const uvec3 c = level0Word(2u * wx, 2u * y + 1u);
  const uvec3 d = level0Word(2u * wx + 1u, 2u * y + 1u);
  if (p.level1Pitch == 0u) return;
  const uint plane1 = p.level1Pitch * p.level1Height;
  const uint word = p.level1Offset + y * p.level1Pitch + wx;
  outWords[word] = parentWord(a.x, b.x, c.x, d.x, false);
  outWords[word + plane1] = parentWord(a.y, b.y, c.y, d.y, true);
  outWords[word + 2u * plane1] = parentWord(a.z, b.z, c.z, d.z, false);
}

#elif defined(KERNEL_REDUCE)
layout(std430, binding = 0) buffer Pyramid { uint pyr[]; };
layout(push_constant) uniform P { QuadtreeReduceParams p; };

// Word (wx, y) of plane `plane` of the source level, or the neutral value outside it.
uint srcWord(uint plane, uint wx, uint y, uint neutral) {
  if (wx >= p.srcPitch || y >= p.srcHeight) return neutral;
  return pyr[p.srcOffset + plane * p.srcPlane + y * p.srcPitch + wx];
}

void main() {
  const uint wx = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  if (wx >= p.dstPitch || y >= p.dstHeight) return;
  uint outv[3];
  for (uint plane = 0u; plane < 3u; ++plane) {
    const bool isAll = plane == 1u;
    const uint neutral = isAll ? 0xffffffffu : 0u;
    outv[plane] = parentWord(srcWord(plane, 2u * wx, 2u * y, neutral),
                             srcWord(plane, 2u * wx + 1u, 2u * y, neutral),
                             srcWord(plane, 2u * wx, 2u * y + 1u, neutral),
                             srcWord(plane, 2u * wx + 1u, 2u * y + 1u, neutral), isAll);
  }
  const uint word = p.dstOffset + y * p.dstPitch + wx;
  pyr[word] = outv[0];
  pyr[word + p.dstPlane] = outv[1];
  pyr[word + 2u * p.dstPlane] = outv[2];
}
#endif
