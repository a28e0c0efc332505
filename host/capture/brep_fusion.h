#pragma once
// Fusion of per-frame planar segments into the global B-Rep (paper 000 §2.1, after Sand &
// Henrich 2016), frame by frame as the sweep arrives:
//   - correspondence: a segment, moved into the world by its frame's pose, matches a global
//     face when the normals agree, its centroid lies near the face's plane and its polygon
//     overlaps or nearly touches the face's (within a gap);
//   - registration: the tracked pose drifts (a phone's visual-inertial tracking: about 1 cm and
//     0.5 degrees per metre), so each frame's pose is first corrected by a damped least-squares
//     fit of its segments' points to the matched faces' planes (6 DoF, linear in the small
//     motion); the correction carries over to the next frame, which is how drift is followed;
//   - merge: matched segments add their weighted point moments to the face (one least-squares
//     plane over every frame's points) and their polygons to the face's by a polygon union
//     (Boost.Geometry's overlay, a sweep over the edges' intersections); a segment matching two
//     faces joins them;
//   - certainty: points weigh 1 / sigma(z)^2, a segment that disagrees with its face's plane is
//     down-weighted (one reweighting step), and faces seen in fewer than minFrames frames are
//     left out of the model;
//   - joint refinement: refine() re-registers every frame against the whole model and re-fits
//     every plane from all frames' points, a few rounds (block coordinate descent on poses and
//     planes).
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "engine/camera.h"
#include "host/capture/captured_brep.h"
#include "host/capture/plane_extraction.h"
#include "host/capture/plane_geometry.h"

namespace hg {

struct FusionOptions {
  double matchAngleDeg = 10;
  double matchDistance = 0.02;    // metres, segment centroid to the face's plane (or 3 sigma(z))
  double matchGap = 0.10;         // metres, between the polygons in the plane
  bool registerFrames = true;
  int registrationIterations = 3;
  uint32_t minRegistrationPixels = 400;  // segments registration uses (640 x 480: 0.13 % of a frame)
  double maxStep = 0.03;          // metres per frame and iteration: a larger fit is a wrong match
  double maxStepDeg = 1.5;
  uint32_t minFrames = 3;
  double minArea = 0.005;         // m^2 per output face
  double simplify = 0.004;        // metres, output polygon tolerance
  double noiseAt1m = 0.0015, noiseFloor = 0.001;  // the sensor's sigma(z), for the weights
  double sigma(double z) const { return noiseAt1m * z * z + noiseFloor; }
};

struct FusionStats {
  uint32_t frames = 0, segments = 0, matched = 0, created = 0, joined = 0;
  double meanCorrection = 0, maxCorrection = 0;  // metres between tracked and registered camera centres
};

class BrepFusion {
 public:
  explicit BrepFusion(const FusionOptions& o = {});
  ~BrepFusion();
  BrepFusion(BrepFusion&&) noexcept;
  BrepFusion& operator=(BrepFusion&&) noexcept;

  // One frame's segments (camera frame) seen from `tracked` (the tracker's world->camera pose).
  void addFrame(const Camera& tracked, const FramePlanes& planes);
  // Joint refinement of every frame's pose and every face's plane.
  void refine(int rounds);
  // The faces seen in at least minFrames frames, one simple polygon per connected part.
  CapturedBrep model() const;

  size_t frames() const;
  size_t liveFaces() const;
  // Camera-to-world pose of frame f after registration.
  Eigen::Isometry3d pose(size_t f) const;
  const FusionStats& stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The camera-to-world transform of a camera (its R, t map world to camera).
Eigen::Isometry3d cameraToWorld(const Camera& c);

}  // namespace hg
