#include "host/occlusion/embree_occlusion.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

#include "engine/error.h"
#include "host/common/embree_util.h"
#include "host/common/parallel_tiles.h"

namespace hg {

EmbreeOcclusion::EmbreeOcclusion(const RobotModel& robot, bool includeBase, int threads)
    : robot_(robot), includeBase_(includeBase), threads_(defaultThreads(threads)) {
  const std::vector<double> home(robot.dof(), 0.0);
  const TriangleMesh m = robot.worldMesh(home, includeBase);
  if (m.vertices.empty()) throw InputError(robot.name + ": the robot has no link geometry");
  vertexCount_ = m.vertices.size();
  device_ = newEmbreeDevice();
  scene_ = rtcNewScene(device_);
  geometry_ = newTriangleGeometry(device_, m);
  rtcAttachGeometry(scene_, geometry_);
  try {
    setPose(home);
  } catch (...) {
    rtcReleaseGeometry(geometry_);
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
    throw;
  }
}

EmbreeOcclusion::~EmbreeOcclusion() {
  if (geometry_) rtcReleaseGeometry(geometry_);
  if (scene_) rtcReleaseScene(scene_);
  if (device_) rtcReleaseDevice(device_);
}

void EmbreeOcclusion::setPose(const std::vector<double>& q) {
  const TriangleMesh m = robot_.worldMesh(q, includeBase_);
  if (m.vertices.size() != vertexCount_) throw DeviceError("robot mesh changed topology");
  updateTriangleVertices(geometry_, m);
  rtcCommitScene(scene_);
  lo_ = hi_ = m.vertices.front();
  for (const auto& v : m.vertices) {
    lo_ = lo_.cwiseMin(v);
    hi_ = hi_.cwiseMax(v);
  }
}

void EmbreeOcclusion::render(const Camera& cam, std::vector<uint8_t>& mask) const {
  mask.assign(size_t(cam.width) * cam.height, 0);
  // The pixels the bounding box can reach; all of them when a corner lies behind the camera.
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  bool behind = false;
  for (int k = 0; k < 8; ++k) {
    const Eigen::Vector3d p((k & 1) ? hi_.x() : lo_.x(), (k & 2) ? hi_.y() : lo_.y(), (k & 4) ? hi_.z() : lo_.z());
    Eigen::Vector2d px;
    if (cam.toCamera(p).z() < 1e-3 || !cam.project(p, px)) {
      behind = true;
      break;
    }
    x0 = std::min(x0, px.x()); x1 = std::max(x1, px.x());
    y0 = std::min(y0, px.y()); y1 = std::max(y1, px.y());
  }
  uint32_t rx0 = 0, ry0 = 0, rx1 = cam.width, ry1 = cam.height;
  if (!behind && !cam.hasDistortion()) {
    auto clampTo = [](double v, uint32_t n) { return uint32_t(std::clamp(v, 0.0, double(n))); };
    rx0 = clampTo(std::floor(x0), cam.width); rx1 = clampTo(std::ceil(x1) + 1, cam.width);
    ry0 = clampTo(std::floor(y0), cam.height); ry1 = clampTo(std::ceil(y1) + 1, cam.height);
  }
  const Eigen::Vector3f centre = cam.center().cast<float>();
  parallelTiles(rx0, ry0, rx1, ry1, 64, 16, threads_, &rays_,
                [&](uint32_t tx0, uint32_t ty0, uint32_t tx1, uint32_t ty1, uint64_t& n) {
                  for (uint32_t y = ty0; y < ty1; ++y)
                    for (uint32_t x = tx0; x < tx1; ++x) {
                      ++n;
                      if (rayOccluded(scene_, centre, cam.rayDirection(x, y).cast<float>(), 0.0f,
                                      std::numeric_limits<float>::infinity()))
                        mask[size_t(y) * cam.width + x] = 255;
                    }
                });
}

}  // namespace hg
