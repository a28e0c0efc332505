#version 450
// The quadtree family in GLSL: buffer declarations around quadtree_core.h, which holds the
// per-word logic shared with the OpenCL version and the reference (quadtree_ref.cpp).
#extension GL_GOOGLE_include_directive : require
#include "quadtree/quadtree_params.h"

layout(local_size_x = HG_QUADTREE_LOCAL_X, local_size_y = HG_QUADTREE_LOCAL_Y, local_size_z = 1) in;

#if defined(KERNEL_BASE)
layout(std430, binding = 0) readonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 1) readonly buffer Prev { uint prevWords[]; };
layout(std430, binding = 2) writeonly buffer Out { uint outWords[]; };
layout(push_constant) uniform P { QuadtreeBaseParams p; };
#include "quadtree/quadtree_core.h"
void main() { qtBase(p, gl_GlobalInvocationID.x, gl_GlobalInvocationID.y); }

#elif defined(KERNEL_REDUCE)
layout(std430, binding = 0) buffer Pyramid { uint pyr[]; };
layout(push_constant) uniform P { QuadtreeReduceParams p; };
#include "quadtree/quadtree_core.h"
void main() { qtReduce(p, gl_GlobalInvocationID.x, gl_GlobalInvocationID.y); }
#endif
