// The raster family in OpenCL C: the entry point around raster_core.h, which holds the coverage
// test and the invocation shared with the GLSL version and the reference (raster_ref.cpp).
#include "raster/raster_core.h"

kernel void raster_triangles(global const int* records, global const uint* ranges, global const uint* tris,
                             global uint* maskWords, global uint* depthOut, const RasterParams p) {
  rsTriangles(records, ranges, tris, maskWords, depthOut, p, (uint)get_global_id(0));
}
