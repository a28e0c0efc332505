// CPU reference of the raster family (the specification the GLSL and OpenCL versions match bit
// for bit), the CPU backend's tile-order path, and the family's registration.
#include <algorithm>
#include <cstring>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "raster/raster.cl.h"
#include "raster/raster_core.h"
#include "raster/raster_params.h"
#if HG_HAVE_SPIRV
#include "raster/raster_triangles.spv.h"
#endif

namespace hg {
namespace {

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
        const RsPixel c = rsPixel(records, ranges, tris, p, b % p.width, b / p.width);
        if (c.covered) word |= 0xffu << (8 * k);
        if (p.writeDepth) depth[b] = c.depth;
      }
      mask[w] = word;
    }
}

// The CPU backend's path: the same coverage, computed triangle by triangle over the tiles that
// list them (OR and min do not depend on the order), after clearing the call's whole range in
// bulk, so empty tiles cost nothing more. A call owns the mask words of its workgroup range and
// every pixel of them, whatever tiles they touch.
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
  std::memset(mask + bBegin, 0, 4 * (wEnd - wBegin));  // includes the zero tail past the image
  if (p.writeDepth) std::memset(depth + bBegin, 0, size_t(bEnd - bBegin) * 4);
  const int32_t yFirst = int32_t(bBegin / p.width), yLast = int32_t((bEnd - 1) / p.width);
  for (int32_t ty = yFirst / HG_RASTER_TILE_H; ty <= yLast / HG_RASTER_TILE_H; ++ty)
    for (uint32_t tx = 0; tx < p.tilesX; ++tx) {
      const uint32_t tile = uint32_t(ty) * p.tilesX + tx;
      const uint32_t count = ranges[2 * tile + 1];
      for (uint32_t j = 0; j < count; ++j) {
        const int32_t* r = records + size_t(tris[ranges[2 * tile] + j]) * HG_RASTER_RECORD_WORDS;
        const int32_t x0 = std::max<int32_t>(r[9], int32_t(tx * HG_RASTER_TILE_W));
        const int32_t x1 = std::min<int32_t>(r[11], int32_t(tx * HG_RASTER_TILE_W + HG_RASTER_TILE_W - 1));
        const int32_t y0 = std::max({r[10], ty * HG_RASTER_TILE_H, yFirst});
        const int32_t y1 = std::min({r[12], ty * HG_RASTER_TILE_H + HG_RASTER_TILE_H - 1, yLast});
        const uint32_t d = uint32_t(r[HG_RASTER_DEPTH_WORD]);
        for (int32_t y = y0; y <= y1; ++y) {
          // Only this call's pixels of the row.
          const int64_t rowStart = int64_t(y) * p.width;
          const int32_t xs = int32_t(std::max<int64_t>(x0, int64_t(bBegin) - rowStart));
          const int32_t xe = int32_t(std::min<int64_t>(x1, int64_t(bEnd) - 1 - rowStart));
          if (xs > xe) continue;
          // The covered pixels of the row form one span: solve each edge's linear inequality
          // e + ax * t >= 0 for the offset t from xs exactly, in integers.
          const int32_t dx = xs - r[9], dy = y - r[10];
          int64_t tMin = 0, tMax = xe - xs;
          for (int e = 0; e < 3 && tMin <= tMax; ++e) {
            const int64_t ax = r[3 * e], e0 = int64_t(r[3 * e + 2]) + ax * dx + int64_t(r[3 * e + 1]) * dy;
            if (ax == 0) {
              if (e0 < 0) tMax = -1;
            } else if (ax > 0) {
              if (e0 < 0) tMin = std::max(tMin, (-e0 + ax - 1) / ax);
            } else {
              tMax = e0 < 0 ? -1 : std::min(tMax, e0 / -ax);
            }
          }
          if (tMin > tMax) continue;
          const size_t i0 = size_t(rowStart + xs + tMin), n = size_t(tMax - tMin + 1);
          std::memset(mask + i0, 255, n);
          if (p.writeDepth)
            for (size_t i = i0; i < i0 + n; ++i) depth[i] = depth[i] == 0 ? d : std::min(depth[i], d);
        }
      }
    }
}

}  // namespace

namespace {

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

}  // namespace

HG_KERNEL_FAMILY(raster, registerRasterKernels);

}  // namespace hg
