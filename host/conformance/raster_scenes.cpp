#include "host/conformance/raster_scenes.h"

#include <random>

#include "host/robot/robot.h"

namespace hg {

const char* rasterScenePatternName(RasterScenePattern p) {
  switch (p) {
    case RasterScenePattern::Random: return "random";
    case RasterScenePattern::Robot: return "robot";
    case RasterScenePattern::PixelGrid: return "pixel-grid";
    case RasterScenePattern::FullScreen: return "full-screen";
    case RasterScenePattern::Empty: return "empty";
  }
  return "?";
}

Eigen::Vector3f pointAtPixel(const Camera& c, double u, double v, double z) {
  const Eigen::Vector3d pc((u - c.cx) * z / c.fx, (v - c.cy) * z / c.fy, z);
  return (c.R.transpose() * (pc - c.t)).cast<float>();
}

RasterScene makeRasterScene(RasterScenePattern pattern, uint32_t w, uint32_t h, uint32_t seed) {
  RasterScene s;
  s.camera = Camera::lookAt({0, 0, 0}, {0, 0, 1}, {0, -1, 0}, w, h, 70);
  s.camera.name = "conformance";
  std::mt19937 rng(seed * 2654435761u + w * 7 + h);
  std::uniform_real_distribution<double> U(0, 1);
  auto tri = [&](const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c) {
    const uint32_t i = uint32_t(s.vertices.size());
    s.vertices.insert(s.vertices.end(), {a, b, c});
    s.triangles.push_back({i, i + 1, i + 2});
  };
  switch (pattern) {
    case RasterScenePattern::Random:
      // Sizes from sub-pixel slivers to several times the image, some crossing the near plane
      // or lying behind the camera, some degenerate.
      for (int k = 0; k < 300; ++k) {
        const double size = std::pow(10.0, -2.5 + 3.5 * U(rng));
        const double z = -0.5 + 6 * U(rng);
        const Eigen::Vector3f c = pointAtPixel(s.camera, (1.4 * U(rng) - 0.2) * w, (1.4 * U(rng) - 0.2) * h, std::max(z, 0.05));
        Eigen::Vector3f v[3];
        for (auto& p : v)
          p = c + float(size) * Eigen::Vector3f(float(U(rng) - 0.5), float(U(rng) - 0.5), float(U(rng) - 0.5));
        if (k % 50 == 7) v[2] = v[1];  // degenerate
        tri(v[0], v[1], v[2]);
      }
      break;
    case RasterScenePattern::Robot: {
      const RobotModel arm = defaultArm();
      const TriangleMesh m = arm.worldMesh({0.4, 0.7, 1.1, -0.3, 0.8, 0.5});
      s.camera = Camera::lookAt({2.2, -1.6, 1.8}, {0.2, 0.0, 0.9}, {0, 0, 1}, w, h, 60);
      s.camera.name = "conformance-robot";
      s.vertices = m.vertices;
      s.triangles = m.triangles;
      break;
    }
    case RasterScenePattern::PixelGrid: {
      // A mesh of quads whose corners sit on pixel centres and on pixel corners in turn: every
      // edge case of the tie rule, and shared edges that must not double-cover or leave gaps.
      const double step = std::max(1.0, std::min(w, h) / 6.0);
      const int nx = int(w / step) + 2, ny = int(h / step) + 2;
      auto at = [&](int i, int j) {
        const double off = ((i + j) & 1) ? 0.5 : 0.0;  // centre (integer) or corner (half)
        return pointAtPixel(s.camera, i * step - 1 + off, j * step - 1 + off, 1.0 + 0.01 * i);
      };
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          tri(at(i, j), at(i + 1, j), at(i + 1, j + 1));
          tri(at(i, j), at(i + 1, j + 1), at(i, j + 1));
        }
      break;
    }
    case RasterScenePattern::FullScreen:
      tri(pointAtPixel(s.camera, -5, -5, 2), pointAtPixel(s.camera, 3.0 * w, -5, 2), pointAtPixel(s.camera, -5, 3.0 * h, 2));
      tri(pointAtPixel(s.camera, 3.0 * w, -5, 2), pointAtPixel(s.camera, 3.0 * w, 3.0 * h, 2), pointAtPixel(s.camera, -5, 3.0 * h, 2));
      break;
    case RasterScenePattern::Empty:
      break;
  }
  return s;
}

}  // namespace hg
