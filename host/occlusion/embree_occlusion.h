#pragma once
// Robot occlusion masks by ray casting with Embree: the CPU path of paper 000 §2.2.1's
// occlusion masks, for hosts without a GPU, and the independent cross-check of the raster
// family. A pixel is covered when its centre ray hits the robot (the same rule as the raster
// family's PixelCentre coverage, up to ties on edges and vertex snapping).
#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <vector>

#include "engine/camera.h"
#include "host/robot/robot.h"

namespace hg {

class EmbreeOcclusion {
 public:
  EmbreeOcclusion(const RobotModel& robot, bool includeBase = true, int threads = 0);
  ~EmbreeOcclusion();
  EmbreeOcclusion(const EmbreeOcclusion&) = delete;
  EmbreeOcclusion& operator=(const EmbreeOcclusion&) = delete;

  void setPose(const std::vector<double>& q);
  // width * height bytes, 255 where the robot is on the pixel's centre ray. Only the pixels
  // inside the projection of the posed arm's bounding box are traced.
  void render(const Camera& camera, std::vector<uint8_t>& mask) const;
  uint64_t raysCast() const { return rays_.load(); }

 private:
  const RobotModel& robot_;
  bool includeBase_;
  int threads_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
  RTCGeometry geometry_ = nullptr;
  size_t vertexCount_ = 0;
  Eigen::Vector3f lo_, hi_;  // world bounding box of the posed arm
  mutable std::atomic<uint64_t> rays_{0};
};

}  // namespace hg
