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

// The usual case: the word's four pixels lie in one row and one tile, so the triangle list is
// walked once and each edge function stepped across the four pixels.
bool fourInOneTile(uint w, uint pixels) {
  const uint b0 = 4u * w, x0 = b0 % p.width;
  return b0 + 3u < pixels && x0 + 3u < p.width && x0 / HG_RASTER_TILE_W == (x0 + 3u) / HG_RASTER_TILE_W;
}

void main() {
  const uint w = gl_GlobalInvocationID.x;
  if (w >= p.maskWords) return;
  const uint pixels = p.width * p.height;
  uint word = 0u;
  if (fourInOneTile(w, pixels)) {
    const uint b0 = 4u * w, x0 = b0 % p.width, y = b0 / p.width;
    const uint tile = (y / HG_RASTER_TILE_H) * p.tilesX + x0 / HG_RASTER_TILE_W;
    uvec4 depth = uvec4(0xffffffffu);
    const uint first = ranges[2u * tile], count = ranges[2u * tile + 1u];
    for (uint j = 0u; j < count; ++j) {
      const uint base = tris[first + j] * HG_RASTER_RECORD_WORDS;
      if (int(y) < records[base + 10u] || int(y) > records[base + 12u]) continue;
      const int dx = int(x0) - records[base + 9u], dy = int(y) - records[base + 10u];
      int e0 = records[base + 2u] + records[base + 0u] * dx + records[base + 1u] * dy;
      int e1 = records[base + 5u] + records[base + 3u] * dx + records[base + 4u] * dy;
      int e2 = records[base + 8u] + records[base + 6u] * dx + records[base + 7u] * dy;
      const uint d = uint(records[base + HG_RASTER_DEPTH_WORD]);
      for (uint k = 0u; k < 4u; ++k) {
        const int x = int(x0 + k);
        if (x >= records[base + 9u] && x <= records[base + 11u] && e0 >= 0 && e1 >= 0 && e2 >= 0) {
          word |= 0xffu << (8u * k);
          depth[k] = min(depth[k], d);
        }
        e0 += records[base + 0u];
        e1 += records[base + 3u];
        e2 += records[base + 6u];
      }
    }
    if (p.writeDepth != 0u)
      for (uint k = 0u; k < 4u; ++k) depthOut[b0 + k] = (word >> (8u * k) & 0xffu) != 0u ? depth[k] : 0u;
    maskWords[w] = word;
    return;
  }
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
