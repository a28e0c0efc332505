#pragma once
// Ray casting of the synthetic workcell with Embree, on tiles spread over all cores: per camera
// the RGB image a webcam would deliver (textures, a drifting point lamp with cast shadows,
// per-camera colour drift, sensor noise) and exact ground truth.
#include <cstdint>
#include <memory>
#include <vector>

#include "engine/camera.h"
#include "host/io/png.h"
#include "host/synth/scene.h"

namespace hg {

enum class SurfaceClass : uint8_t { Background = 0, Static = 1, Robot = 2, Person = 3 };

// Ground truth of one camera image. Masks are 0 / 255:
//  - person: the first surface on the pixel's centre ray is a person (what a perfect
//    segmentation of dynamic obstacles returns);
//  - robot:  the robot lies anywhere on the ray (what rendering the robot's CAD model gives:
//    the occlusion mask);
//  - statics: a static obstacle lies anywhere on the ray.
// "Anywhere" means inside the enclosure of floor, walls and surroundings: geometry a user puts
// behind a wall is not reported.
// depthMm is the first hit's distance along the camera's z axis in millimetres (0 = no hit,
// saturating at 65535).
struct CameraImage {
  RgbImage rgb;
  std::vector<uint8_t> person, robot, statics;
  std::vector<uint16_t> depthMm;
};

class WorkcellRenderer {
 public:
  // threads = 0: every core.
  explicit WorkcellRenderer(const Scene& scene, int threads = 0);
  ~WorkcellRenderer();
  WorkcellRenderer(const WorkcellRenderer&) = delete;
  WorkcellRenderer& operator=(const WorkcellRenderer&) = delete;

  // Poses the robot and the people for a frame of the sequence.
  void setFrame(uint32_t frame);
  uint32_t frame() const;
  // Poses the robot at q and the people at time t instead (the closed loop, where the robot goes
  // where the planners sent it); frame() is then UINT32_MAX.
  void setState(double time, const std::vector<double>& q);

  // Renders camera `index` of the scene's rig at the current frame.
  CameraImage render(uint32_t index) const;
  // Any camera (e.g. a hand-held depth sensor): depth only, first hit along the camera z axis.
  std::vector<uint16_t> renderDepth(const Camera& camera) const;

  // Rays cast since construction (primary, shadow and ground-truth rays), for throughput.
  uint64_t raysCast() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace hg
