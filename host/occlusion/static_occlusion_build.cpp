#include "host/occlusion/static_occlusion.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <thread>

#include "engine/error.h"
#include "host/common/embree_util.h"
#include "host/common/parallel_tiles.h"
#include "kernels/raster/raster.h"

// Building the static occlusion octree and checking it: Embree ray casting and conservative
// raster of the B-Reps. The tree as data (queries, files) is static_occlusion.cpp, which the
// server links without Embree.
namespace hg {

namespace {

constexpr float kNone = std::numeric_limits<float>::infinity();

// The static obstacles' faces in an Embree scene of their own.
struct ObstacleScene {
  TriangleMesh faces;
  RTCDevice device;
  RTCScene scene;
  explicit ObstacleScene(const std::vector<PolygonMesh>& obstacles) : device(newEmbreeDevice()) {
    for (const auto& o : obstacles) faces.append(o.triangulate(), Eigen::Isometry3d::Identity());
    scene = rtcNewScene(device);
    if (!faces.triangles.empty()) {
      RTCGeometry g = newTriangleGeometry(device, faces);
      rtcAttachGeometry(scene, g);
      rtcReleaseGeometry(g);
    }
    rtcCommitScene(scene);
  }
  ~ObstacleScene() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(device);
  }
  ObstacleScene(const ObstacleScene&) = delete;
  ObstacleScene& operator=(const ObstacleScene&) = delete;
};

// Min or max over image rectangles, exact, by descending a pyramid of 2x2 reductions and
// pruning whole blocks that cannot change the answer.
class DepthPyramid {
 public:
  DepthPyramid(std::vector<float> base, uint32_t w, uint32_t h, bool isMax) : isMax_(isMax) {
    widths_.push_back(w);
    heights_.push_back(h);
    levels_.push_back(std::move(base));
    while (widths_.back() > 1 || heights_.back() > 1) {
      const uint32_t pw = widths_.back(), ph = heights_.back();
      const uint32_t nw = (pw + 1) / 2, nh = (ph + 1) / 2;
      std::vector<float> next(size_t(nw) * nh);
      const auto& prev = levels_.back();
      for (uint32_t y = 0; y < nh; ++y)
        for (uint32_t x = 0; x < nw; ++x) {
          float v = prev[size_t(2 * y) * pw + 2 * x];
          for (uint32_t k = 1; k < 4; ++k) {
            const uint32_t sx = 2 * x + (k & 1), sy = 2 * y + (k >> 1);
            if (sx < pw && sy < ph) v = isMax_ ? std::max(v, prev[size_t(sy) * pw + sx]) : std::min(v, prev[size_t(sy) * pw + sx]);
          }
          next[size_t(y) * nw + x] = v;
        }
      widths_.push_back(nw);
      heights_.push_back(nh);
      levels_.push_back(std::move(next));
    }
  }

  // Min pyramid: is some pixel of the rectangle below `limit`? Max pyramid: is every pixel
  // below it? Rectangles are inclusive pixel ranges inside the image.
  bool query(uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, float limit) const {
    return visit(uint32_t(levels_.size() - 1), 0, 0, x0, y0, x1, y1, limit);
  }

 private:
  bool visit(uint32_t l, uint32_t nx, uint32_t ny, uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, float limit) const {
    const uint32_t s = 1u << l;
    const uint64_t bx0 = uint64_t(nx) * s, by0 = uint64_t(ny) * s, bx1 = bx0 + s - 1, by1 = by0 + s - 1;
    if (bx0 > x1 || by0 > y1 || bx1 < x0 || by1 < y0) return isMax_;  // outside: neutral
    const float v = levels_[l][size_t(ny) * widths_[l] + nx];
    if (isMax_ && v < limit) return true;    // the whole block is below the limit
    if (!isMax_ && v >= limit) return false;  // nothing in the block is below it
    if (bx0 >= x0 && by0 >= y0 && bx1 <= x1 && by1 <= y1) return !isMax_;
    for (uint32_t k = 0; k < 4; ++k) {
      const uint32_t cx = 2 * nx + (k & 1), cy = 2 * ny + (k >> 1);
      if (cx >= widths_[l - 1] || cy >= heights_[l - 1]) continue;
      const bool r = visit(l - 1, cx, cy, x0, y0, x1, y1, limit);
      if (isMax_ && !r) return false;
      if (!isMax_ && r) return true;
    }
    return isMax_;
  }

