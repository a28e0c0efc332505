// Host side of the raster family: triangle setup (clipping, snapping, edge functions, tile
// binning), the reference pipeline, and the device runner.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/error.h"
#include "engine/kernel_registry.h"
#include "raster/raster.h"

namespace hg {
namespace {

using Poly2 = std::vector<Eigen::Vector2d>;

// Sutherland-Hodgman against one half-plane n . p <= d.
Poly2 clipHalfPlane(const Poly2& in, const Eigen::Vector2d& n, double d) {
  Poly2 out;
  for (size_t i = 0; i < in.size(); ++i) {
    const Eigen::Vector2d& a = in[i];
    const Eigen::Vector2d& b = in[(i + 1) % in.size()];
    const double da = n.dot(a) - d, db = n.dot(b) - d;
    if (da <= 0) out.push_back(a);
    // Interpolate from the inside end, so an edge two triangles share cuts at the same point
    // whichever way each walks it.
    if (da < 0 && db > 0) out.push_back(a + (b - a) * (da / (da - db)));
    if (da > 0 && db < 0) out.push_back(b + (a - b) * (db / (db - da)));
  }
  return out;
}

struct Setup {
  const RasterOptions& opt;
  RasterSetup& out;
  std::vector<std::vector<uint32_t>>& tiles;
  int64_t one, half;

