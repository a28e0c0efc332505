// CPU reference of the raster family (the specification the GLSL and OpenCL versions match bit
// for bit), the CPU backend's tile-order path, and the family's registration.
#include <algorithm>
#include <cstring>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "raster/raster.cl.h"
#include "raster/raster_params.h"
#if HG_HAVE_SPIRV
#include "raster/raster_triangles.spv.h"
#endif

namespace hg {
namespace {

struct Coverage {
  bool covered;
  uint32_t depth;
};

// Whether the record's triangle covers pixel (x, y), exactly as the GPU kernels evaluate it.
bool covers(const int32_t* r, int32_t x, int32_t y) {
  if (x < r[9] || y < r[10] || x > r[11] || y > r[12]) return false;
  const int32_t dx = x - r[9], dy = y - r[10];
  for (int e = 0; e < 3; ++e)
    if (r[3 * e + 2] + r[3 * e] * dx + r[3 * e + 1] * dy < 0) return false;
  return true;
}

Coverage pixel(const RasterParams& p, const int32_t* records, const uint32_t* ranges,
               const uint32_t* tris, uint32_t x, uint32_t y) {
  const uint32_t tile = (y / HG_RASTER_TILE_H) * p.tilesX + x / HG_RASTER_TILE_W;
  Coverage c{false, 0xffffffffu};
  for (uint32_t j = 0; j < ranges[2 * tile + 1]; ++j) {
    const int32_t* r = records + size_t(tris[ranges[2 * tile] + j]) * HG_RASTER_RECORD_WORDS;
    if (!covers(r, int32_t(x), int32_t(y))) continue;
    c.covered = true;
    c.depth = std::min(c.depth, uint32_t(r[HG_RASTER_DEPTH_WORD]));
  }
  if (!c.covered) c.depth = 0;
  return c;
}

// One invocation per mask word: four pixels in memory order, which may span two rows.
void trianglesRef(const CpuKernelArgs& a) {
  const auto& p = a.param<RasterParams>();
  const int32_t* records = a.buffers[0].as<const int32_t>();
  const uint32_t* ranges = a.buffers[1].as<const uint32_t>();
  const uint32_t* tris = a.buffers[2].as<const uint32_t>();
  uint32_t* mask = a.buffers[3].as<uint32_t>();
  uint32_t* depth = a.buffers[4].as<uint32_t>();
  const uint32_t pixels = p.width * p.height;
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g)
    for (uint32_t l = 0; l < a.localSize[0]; ++l) {
      const uint32_t w = a.groupId(g)[0] * a.localSize[0] + l;
      if (w >= p.maskWords) continue;
      uint32_t word = 0;
      for (uint32_t k = 0; k < 4; ++k) {
        const uint32_t b = 4 * w + k;
        if (b >= pixels) break;
        const Coverage c = pixel(p, records, ranges, tris, b % p.width, b / p.width);
        if (c.covered) word |= 0xffu << (8 * k);
        depth[b] = c.depth;
      }
      mask[w] = word;
    }
}

// The CPU backend's path: the same coverage per pixel, visited tile by tile so an empty tile
// costs two memsets. The mask words of a range are written only by this call, whatever tiles
// they touch: the range is cut on word boundaries and every pixel of those words is produced.
void trianglesFast(const CpuKernelArgs& a) {
  const auto& p = a.param<RasterParams>();
  const int32_t* records = a.buffers[0].as<const int32_t>();
  const uint32_t* ranges = a.buffers[1].as<const uint32_t>();
  const uint32_t* tris = a.buffers[2].as<const uint32_t>();
  uint8_t* mask = static_cast<uint8_t*>(a.buffers[3].data);
  uint32_t* depth = a.buffers[4].as<uint32_t>();
  const uint32_t pixels = p.width * p.height;
  const uint32_t wBegin = a.groupId(a.groupBegin)[0] * a.localSize[0];
  const uint32_t wEnd = std::min(p.maskWords, a.groupId(a.groupEnd - 1)[0] * a.localSize[0] + a.localSize[0]);
  if (wBegin >= wEnd) return;
  const uint32_t bBegin = 4 * wBegin, bEnd = std::min(pixels, 4 * wEnd);
  // Bytes past the image in the last word are zero, as the reference leaves them.
  if (4 * wEnd > pixels) std::memset(mask + pixels, 0, 4 * wEnd - pixels);
  const uint32_t yBegin = bBegin / p.width, yEnd = (bEnd - 1) / p.width;
  for (uint32_t y = yBegin; y <= yEnd; ++y) {
    const uint32_t rowStart = y * p.width;
    const uint32_t x0 = y == yBegin ? bBegin - rowStart : 0;
    const uint32_t x1 = y == yEnd ? bEnd - rowStart : p.width;  // exclusive
    for (uint32_t tx = x0 / HG_RASTER_TILE_W; tx * HG_RASTER_TILE_W < x1; ++tx) {
      const uint32_t sx = std::max(x0, tx * HG_RASTER_TILE_W);
      const uint32_t ex = std::min(x1, (tx + 1) * HG_RASTER_TILE_W);
      const uint32_t tile = (y / HG_RASTER_TILE_H) * p.tilesX + tx;
      const uint32_t count = ranges[2 * tile + 1];
      if (count == 0) {
        std::memset(mask + rowStart + sx, 0, ex - sx);
        std::memset(depth + rowStart + sx, 0, (ex - sx) * 4);
        continue;
      }
      for (uint32_t x = sx; x < ex; ++x) {
        const Coverage c = pixel(p, records, ranges, tris, x, y);
        mask[rowStart + x] = c.covered ? 255 : 0;
        depth[rowStart + x] = c.depth;
      }
    }
  }
}

}  // namespace

void registerRasterKernels(KernelRegistry& r) {
  KernelDesc d;
  d.name = "raster.triangles";
  d.bufferCount = 5;
  d.paramBytes = sizeof(RasterParams);
  d.localSize = {HG_RASTER_LOCAL_X, 1, 1};
  d.cpuReference = trianglesRef;
  d.cpuFast = trianglesFast;
  d.openclSource = hg_cl_raster;
  d.openclEntry = "raster_triangles";
#if HG_HAVE_SPIRV
  d.spirv = hg_spv_raster_triangles;
#endif
  r.add(std::move(d));
}

}  // namespace hg
