#version 450
// The util family in GLSL; one entry per KERNEL_* define (see kernels/CMakeLists.txt).
#extension GL_GOOGLE_include_directive : require
#include "util/util_params.h"

layout(local_size_x = HG_UTIL_LOCAL_X, local_size_y = 1, local_size_z = 1) in;

#if defined(KERNEL_EMPTY)
void main() {}

#elif defined(KERNEL_IOTA)
layout(std430, binding = 0) writeonly buffer Out { uint outv[]; };
layout(push_constant) uniform P { UtilIotaParams p; };
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < p.count) outv[i] = i * p.scale + p.offset;
}

#elif defined(KERNEL_ADD)
layout(std430, binding = 0) readonly buffer Src { uint src[]; };
layout(std430, binding = 1) buffer Dst { uint dst[]; };
layout(push_constant) uniform P { UtilCountParams p; };
void main() {
  uint i = gl_GlobalInvocationID.x;
  if (i < p.count) dst[i] += src[i];
}

#elif defined(KERNEL_GROUPS_FOR)
layout(std430, binding = 0) readonly buffer Count { uint countv[]; };
layout(std430, binding = 1) writeonly buffer Args { uint args[]; };
layout(push_constant) uniform P { UtilCountParams p; };
void main() {
  if (gl_GlobalInvocationID.x != 0) return;
  uint n = countv[0];
  args[p.outWord + 0] = (n + p.perGroup - 1) / p.perGroup;
  args[p.outWord + 1] = 1;
  args[p.outWord + 2] = 1;
}
#endif
