// Parameter block and triangle records of the raster family, shared by the GLSL, OpenCL C and
// C++ implementations.
//
// The host sets triangles up (raster.h: projection, near and guard-band clipping, snapping to
// fixed point, binning into tiles); the kernel only evaluates integer edge functions, so every
// backend computes the same bits. One record of HG_RASTER_RECORD_WORDS int32 per triangle:
//   [0..8]   three edges (ax, by, e): edge i covers pixel (x, y) of the record's box when
//            e + ax * (x - x0) + by * (y - y0) >= 0. The coverage rule (pixel centre with the
//            top-left rule, or conservative overlap of the dilated pixel square) is baked into
//            e by the host; every partial sum stays within +-2^30.
//   [9..12]  x0, y0, x1, y1: the inclusive pixel box the triangle may cover, inside the image
//   [13]     depth: the nearest vertex depth in millimetres (>= 1), a lower bound of the
//            surface's depth over the triangle
// Tiles are HG_RASTER_TILE_W x HG_RASTER_TILE_H pixels; tileRanges holds (first, count) into
// tileTriangles per tile, row-major.
#ifndef HG_RASTER_PARAMS_H
#define HG_RASTER_PARAMS_H
#include "common/hg_shared.h"

#define HG_RASTER_LOCAL_X 64
#define HG_RASTER_TILE_W 32
#define HG_RASTER_TILE_H 8
#define HG_RASTER_RECORD_WORDS 16
#define HG_RASTER_DEPTH_WORD 13

// raster.triangles: buffers records (0), tileRanges (1), tileTriangles (2) -> mask (3, one byte
// per pixel, 255 covered / 0, rows of `width` bytes back to back) and depth (4, one uint per
// pixel, millimetres, 0 = not covered; written only when writeDepth is 1, since occlusion masks
// alone do not need it and it is four times the mask's bytes). One invocation per 32-bit word
// of the mask (four pixels); grid ceil(maskWords / HG_RASTER_LOCAL_X).
HG_STRUCT(RasterParams) {
  hg_uint width;
  hg_uint height;
  hg_uint tilesX;
  hg_uint maskWords;  // ceil(width * height / 4)
  hg_uint writeDepth;
  hg_uint pad0;
  hg_uint pad1;
  hg_uint pad2;
};

#endif
