// The raster family's coverage rules against independent geometry, and its robot masks against
// the synthetic workcell's ray-cast ground truth.
#include <gtest/gtest.h>

#include <random>

#include "engine/error.h"
#include "host/conformance/raster_scenes.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "kernels/raster/raster.h"

namespace hg {
namespace {

struct Raster {
  std::vector<uint8_t> mask;
  std::vector<uint32_t> depth;
};

Raster rasterize(const RasterScene& s, const RasterOptions& opt) {
  Raster r;
  rasterReference(setupRaster(s.camera, s.vertices, s.triangles, opt), r.mask, r.depth);
  return r;
}

// One screen-space triangle (pixel coordinates, OpenCV convention) at depth 1.
RasterScene screenTriangle(uint32_t w, uint32_t h, const Eigen::Vector2d (&p)[3]) {
  RasterScene s = makeRasterScene(RasterScenePattern::Empty, w, h, 0);
  for (const auto& q : p) s.vertices.push_back(pointAtPixel(s.camera, q.x(), q.y(), 1.0));
  s.triangles.push_back({0, 1, 2});
  return s;
}

double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Signed distance of q from the triangle's boundary, positive inside (for a triangle of
// either orientation).
double insideDistance(const Eigen::Vector2d (&p)[3], const Eigen::Vector2d& q) {
  const double area = cross(p[1] - p[0], p[2] - p[0]);
  double d = 1e9;
  for (int e = 0; e < 3; ++e) {
    const Eigen::Vector2d a = p[e], b = p[(e + 1) % 3];
    const double s = cross(b - a, q - a) / (b - a).norm();
    d = std::min(d, area > 0 ? s : -s);
  }
  return d;
}

std::vector<std::array<Eigen::Vector2d, 3>> randomScreenTriangles(uint32_t w, uint32_t h, int n) {
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> U(-0.3, 1.3);
  std::vector<std::array<Eigen::Vector2d, 3>> out;
  for (int k = 0; k < n; ++k) {
    const double scale = k % 3 == 0 ? 0.08 : 0.5;
    const Eigen::Vector2d c(U(rng) * w, U(rng) * h);
    std::array<Eigen::Vector2d, 3> t;
    for (auto& p : t) p = c + scale * Eigen::Vector2d((U(rng) - 0.5) * w, (U(rng) - 0.5) * h);
    out.push_back(t);
  }
  return out;
}

TEST(Raster, PixelCentreRuleAgreesWithGeometry) {
  const uint32_t w = 61, h = 47;
  for (const auto& t : randomScreenTriangles(w, h, 60)) {
    const Eigen::Vector2d p[3] = {t[0], t[1], t[2]};
    const Raster r = rasterize(screenTriangle(w, h, p), {RasterCoverage::PixelCentre, 0, 0.01});
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x) {
        const double d = insideDistance(p, Eigen::Vector2d(x, y));
        if (std::abs(d) < 0.2) continue;  // within snapping distance of an edge: either is right
        ASSERT_EQ(r.mask[y * w + x] != 0, d > 0) << "pixel " << x << "," << y;
        if (d > 0) {
          EXPECT_EQ(r.depth[y * w + x], 1000u);
        }
      }
  }
}

TEST(Raster, ConservativeRuleCoversEveryTouchedPixelAndLittleElse) {
  const uint32_t w = 61, h = 47;
  for (const auto& t : randomScreenTriangles(w, h, 60)) {
    const Eigen::Vector2d p[3] = {t[0], t[1], t[2]};
    const Raster r = rasterize(screenTriangle(w, h, p), {RasterCoverage::Conservative, 0, 0.01});
    // Every pixel holding a point of the triangle is covered (dense samples inside it, not
    // within snapping distance of the pixel's border) ...
    for (double a = 0; a <= 1; a += 1.0 / 128)
      for (double b = 0; a + b <= 1; b += 1.0 / 128) {
        const Eigen::Vector2d q = p[0] + a * (p[1] - p[0]) + b * (p[2] - p[0]);
        const long x = std::lround(q.x()), y = std::lround(q.y());
        if (x < 0 || y < 0 || x >= long(w) || y >= long(h)) continue;
        if (std::abs(q.x() - x) > 0.45 || std::abs(q.y() - y) > 0.45) continue;
        ASSERT_EQ(r.mask[size_t(y) * w + x], 255) << "sample " << q.transpose();
      }
    // ... and a covered pixel's square lies within snapping distance of the triangle.
    for (uint32_t y = 0; y < h; ++y)
      for (uint32_t x = 0; x < w; ++x)
        if (r.mask[y * w + x]) {
          EXPECT_GT(insideDistance(p, Eigen::Vector2d(x, y)), -(0.7072 + 0.1)) << x << "," << y;
        }
  }
}

TEST(Raster, DilationIsTheChebyshevGrowthOfConservativeCoverage) {
  const RasterScene s = makeRasterScene(RasterScenePattern::Random, 97, 61, 3);
  const Raster r0 = rasterize(s, {RasterCoverage::Conservative, 0, 0.01});
  const Raster r2 = rasterize(s, {RasterCoverage::Conservative, 2, 0.01});
  const int w = 97, h = 61;
  uint64_t covered = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      bool grown = false;
      for (int dy = -2; dy <= 2 && !grown; ++dy)
        for (int dx = -2; dx <= 2 && !grown; ++dx) {
          const int xx = x + dx, yy = y + dy;
          // Beyond the image edge the k = 0 raster is unknown; compare inside only.
          if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
          grown = r0.mask[yy * w + xx] != 0;
        }
      const bool nearEdge = x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
      if (!nearEdge) {
        ASSERT_EQ(r2.mask[y * w + x] != 0, grown) << x << "," << y;
      }
      if (grown) {
        ASSERT_EQ(r2.mask[y * w + x], 255) << x << "," << y;
      }
      covered += grown;
    }
  EXPECT_GT(covered, 100u);
}

