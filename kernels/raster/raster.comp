#version 450
// The raster family in GLSL; see raster_params.h for the record layout and raster_ref.cpp for
// the reference this must match bit for bit.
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

bool covers(uint base, int x, int y) {
  if (x < records[base + 9u] || y < records[base + 10u] || x > records[base + 11u] ||
      y > records[base + 12u])
    return false;
  const int dx = x - records[base + 9u], dy = y - records[base + 10u];
  for (uint e = 0u; e < 3u; ++e)
    if (records[base + 3u * e + 2u] + records[base + 3u * e] * dx + records[base + 3u * e + 1u] * dy < 0)
      return false;
  return true;
}

void main() {
  const uint w = gl_GlobalInvocationID.x;
  if (w >= p.maskWords) return;
  const uint pixels = p.width * p.height;
  uint word = 0u;
  for (uint k = 0u; k < 4u; ++k) {
    const uint b = 4u * w + k;
    if (b >= pixels) break;
    const uint x = b % p.width, y = b / p.width;
    const uint tile = (y / HG_RASTER_TILE_H) * p.tilesX + x / HG_RASTER_TILE_W;
    bool covered = false;
    uint depth = 0xffffffffu;
    const uint first = ranges[2u * tile], count = ranges[2u * tile + 1u];
    for (uint j = 0u; j < count; ++j) {
      const uint base = tris[first + j] * HG_RASTER_RECORD_WORDS;
      if (!covers(base, int(x), int(y))) continue;
      covered = true;
      depth = min(depth, uint(records[base + HG_RASTER_DEPTH_WORD]));
    }
    if (covered) word |= 0xffu << (8u * k);
    if (p.writeDepth != 0u) depthOut[b] = covered ? depth : 0u;
  }
  maskWords[w] = word;
}
#endif
