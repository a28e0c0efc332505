// The raster family's coverage test and invocation, written once in the common subset of C++,
// OpenCL C and GLSL (common/hg_port.h). The CPU reference covers one pixel at a time with
// rsPixel (the specification); the GPU kernels run rsTriangles, which steps the edge functions
// across a word's four pixels where they share a row and a tile, and must match it bit for bit.
#ifndef HG_RASTER_CORE_H
#define HG_RASTER_CORE_H
#include "common/hg_port.h"
#include "raster/raster_params.h"

HG_CORE_BEGIN

// Whether record `base`'s triangle covers pixel (x, y): inside its bounding box and on the inner
// side of all three edge functions (integer, exact on the snapped triangle).
HG_FN bool rsCovers(HG_PARAM(const hg_int* records) hg_uint base, hg_int x, hg_int y) {
  if (x < records[base + 9u] || y < records[base + 10u] || x > records[base + 11u] || y > records[base + 12u])
    return false;
  const hg_int dx = x - records[base + 9u], dy = y - records[base + 10u];
  for (hg_uint e = 0u; e < 3u; ++e)
    if (records[base + 3u * e + 2u] + records[base + 3u * e] * dx + records[base + 3u * e + 1u] * dy < 0) return false;
  return true;
}

HG_STRUCT(RsPixel) {
  hg_uint covered;
  hg_uint depth;  // the nearest covering triangle's, 0 when uncovered
};

// Pixel (x, y) against the triangles its tile lists.
HG_FN RsPixel rsPixel(HG_PARAM(const hg_int* records) HG_PARAM(const hg_uint* ranges) HG_PARAM(const hg_uint* tris)
                          RasterParams p, hg_uint x, hg_uint y) {
  const hg_uint tile = (y / HG_RASTER_TILE_H) * p.tilesX + x / HG_RASTER_TILE_W;
  RsPixel r;
  r.covered = 0u;
  r.depth = 0xffffffffu;
  const hg_uint first = ranges[2u * tile], count = ranges[2u * tile + 1u];
  for (hg_uint j = 0u; j < count; ++j) {
    const hg_uint base = tris[first + j] * HG_RASTER_RECORD_WORDS;
    if (!rsCovers(HG_ARG(records) base, HG_I(x), HG_I(y))) continue;
    r.covered = 1u;
    const hg_uint d = HG_U(records[base + HG_RASTER_DEPTH_WORD]);
    r.depth = d < r.depth ? d : r.depth;
  }
  if (r.covered == 0u) r.depth = 0u;
  return r;
}

#if !defined(HG_GLSL) || defined(KERNEL_TRIANGLES)
// Invocation w of raster.triangles: mask word w (four pixels in memory order, which may span two
// rows) and, with writeDepth, their depths.
HG_FN void rsTriangles(HG_PARAM(const hg_int* records) HG_PARAM(const hg_uint* ranges) HG_PARAM(const hg_uint* tris)
                           HG_PARAM(hg_uint* maskWords) HG_PARAM(hg_uint* depthOut) RasterParams p, hg_uint w) {
  if (w >= p.maskWords) return;
  const hg_uint pixels = p.width * p.height;
  hg_uint word = 0u;
  const hg_uint b0 = 4u * w, x0 = b0 % p.width;
  if (b0 + 3u < pixels && x0 + 3u < p.width && x0 / HG_RASTER_TILE_W == (x0 + 3u) / HG_RASTER_TILE_W) {
    // The usual case: the four pixels lie in one row and one tile, so the triangle list is
    // walked once and each edge function stepped across them.
    const hg_uint y = b0 / p.width;
    const hg_uint tile = (y / HG_RASTER_TILE_H) * p.tilesX + x0 / HG_RASTER_TILE_W;
    hg_uint depth[4];
    for (hg_uint k = 0u; k < 4u; ++k) depth[k] = 0xffffffffu;
    const hg_uint first = ranges[2u * tile], count = ranges[2u * tile + 1u];
    for (hg_uint j = 0u; j < count; ++j) {
      const hg_uint base = tris[first + j] * HG_RASTER_RECORD_WORDS;
      if (HG_I(y) < records[base + 10u] || HG_I(y) > records[base + 12u]) continue;
      const hg_int dx = HG_I(x0) - records[base + 9u], dy = HG_I(y) - records[base + 10u];
      hg_int e0 = records[base + 2u] + records[base + 0u] * dx + records[base + 1u] * dy;
      hg_int e1 = records[base + 5u] + records[base + 3u] * dx + records[base + 4u] * dy;
      hg_int e2 = records[base + 8u] + records[base + 6u] * dx + records[base + 7u] * dy;
      const hg_uint d = HG_U(records[base + HG_RASTER_DEPTH_WORD]);
      for (hg_uint k = 0u; k < 4u; ++k) {
        const hg_int x = HG_I(x0 + k);
        if (x >= records[base + 9u] && x <= records[base + 11u] && e0 >= 0 && e1 >= 0 && e2 >= 0) {
          word |= 0xffu << (8u * k);
          depth[k] = d < depth[k] ? d : depth[k];
        }
        e0 += records[base + 0u];
        e1 += records[base + 3u];
        e2 += records[base + 6u];
      }
    }
    if (p.writeDepth != 0u)
      for (hg_uint k = 0u; k < 4u; ++k) depthOut[b0 + k] = ((word >> (8u * k)) & 0xffu) != 0u ? depth[k] : 0u;
    maskWords[w] = word;
    return;
  }
  for (hg_uint k = 0u; k < 4u; ++k) {
    const hg_uint b = 4u * w + k;
    if (b >= pixels) break;
    const RsPixel c = rsPixel(HG_ARG(records) HG_ARG(ranges) HG_ARG(tris) p, b % p.width, b / p.width);
    if (c.covered != 0u) word |= 0xffu << (8u * k);
    if (p.writeDepth != 0u) depthOut[b] = c.depth;
  }
  maskWords[w] = word;
}
#endif

HG_CORE_END

#endif
