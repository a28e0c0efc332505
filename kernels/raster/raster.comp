#version 450
// The raster family in GLSL: buffer declarations around raster_core.h, which holds the coverage
// test and the invocation shared with the OpenCL version and the reference (raster_ref.cpp).
#extension GL_GOOGLE_include_directive : require
#include "raster/raster_params.h"

layout(local_size_x = HG_RASTER_LOCAL_X, local_size_y = 1, local_size_z = 1) in;

#if defined(KERNEL_TRIANGLES)
layout(std430, binding = 0) readonly buffer Records { int records[]; };
layout(std430, binding = 1) readonly buffer Ranges { uint ranges[]; };
layout(std430, binding = 2) readonly buffer Tris { uint tris[]; };
layout(std430, binding = 3) writeonly buffer Mask { uint maskWords[]; };
layout(std430, binding = 4) writeonly buffer Depth { uint depthOut[]; };
layout(push_constant) uniform P { RasterParams p; };
#include "raster/raster_core.h"
void main() { rsTriangles(p, gl_GlobalInvocationID.x); }
#endif