TEST(Raster, SharedEdgesCoverEachPixelCentreOnce) {
  const RasterScene s = makeRasterScene(RasterScenePattern::PixelGrid, 64, 48, 1);
  std::vector<int> count(64 * 48, 0);
  for (const auto& t : s.triangles) {
    RasterScene one = s;
    one.triangles = {t};
    const Raster r = rasterize(one, {RasterCoverage::PixelCentre, 0, 0.01});
    for (size_t i = 0; i < count.size(); ++i) count[i] += r.mask[i] != 0;
  }
  // The grid covers the whole image: every pixel exactly once, even those whose centres lie on
  // a vertex or an edge shared by up to six triangles.
  for (size_t i = 0; i < count.size(); ++i) ASSERT_EQ(count[i], 1) << "pixel " << i % 64 << "," << i / 64;
}

TEST(Raster, DepthIsTheNearestCoveringTriangle) {
  RasterScene s = makeRasterScene(RasterScenePattern::Empty, 40, 30, 0);
  for (double z : {3.0, 1.5, 2.0}) {
    const uint32_t i = uint32_t(s.vertices.size());
    s.vertices.push_back(pointAtPixel(s.camera, -10, -10, z));
    s.vertices.push_back(pointAtPixel(s.camera, 100, -10, z));
    s.vertices.push_back(pointAtPixel(s.camera, -10, 100, z));
    s.triangles.push_back({i, i + 1, i + 2});
  }
  const Raster r = rasterize(s, {RasterCoverage::PixelCentre, 0, 0.01});
  for (uint32_t d : r.depth) ASSERT_EQ(d, 1500u);
}

TEST(Raster, ClipsAtTheNearPlane) {
  RasterScene s = makeRasterScene(RasterScenePattern::Empty, 40, 30, 0);
  // One triangle entirely behind the camera, one crossing the camera plane.
  s.vertices = {{-1, -1, -2}, {1, -1, -2}, {0, 1, -2}, {-1, -1, -1}, {1, -1, -1}, {0, 0.1f, 3}};
  s.triangles = {{0, 1, 2}, {3, 4, 5}};
  const RasterSetup setup = setupRaster(s.camera, s.vertices, s.triangles, {});
  std::vector<uint8_t> mask;
  std::vector<uint32_t> depth;
  rasterReference(setup, mask, depth);
  uint64_t covered = 0;
  for (size_t i = 0; i < mask.size(); ++i) {
    covered += mask[i] != 0;
    if (mask[i]) {
      EXPECT_NEAR(depth[i], 10.0, 1.0);  // the clipped triangle's nearest point: the near plane
    }
  }
  EXPECT_GT(covered, 0u);
}

TEST(Raster, RejectsWhatItCannotRasterize) {
  RasterScene s = makeRasterScene(RasterScenePattern::Robot, 64, 48, 0);
  Camera distorted = s.camera;
  distorted.dist[0] = -0.2;
  EXPECT_THROW(setupRaster(distorted, s.vertices, s.triangles, {}), InputError);
  std::vector<std::array<uint32_t, 3>> bad = {{0, 1, 1u << 30}};
  EXPECT_THROW(setupRaster(s.camera, s.vertices, bad, {}), InputError);
  EXPECT_THROW(setupRaster(s.camera.resized(9000, 100), s.vertices, s.triangles, {}), InputError);
}

// The robot masks of the default workcell against its ray-cast ground truth: conservative
// coverage misses no robot pixel; pixel-centre coverage matches it but for edge pixels.
TEST(Raster, RobotMasksAgainstTheRenderersGroundTruth) {
  Scene scene = defaultScene();
  scene.setImageSize(240, 135);
  WorkcellRenderer renderer(scene, 2);
  for (uint32_t frame : {0u, 24u, 56u}) {
    renderer.setFrame(frame);
    const TriangleMesh arm = scene.robot.worldMesh(scene.jointsAt(frame));
    for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
      const CameraImage gt = renderer.render(c);
      std::vector<uint8_t> cons, centre;
      std::vector<uint32_t> depth;
      rasterReference(setupRaster(scene.cameras[c], arm.vertices, arm.triangles, {}), cons, depth);
      rasterReference(setupRaster(scene.cameras[c], arm.vertices, arm.triangles, {RasterCoverage::PixelCentre, 0, 0.01}),
                      centre, depth);
      uint64_t truth = 0, missed = 0, inter = 0, uni = 0;
      for (size_t i = 0; i < gt.robot.size(); ++i) {
        const bool t = gt.robot[i] != 0;
        truth += t;
        missed += t && !cons[i];
        inter += t && centre[i];
        uni += t || centre[i];
      }
      ASSERT_GT(truth, 0u);
      EXPECT_EQ(missed, 0u) << "camera " << c << " frame " << frame;
      EXPECT_GT(double(inter) / uni, 0.97) << "camera " << c << " frame " << frame;
    }
  }
}

}  // namespace
}  // namespace hg