  bool isMax_;
  std::vector<std::vector<float>> levels_;
  std::vector<uint32_t> widths_, heights_;
};

struct CameraDepth {
  Camera camera;
  DepthPyramid nearest;  // min pyramid of the lowest possible obstacle depth per pixel
  DepthPyramid centre;   // max pyramid of the ray-cast obstacle depth (kNone where it misses)
};

// The nearest depth a face can have inside pixel (x, y): the face's plane at the pixel square's
// corners (depth along a ray is c / (n . d), monotone in the affine n . d over the square), or
// the near plane where the plane turns edge-on within the square.
float planeLowerBound(const Camera& cam, const Eigen::Vector3d& n, double c, uint32_t x, uint32_t y) {
  double best = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 4; ++k) {
    const double u = x + ((k & 1) ? 0.5 : -0.5), v = y + ((k & 2) ? 0.5 : -0.5);
    const double nd = n.dot(Eigen::Vector3d((u - cam.cx) / cam.fx, (v - cam.cy) / cam.fy, 1.0));
    const double z = nd * c > 0 ? c / nd : 0.0;
    best = std::min(best, z);
  }
  return float(std::max(best, 1e-3));
}

CameraDepth cameraDepth(const Camera& cam, RTCScene scene, const std::vector<PolygonMesh>& obstacles, int threads) {
  const uint32_t W = cam.width, H = cam.height;
  std::vector<float> hit(size_t(W) * H, kNone);
  const Eigen::Vector3f origin = cam.center().cast<float>();
  const Eigen::Vector3f zAxis = cam.R.row(2).transpose().cast<float>();
  parallelTiles(0, 0, W, H, 64, 16, threads, nullptr, [&](uint32_t x0, uint32_t y0, uint32_t x1, uint32_t y1, uint64_t&) {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = x0; x < x1; ++x) {
        const Eigen::Vector3f d = cam.rayDirection(x, y).cast<float>();
        RTCRayHit rh = makeRayHit(origin, d, 0.0f, kNone);
        rtcIntersect1(scene, &ctx, &rh);
        if (rh.hit.geomID != RTC_INVALID_GEOMETRY_ID) hit[size_t(y) * W + x] = rh.ray.tfar * d.dot(zAxis);
      }
  });
  // The lowest depth any face may have anywhere inside each pixel: every pixel a face touches
  // (conservative raster) bounded by that face's plane, so no sliver between pixel centres and
  // no slope within a pixel can hide space unnoticed.
  std::vector<float> nearest(size_t(W) * H, kNone);
  for (const auto& o : obstacles)
    for (const auto& f : o.faces) {
      if (f.size() < 3) continue;
      const Eigen::Vector3d p0 = cam.toCamera(o.vertices[f[0]]);
      Eigen::Vector3d n = Eigen::Vector3d::Zero();
      for (size_t k = 1; k + 1 < f.size(); ++k)  // Newell-style sum: robust for any planar polygon
        n += (cam.toCamera(o.vertices[f[k]]) - p0).cross(cam.toCamera(o.vertices[f[k + 1]]) - p0);
      if (n.squaredNorm() == 0) continue;
      n.normalize();
      const double c = n.dot(p0);
      std::vector<Eigen::Vector3f> verts;
      std::vector<std::array<uint32_t, 3>> tris;
      for (uint32_t v : f) verts.push_back(o.vertices[v].cast<float>());
      for (uint32_t k = 1; k + 1 < f.size(); ++k) tris.push_back({0, k, k + 1});
      const RasterSetup setup = setupRaster(cam, verts, tris, {RasterCoverage::Conservative, 0, 1e-3});
      for (uint32_t t = 0; t < setup.triangleCount(); ++t) {
        const int32_t* r = &setup.records[size_t(t) * HG_RASTER_RECORD_WORDS];
        for (int32_t y = r[10]; y <= r[12]; ++y)
          for (int32_t x = r[9]; x <= r[11]; ++x) {
            const int32_t dx = x - r[9], dy = y - r[10];
            bool in = true;
            for (int e = 0; e < 3 && in; ++e) in = r[3 * e + 2] + r[3 * e] * dx + r[3 * e + 1] * dy >= 0;
            if (!in) continue;
            float& v = nearest[size_t(y) * W + x];
            v = std::min(v, planeLowerBound(cam, n, c, uint32_t(x), uint32_t(y)));
          }
      }
    }
  return {cam, DepthPyramid(std::move(nearest), W, H, false), DepthPyramid(std::move(hit), W, H, true)};
}

