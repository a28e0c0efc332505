#version 450
// The quadtree family in GLSL; see quadtree_params.h for the layout and quadtree_ref.cpp for
// the reference these must match bit for bit.
#extension GL_GOOGLE_include_directive : require
#include "quadtree/quadtree_params.h"

layout(local_size_x = HG_QUADTREE_LOCAL_X, local_size_y = HG_QUADTREE_LOCAL_Y, local_size_z = 1) in;

#if defined(KERNEL_BASE)
layout(std430, binding = 0) readonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 1) readonly buffer Prev { uint prevWords[]; };
layout(std430, binding = 2) writeonly buffer Out { uint outWords[]; };
layout(push_constant) uniform P { QuadtreeBaseParams p; };

void main() {
  const uint wx = gl_GlobalInvocationID.x;
  const uint y = gl_GlobalInvocationID.y;
  if (wx >= p.pitch || y >= p.height) return;
  const uint x0 = wx * 32u;
  const uint n = min(32u, p.width - x0);
  uint setBits = 0u;
  // The mask is bytes; the row start is rarely word aligned, so walk the covering words.
  const uint first = y * p.width + x0;
  uint i = 0u;
  while (i < n) {
    const uint idx = first + i;
    const uint w = maskWords[idx >> 2];
    const uint shift = idx & 3u;
    const uint take = min(4u - shift, n - i);
    for (uint k = 0u; k < take; ++k)
      if (((w >> ((shift + k) * 8u)) & 0xffu) != 0u) setBits |= 1u << (i + k);
    i += take;
  }
  const uint valid = n == 32u ? 0xffffffffu : ((1u << n) - 1u);
  const uint word = y * p.pitch + wx;
  outWords[word] = setBits;
  outWords[p.plane + word] = setBits | ~valid;
  outWords[2u * p.plane + word] = p.hasPrevious != 0u ? (setBits ^ prevWords[word]) : valid;
}

#elif defined(KERNEL_REDUCE)
layout(std430, binding = 0) buffer Pyramid { uint pyr[]; };
layout(push_constant) uniform P { QuadtreeReduceParams p; };

// Gathers the even bits of x into the low 16 bits.
uint evenBits(uint x) {
  x &= 0x55555555u;
  x = (x | (x >> 1)) & 0x33333333u;
  x = (x | (x >> 2)) & 0x0f0f0f0fu;
  x = (x | (x >> 4)) & 0x00ff00ffu;
  x = (x | (x >> 8)) & 0x0000ffffu;
  return x;
}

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
    const uint neutral = plane == 1u ? 0xffffffffu : 0u;
    uint half2[2];
    for (uint h = 0u; h < 2u; ++h) {
      const uint a = srcWord(plane, 2u * wx + h, 2u * y, neutral);
      const uint b = srcWord(plane, 2u * wx + h, 2u * y + 1u, neutral);
      uint v = plane == 1u ? (a & b) : (a | b);
      v = plane == 1u ? (v & (v >> 1)) : (v | (v >> 1));
      half2[h] = evenBits(v);
    }
    outv[plane] = half2[0] | (half2[1] << 16);
  }
  const uint word = p.dstOffset + y * p.dstPitch + wx;
  pyr[word] = outv[0];
  pyr[word + p.dstPlane] = outv[1];
  pyr[word + 2u * p.dstPlane] = outv[2];
}
#endif
