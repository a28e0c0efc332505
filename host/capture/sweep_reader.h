#pragma once
// Depth sweeps for the offline B-Rep capture (paper 000 §2.1): what a hand-held depth sensor
// recorded, frame by frame a depth image and the pose its tracker reported. Two sources:
//  - the synthetic sweep hullgraph synth --sweep writes (host/synth/README.md, "Depth sweep"),
//    and the older layout of only cameras/ and depth/;
//  - a TUM RGB-D sequence (https://cvg.cit.tum.de/data/datasets/rgbd-dataset/file_formats).
// Every problem with the input is an InputError naming the file (and line) at fault.
#include <Eigen/Geometry>

#include <optional>
#include <string>
#include <vector>

#include "engine/camera.h"

namespace hg {

struct DepthSweep {
  std::string dir;
  std::vector<Camera> cameras;  // the poses the capture uses (tracked), with intrinsics; one per frame
  std::vector<Camera> truth;    // true world poses where the sweep has them (synthetic), else empty
  std::vector<std::string> depthFiles;  // full paths
  double depthScale = 0.001;    // metres per depth unit (TUM: 1/5000)
  bool worldFrame = false;      // the cameras' poses are already in the world frame
  std::optional<Eigen::Isometry3d> trackerToWorld;  // when known (synthetic sweeps)
  size_t skipped = 0;           // frames listed but left out for want of a pose (TUM)
  size_t size() const { return depthFiles.size(); }
  // Frame i in metres along the camera's z axis, row-major, 0 = missing. Throws InputError naming
  // the file for a missing, unreadable, non-16-bit or wrong-sized image (against cameras[i]), and
  // std::out_of_range for i >= size().
  std::vector<float> depth(size_t i) const;
};

// A sweep folder: depth/NNNNNN.png (16-bit), cameras/NNNNNN.yml (OpenCV calibration with
// extrinsics), optional truth/NNNNNN.yml and sweep.json (depth_scale, frame, tracker_to_world;
// without it the poses are taken as world poses in millimetre depth). `dir` may also be a synth
// dataset folder holding sweep/. Frames are the depth images in name order; each needs its
// camera (and its truth, when truth/ exists), and sweep.json's frames, width and height must
// match what is there.
DepthSweep readSweepFolder(const std::string& dir);

// A TUM RGB-D sequence folder: depth/*.png (value / 5000 = metres, 0 = missing),
// groundtruth.txt ("timestamp tx ty tz qx qy qz qw": camera-to-world of the optical centre,
// optical frame x right, y down, z forward; '#' comments), and associations.txt ("t1 file1 t2
// file2", the depth image being the one under depth/, either order) or else depth.txt
// ("timestamp filename"). Each depth frame's pose interpolates the ground truth at its timestamp
// (linear translation, slerp rotation); a frame outside the ground truth's time range or more
// than kTumMaxPoseGap from its nearest sample is skipped and counted in `skipped`. Intrinsics:
// *intrinsics when given (its pose is ignored), else TUM's default 640x480, fx = fy = 525,
// cx = 319.5, cy = 239.5, no distortion. The poses are world poses; truth stays empty.
DepthSweep readTumSequence(const std::string& dir, const Camera* intrinsics = nullptr);
inline constexpr double kTumMaxPoseGap = 0.1;  // seconds
// TUM's default intrinsics as a camera at the world origin.
Camera tumDefaultIntrinsics();

}  // namespace hg
