// The raster family in OpenCL C; see raster_params.h for the record layout and raster_ref.cpp
// for the reference this must match bit for bit.
#include "raster/raster_params.h"

inline bool covers(global const int* r, int x, int y) {
  if (x < r[9] || y < r[10] || x > r[11] || y > r[12]) return false;
  const int dx = x - r[9], dy = y - r[10];
  for (uint e = 0u; e < 3u; ++e)
    if (r[3u * e + 2u] + r[3u * e] * dx + r[3u * e + 1u] * dy < 0) return false;
  return true;
}

kernel void raster_triangles(global const int* records, global const uint* ranges,
                             global const uint* tris, global uint* maskWords,
                             global uint* depthOut, const RasterParams p) {
  const uint w = get_global_id(0);
  if (w >= p.maskWords) return;
  const uint pixels = p.width * p.height;
  uint word = 0u;
  // The usual case: the word's four pixels lie in one row and one tile, so the triangle list is
  // walked once and each edge function stepped across the four pixels.
  const uint b0 = 4u * w, x0 = b0 % p.width;
  if (b0 + 3u < pixels && x0 + 3u < p.width && x0 / HG_RASTER_TILE_W == (x0 + 3u) / HG_RASTER_TILE_W) {
    const uint y = b0 / p.width;
    const uint tile = (y / HG_RASTER_TILE_H) * p.tilesX + x0 / HG_RASTER_TILE_W;
    uint depth[4] = {0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu};
    const uint first = ranges[2u * tile], count = ranges[2u * tile + 1u];
    for (uint j = 0u; j < count; ++j) {
      global const int* r = records + tris[first + j] * HG_RASTER_RECORD_WORDS;
      if ((int)y < r[10] || (int)y > r[12]) continue;
      const int dx = (int)x0 - r[9], dy = (int)y - r[10];
      int e0 = r[2] + r[0] * dx + r[1] * dy;
      int e1 = r[5] + r[3] * dx + r[4] * dy;
      int e2 = r[8] + r[6] * dx + r[7] * dy;
      const uint d = (uint)r[HG_RASTER_DEPTH_WORD];
      for (uint k = 0u; k < 4u; ++k) {
        const int x = (int)(x0 + k);
        if (x >= r[9] && x <= r[11] && e0 >= 0 && e1 >= 0 && e2 >= 0) {
          word |= 0xffu << (8u * k);
          depth[k] = min(depth[k], d);
        }
        e0 += r[0];
        e1 += r[3];
        e2 += r[6];
      }
    }
    if (p.writeDepth != 0u)
      for (uint k = 0u; k < 4u; ++k) depthOut[b0 + k] = ((word >> (8u * k)) & 0xffu) != 0u ? depth[k] : 0u;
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
      global const int* r = records + tris[first + j] * HG_RASTER_RECORD_WORDS;
      if (!covers(r, (int)x, (int)y)) continue;
      covered = true;
      depth = min(depth, (uint)r[HG_RASTER_DEPTH_WORD]);
    }
    if (covered) word |= 0xffu << (8u * k);
    if (p.writeDepth != 0u) depthOut[b] = covered ? depth : 0u;
  }
  maskWords[w] = word;
}