  static int32_t fit(int64_t v) {
    // The subpixel precision is chosen so this never fires; it guards the kernels' int32 math.
    if (v > (int64_t(1) << 30) || v < -(int64_t(1) << 30)) throw DeviceError("raster: edge function out of range");
    return int32_t(v);
  }
  static int64_t floorDiv(int64_t a, int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
  static int64_t ceilDiv(int64_t a, int64_t b) { return -floorDiv(-a, b); }

  void emit(std::array<Eigen::Matrix<int64_t, 2, 1>, 3> v, uint32_t depthMm) {
    const int64_t area2 = (v[1].x() - v[0].x()) * (v[2].y() - v[0].y()) -
                          (v[1].y() - v[0].y()) * (v[2].x() - v[0].x());
    const bool conservative = opt.coverage == RasterCoverage::Conservative;
    if (area2 == 0 && !conservative) return;  // no pixel centre is strictly inside
    if (area2 < 0) std::swap(v[1], v[2]);      // interior on the non-negative side of each edge
    int64_t minX = v[0].x(), maxX = minX, minY = v[0].y(), maxY = minY;
    for (const auto& p : v) {
      minX = std::min(minX, p.x()); maxX = std::max(maxX, p.x());
      minY = std::min(minY, p.y()); maxY = std::max(maxY, p.y());
    }
    const int64_t k = opt.dilation;
    int64_t x0, x1, y0, y1;
    if (conservative) {  // pixel square [i - k, i + 1 + k] touches [min, max], grown by the snap error
      x0 = ceilDiv(minX - 1, one) - 1 - k; x1 = floorDiv(maxX + 1, one) + k;
      y0 = ceilDiv(minY - 1, one) - 1 - k; y1 = floorDiv(maxY + 1, one) + k;
    } else {             // pixel centre i + 1/2 inside [min, max]
      x0 = ceilDiv(minX - half, one); x1 = floorDiv(maxX - half, one);
      y0 = ceilDiv(minY - half, one); y1 = floorDiv(maxY - half, one);
    }
    x0 = std::max<int64_t>(x0, 0); y0 = std::max<int64_t>(y0, 0);
    x1 = std::min<int64_t>(x1, out.width - 1); y1 = std::min<int64_t>(y1, out.height - 1);
    if (x0 > x1 || y0 > y1) return;
    const uint32_t index = out.triangleCount();
    out.records.resize(out.records.size() + HG_RASTER_RECORD_WORDS, 0);
    int32_t* r = &out.records[size_t(index) * HG_RASTER_RECORD_WORDS];
    const int64_t px = x0 * one + half, py = y0 * one + half;
    for (int e = 0; e < 3; ++e) {
      const auto& a = v[e];
      const auto& b = v[(e + 1) % 3];
      const int64_t dx = b.x() - a.x(), dy = b.y() - a.y();
      int64_t ax = -dy * one, by = dx * one;
      int64_t eb = dx * (py - a.y()) - dy * (px - a.x());
      if (conservative) {
        eb += (1 + 2 * k) * (std::abs(ax) + std::abs(by)) / 2;  // exact: `one` is even
        // Snapping moved each vertex by up to half a subpixel on each axis, so the true triangle
        // lies within the snapped one grown by that square: test against the grown one.
        eb += (std::abs(dx) + std::abs(dy) + 1) / 2;
      } else {
        const bool topLeft = dy < 0 || (dy == 0 && dx > 0);
        if (!topLeft) eb -= 1;  // a centre on this edge belongs to the neighbour
      }
      r[3 * e] = fit(ax);
      r[3 * e + 1] = fit(by);
      r[3 * e + 2] = fit(eb);
    }
    r[9] = int32_t(x0); r[10] = int32_t(y0); r[11] = int32_t(x1); r[12] = int32_t(y1);
    r[HG_RASTER_DEPTH_WORD] = int32_t(depthMm);
    // Bin into the tiles where some pixel passes all three edge tests: each edge function is
    // linear, so its largest value over a block of pixels is at one of the block's corners.
    // Long thin triangles (cylinder sides) then land only in the tiles along them.
    for (int64_t ty = y0 / HG_RASTER_TILE_H; ty <= y1 / HG_RASTER_TILE_H; ++ty)
      for (int64_t tx = x0 / HG_RASTER_TILE_W; tx <= x1 / HG_RASTER_TILE_W; ++tx) {
        const int64_t bx0 = std::max(x0, tx * HG_RASTER_TILE_W) - x0, by0 = std::max(y0, ty * HG_RASTER_TILE_H) - y0;
        const int64_t bx1 = std::min(x1, tx * HG_RASTER_TILE_W + HG_RASTER_TILE_W - 1) - x0;
        const int64_t by1 = std::min(y1, ty * HG_RASTER_TILE_H + HG_RASTER_TILE_H - 1) - y0;
        bool reach = true;
        for (int e = 0; e < 3 && reach; ++e) {
          const int64_t ax = r[3 * e], by = r[3 * e + 1];
          reach = r[3 * e + 2] + ax * (ax > 0 ? bx1 : bx0) + by * (by > 0 ? by1 : by0) >= 0;
        }
        if (reach) tiles[size_t(ty) * out.tilesX + size_t(tx)].push_back(index);
      }
  }
};

}  // namespace

RasterSetup setupRaster(const Camera& cam, std::span<const Eigen::Vector3f> vertices,
                        std::span<const std::array<uint32_t, 3>> triangles, const RasterOptions& opt) {
  if (cam.hasDistortion())
    throw InputError("raster: camera '" + cam.name +
                     "' has lens distortion; rasterize undistorted images (edges are straight only in a pinhole camera)");
  if (cam.width == 0 || cam.height == 0) throw InputError("raster: empty image");
  if (opt.dilation > 64) throw InputError("raster: dilation above 64 pixels");
  if (!(opt.nearPlane > 0)) throw InputError("raster: the near plane must lie in front of the camera");
  RasterSetup out;
  out.width = cam.width;
  out.height = cam.height;
  out.tilesX = (cam.width + HG_RASTER_TILE_W - 1) / HG_RASTER_TILE_W;
  out.tilesY = (cam.height + HG_RASTER_TILE_H - 1) / HG_RASTER_TILE_H;
  // The guard band keeps clipping away from every pixel a dilated square can reach.
  const double guard = 2.0 + opt.dilation;
  const double extent = std::max(cam.width, cam.height) + 2 * guard;
  int s = 4;
  while (s >= 1 && extent * double(1 << s) > double(1 << 14)) --s;
  if (s < 1) throw InputError("raster: image too large (up to 8192 - 2 * (2 + dilation) pixels on a side)");
  out.subpixelBits = uint32_t(s);
  std::vector<std::vector<uint32_t>> tiles(size_t(out.tilesX) * out.tilesY);
  Setup st{opt, out, tiles, int64_t(1) << s, int64_t(1) << (s - 1)};

  const double scale = double(1 << s);
  for (const auto& t : triangles) {
    std::array<Eigen::Vector3d, 3> c;
    for (int k = 0; k < 3; ++k) {
      if (t[k] >= vertices.size()) throw InputError("raster: triangle vertex index out of range");
      c[k] = cam.toCamera(vertices[t[k]].cast<double>());
    }
    // Near plane, in camera space.
    std::vector<Eigen::Vector3d> poly;
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d &a = c[k], &b = c[(k + 1) % 3];
      const double da = a.z() - opt.nearPlane, db = b.z() - opt.nearPlane;
      if (da >= 0) poly.push_back(a);
      if (da > 0 && db < 0) poly.push_back(a + (b - a) * (da / (da - db)));  // from the kept end
      if (da < 0 && db > 0) poly.push_back(b + (a - b) * (db / (db - da)));
    }
    if (poly.size() < 3) continue;
    double zMin = std::numeric_limits<double>::infinity();
    Poly2 screen;
    for (const auto& p : poly) {
      zMin = std::min(zMin, p.z());
      // Screen coordinates put pixel i's square at [i, i + 1]: OpenCV's centre is at i.
      screen.emplace_back(cam.fx * p.x() / p.z() + cam.cx + 0.5, cam.fy * p.y() / p.z() + cam.cy + 0.5);
    }
    screen = clipHalfPlane(screen, {-1, 0}, guard);
    screen = clipHalfPlane(screen, {1, 0}, cam.width + guard);
    screen = clipHalfPlane(screen, {0, -1}, guard);
    screen = clipHalfPlane(screen, {0, 1}, cam.height + guard);
    if (screen.size() < 3) continue;
    const uint32_t depthMm = uint32_t(std::clamp(std::floor(zMin * 1000.0), 1.0, 2147483647.0));
    std::vector<Eigen::Matrix<int64_t, 2, 1>> snapped;
    for (const auto& p : screen) snapped.emplace_back(std::llround(p.x() * scale), std::llround(p.y() * scale));
    for (size_t k = 1; k + 1 < snapped.size(); ++k) st.emit({snapped[0], snapped[k], snapped[k + 1]}, depthMm);
  }
  out.tileRanges.resize(tiles.size() * 2);
  for (size_t i = 0; i < tiles.size(); ++i) {
    out.tileRanges[2 * i] = uint32_t(out.tileTriangles.size());
    out.tileRanges[2 * i + 1] = uint32_t(tiles[i].size());
    out.tileTriangles.insert(out.tileTriangles.end(), tiles[i].begin(), tiles[i].end());
  }
  return out;
}

void rasterReference(const RasterSetup& s, std::vector<uint8_t>& mask, std::vector<uint32_t>& depth) {
  const KernelDesc& k = KernelRegistry::global().get("raster.triangles");
  std::vector<uint32_t> words(s.maskWords());
  depth.assign(size_t(s.width) * s.height, 0);
  const RasterParams p = s.params();
  const CpuBufferView views[] = {
      {const_cast<int32_t*>(s.records.data()), s.records.size() * 4},
      {const_cast<uint32_t*>(s.tileRanges.data()), s.tileRanges.size() * 4},
      {const_cast<uint32_t*>(s.tileTriangles.data()), s.tileTriangles.size() * 4},
      {words.data(), words.size() * 4},
      {depth.data(), depth.size() * 4}};
  runReference(k, {groupsFor(p.maskWords, HG_RASTER_LOCAL_X), 1, 1}, views, &p);
  mask.resize(size_t(s.width) * s.height);
  std::memcpy(mask.data(), words.data(), mask.size());
}

bool RasterCapacity::fits(const RasterSetup& s) {
  if (s.records.size() <= recordWords && s.tileTriangles.size() <= tileWords) return true;
  recordWords = std::max(s.records.size(), 2 * recordWords);
  tileWords = std::max(s.tileTriangles.size(), 2 * tileWords);
  return false;
}

RasterResources addRasterPasses(FrameGraph& g, const std::string& prefix, uint32_t width, uint32_t height,
                                size_t recordWords, size_t tileWords, bool writeDepth,
                                std::function<const RasterSetup&()> current) {
  const uint32_t tilesX = (width + HG_RASTER_TILE_W - 1) / HG_RASTER_TILE_W;
  const uint32_t tilesY = (height + HG_RASTER_TILE_H - 1) / HG_RASTER_TILE_H;
  const size_t pixels = size_t(width) * height;
  ResourceHandle records = g.createTransient(prefix + " records", recordWords * 4);
  ResourceHandle ranges = g.createTransient(prefix + " tile ranges", size_t(tilesX) * tilesY * 8);
  ResourceHandle tris = g.createTransient(prefix + " tile triangles", tileWords * 4);
  RasterResources out{g.createTransient(prefix + " mask", (pixels + 3) / 4 * 4),
                      g.createTransient(prefix + " depth", writeDepth ? pixels * 4 : 4)};
  g.addPass(
      prefix + ".upload",
      [&](PassBuilder& b) {
        records = b.write(records, AccessTransferWrite);
        ranges = b.write(ranges, AccessTransferWrite);
        tris = b.write(tris, AccessTransferWrite);
      },
      [=](PassContext& ctx) {
        const RasterSetup& s = current();
        if (s.width != width || s.height != height) throw InputError("raster: setup size differs from the graph's");
        if (s.records.size() > recordWords || s.tileTriangles.size() > tileWords)
          throw InputError("raster: setup exceeds the graph's buffers");
        if (!s.records.empty()) ctx.upload(records, s.records.data(), s.records.size() * 4);
        ctx.upload(ranges, s.tileRanges.data(), s.tileRanges.size() * 4);
        if (!s.tileTriangles.empty()) ctx.upload(tris, s.tileTriangles.data(), s.tileTriangles.size() * 4);
      });
  g.addPass(
      prefix + ".raster",
      [&](PassBuilder& b) {
        b.read(records);
        b.read(ranges);
        b.read(tris);
        out.mask = b.write(out.mask);
        out.depth = b.write(out.depth);
        b.kernel("raster.triangles");
      },
      [=, mask = out.mask, depth = out.depth](PassContext& ctx) {
        const RasterParams p = current().params(writeDepth);
        ctx.dispatch("raster.triangles", {groupsFor(p.maskWords, HG_RASTER_LOCAL_X), 1, 1},
                     {records, ranges, tris, mask, depth}, p);
      });
  return out;
}

Rasterizer::Rasterizer(Device& device, uint32_t width, uint32_t height)
    : device_(device), width_(width), height_(height) {}

Rasterizer::~Rasterizer() = default;

void Rasterizer::rebuild() {
  // Built aside and swapped in only once compiled: a failure leaves no half graph behind.
  graph_.reset();
  auto graph = std::make_unique<FrameGraph>(device_);
  FrameGraph& g = *graph;
  const size_t pixels = size_t(width_) * height_;
  const bool writeDepth = depth_ != nullptr;
  const RasterResources r = addRasterPasses(g, "raster", width_, height_, capacity_.recordWords, capacity_.tileWords,
                                            writeDepth, [this]() -> const RasterSetup& { return *setup_; });
  g.addPass(
      "download mask",
      [&](PassBuilder& b) {
        b.read(r.mask, AccessTransferRead);
        if (writeDepth) b.read(r.depth, AccessTransferRead);
        b.sideEffect();
      },
      [this, r, pixels, writeDepth](PassContext& ctx) {
        ctx.download(r.mask, mask_, pixels);
        if (writeDepth) ctx.download(r.depth, depth_, pixels * 4);
      });
  g.compile();
  graph_ = std::move(graph);
}

void Rasterizer::run(const RasterSetup& setup, uint8_t* mask, uint32_t* depth) {
  if (setup.width != width_ || setup.height != height_)
    throw InputError("raster: set up for " + std::to_string(setup.width) + "x" + std::to_string(setup.height) +
                     ", rasterizer is " + std::to_string(width_) + "x" + std::to_string(height_));
  const bool depthChanged = (depth != nullptr) != (depth_ != nullptr);
  setup_ = &setup;
  mask_ = mask;
  depth_ = depth;
  if (!capacity_.fits(setup) || !graph_ || depthChanged) rebuild();
  graph_->execute();
}

}  // namespace hg