// The camera's two bits for a box, and the size of its projection in pixels (infinite where the
// box crosses the camera's plane).
void classify(const CameraDepth& cd, const Box3& box, bool& partial, bool& full, double& extent) {
  const Camera& cam = cd.camera;
  double zMin = std::numeric_limits<double>::infinity(), zMax = -zMin;
  double u0 = zMin, v0 = zMin, u1 = -zMin, v1 = -zMin;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p((k & 1) ? box.hi.x() : box.lo.x(), (k & 2) ? box.hi.y() : box.lo.y(), (k & 4) ? box.hi.z() : box.lo.z());
    const Eigen::Vector3d c = cam.toCamera(p);
    zMin = std::min(zMin, c.z());
    zMax = std::max(zMax, c.z());
    if (c.z() > 1e-6) {
      u0 = std::min(u0, cam.fx * c.x() / c.z() + cam.cx); u1 = std::max(u1, cam.fx * c.x() / c.z() + cam.cx);
      v0 = std::min(v0, cam.fy * c.y() / c.z() + cam.cy); v1 = std::max(v1, cam.fy * c.y() / c.z() + cam.cy);
    }
  }
  partial = full = false;
  extent = std::numeric_limits<double>::infinity();
  if (zMax <= 1e-3) return;  // behind the camera: out of view
  if (zMin <= 1e-3) {
    // The box crosses the camera's plane: its visible part may project anywhere, so any
    // obstacle nearer than the box's far side counts.
    partial = cd.nearest.query(0, 0, cam.width - 1, cam.height - 1, float(zMax));
    return;
  }
  extent = std::max(u1 - u0, v1 - v0);
  // Pixels whose centres lie within a pixel of the projection (a box projects inside the
  // hull of its corners' projections).
  const double x0 = std::max(0.0, std::floor(u0) - 1), y0 = std::max(0.0, std::floor(v0) - 1);
  const double x1 = std::min(cam.width - 1.0, std::ceil(u1) + 1), y1 = std::min(cam.height - 1.0, std::ceil(v1) + 1);
  if (x0 > x1 || y0 > y1) return;  // out of view: no obstacle of this camera is in front
  partial = cd.nearest.query(uint32_t(x0), uint32_t(y0), uint32_t(x1), uint32_t(y1), float(zMax));
  // Full only where the whole projection lies inside the image and behind obstacles there.
  const bool inside = u0 >= -0.5 && v0 >= -0.5 && u1 <= cam.width - 0.5 && v1 <= cam.height - 0.5;
  full = partial && inside && cd.centre.query(uint32_t(x0), uint32_t(y0), uint32_t(x1), uint32_t(y1), float(zMin));
}

struct Builder {
  const std::vector<CameraDepth>& cams;
  uint32_t maxDepth;

  // The node's bits; `resolved` when every camera that is neither clear nor fully occluded
  // sees the node within a pixel, so splitting further could not tell its parts apart.
  StaticOcclusionNode node(const Box3& box, bool* resolved = nullptr) const {
    StaticOcclusionNode n;
    bool fine = true;
    for (uint32_t c = 0; c < cams.size(); ++c) {
      bool partial, full;
      double extent;
      classify(cams[c], box, partial, full, extent);
      if (partial) n.partial |= 1u << c;
      if (full) n.full |= 1u << c;
      if (partial && !full) fine &= extent <= 1.0;
    }
    if (resolved) *resolved = fine;
    return n;
  }
  // Subtree rooted at index 0 of `out`.
  void subtree(const Box3& box, uint32_t depth, std::vector<StaticOcclusionNode>& out) const {
    bool resolved;
    out.push_back(node(box, &resolved));
    grow(0, box, depth, resolved, out);
  }
  void grow(uint32_t index, const Box3& box, uint32_t depth, bool resolved, std::vector<StaticOcclusionNode>& out) const {
    const StaticOcclusionNode n = out[index];
    if ((n.partial & ~n.full) == 0 || depth == maxDepth || resolved) return;
    const uint32_t first = uint32_t(out.size());
    out[index].firstChild = first;
    bool childResolved[8];
    for (uint32_t k = 0; k < 8; ++k) out.push_back(node(octant(box, k), &childResolved[k]));
    for (uint32_t k = 0; k < 8; ++k) grow(first + k, octant(box, k), depth + 1, childResolved[k], out);
  }
};

}  // namespace

StaticOcclusion StaticOcclusion::build(const std::vector<Camera>& cameras, const std::vector<PolygonMesh>& obstacles,
                                       const Box3& cell, uint32_t maxDepth, int threads) {
  if (cameras.empty() || cameras.size() > kMaxCameras)
    throw InputError("static occlusion: 1 to " + std::to_string(kMaxCameras) + " cameras");
  if (maxDepth > 12) throw InputError("static occlusion: depth above 12");
  for (const auto& c : cameras)
    if (c.hasDistortion()) throw InputError("static occlusion: camera '" + c.name + "' has lens distortion; undistort first");
  threads = defaultThreads(threads);
  std::vector<CameraDepth> depth;
  {
    const ObstacleScene obs(obstacles);
    for (const auto& c : cameras) depth.push_back(cameraDepth(c, obs.scene, obstacles, threads));
  }

  StaticOcclusion so;
  so.cell_ = cell;
  so.maxDepth_ = maxDepth;
  so.cameraCount_ = uint32_t(cameras.size());
  so.sourceHash_ = hashSources(cameras, obstacles);
  const Builder b{depth, maxDepth};
  bool rootResolved;
  so.nodes_.push_back(b.node(cell, &rootResolved));
  const StaticOcclusionNode root = so.nodes_[0];
  if ((root.partial & ~root.full) == 0 || maxDepth == 0 || rootResolved) return so;
  // The eight subtrees in parallel, then spliced behind the root and its children.
  std::vector<std::vector<StaticOcclusionNode>> sub(8);
  std::atomic<uint32_t> next{0};
  auto work = [&] {
    for (uint32_t k; (k = next.fetch_add(1)) < 8;) b.subtree(octant(cell, k), 1, sub[k]);
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < std::min(threads, 8); ++i) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  so.nodes_[0].firstChild = 1;
  so.nodes_.resize(9);
  uint32_t base = 9;
  for (uint32_t k = 0; k < 8; ++k) {
    // Local index 0 goes to slot 1 + k, local i >= 1 to base + i - 1.
    auto map = [&](uint32_t i) { return i == 0 ? 1 + k : base + i - 1; };
    for (uint32_t i = 0; i < sub[k].size(); ++i) {
      StaticOcclusionNode n = sub[k][i];
      if (n.firstChild) n.firstChild = map(n.firstChild);
      if (i == 0) so.nodes_[1 + k] = n;
      else so.nodes_.push_back(n);
    }
    base += uint32_t(sub[k].size()) - 1;
  }
  return so;
}

StaticOcclusionCheck checkStaticOcclusion(const StaticOcclusion& so, const std::vector<Camera>& cameras,
                                          const std::vector<PolygonMesh>& obstacles, uint32_t samples, uint32_t seed) {
  if (cameras.size() != so.cameraCount()) throw InputError("static occlusion check: camera count differs from the octree's");
  const ObstacleScene obs(obstacles);
  StaticOcclusionCheck r;
  uint64_t state = 0x9e3779b97f4a7c15ull ^ seed;
  auto uniform = [&] {
    state = state * 6364136223846793005ull + 1442695040888963407ull;
    return double(state >> 11) / double(1ull << 53);
  };
  const Box3& cell = so.cell();
  for (uint32_t s = 0; s < samples; ++s) {
    const Eigen::Vector3d p = cell.lo + (cell.hi - cell.lo).cwiseProduct(Eigen::Vector3d(uniform(), uniform(), uniform()));
    const StaticOcclusionNode& leaf = so.leafAt(p);
    for (uint32_t c = 0; c < cameras.size(); ++c) {
      Eigen::Vector2d px;
      if (!cameras[c].project(p, px) || !cameras[c].inImage(px)) continue;
      ++r.checks;
      const Eigen::Vector3d o = cameras[c].center(), d = p - o;
      const double len = d.norm();
      const bool hidden = rayOccluded(obs.scene, o.cast<float>(), (d / len).cast<float>(), 0.0f, float(len * (1 - 1e-6)));
      const bool partial = (leaf.partial >> c) & 1, full = (leaf.full >> c) & 1;
      r.hidden += hidden;
      r.hiddenUnmarked += hidden && !partial;
      r.visiblePartial += !hidden && partial;
      r.visibleFull += !hidden && full;
      r.hiddenFull += hidden && full;
    }
  }
  return r;
}

}  // namespace hg
