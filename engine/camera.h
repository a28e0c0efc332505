#pragma once
// The calibrated pinhole camera with OpenCV's distortion model, shared by every stage that maps
// between the workcell and an image (rendering, occlusion, octree projection checks).
//
// Conventions are OpenCV's, so calibration files from cv::calibrateCamera mean the same here:
//  - R, t map world to camera: x_cam = R * x_world + t; the camera looks along +z, x right,
//    y down.
//  - Pixel coordinates (u, v) put the centre of pixel column i, row j at u = i, v = j.
//  - Distortion coefficients are (k1, k2, p1, p2, k3), applied to normalized coordinates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>

namespace hg {

// The largest image side every stage accepts: the raster kernels' 14-bit fixed-point range with
// the guard band of the largest dilation (2 + 64 pixels a side) still fits 8192.
inline constexpr uint32_t kMaxImageSide = 8192 - 2 * (2 + 64);

struct Camera {
  std::string name;
  uint32_t width = 0, height = 0;
  double fx = 1, fy = 1, cx = 0, cy = 0;
  std::array<double, 5> dist{};  // k1 k2 p1 p2 k3
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  // False for an intrinsics-only file (e.g. OpenCV's sample left_intrinsics.yml): R, t are the
  // identity and the camera sits at the world origin.
  bool hasExtrinsics = true;

  bool hasDistortion() const;
  Eigen::Matrix3d cameraMatrix() const;
  Eigen::Vector3d center() const { return -R.transpose() * t; }
  Eigen::Vector3d toCamera(const Eigen::Vector3d& world) const { return R * world + t; }

  // Normalized image coordinates (x/z, y/z) -> distorted normalized coordinates.
  Eigen::Vector2d distort(const Eigen::Vector2d& xn) const;
  // The inverse of distort, by fixed-point iteration as cv::undistortPoints does; exact to
  // ~1e-12 for the mild distortion of real lenses (|k1| < 0.5).
  Eigen::Vector2d undistort(const Eigen::Vector2d& xd) const;

  // World point -> pixel. False (and px untouched) when the point is not in front of the
  // camera (z <= 1e-9). Does not check the image bounds.
  bool project(const Eigen::Vector3d& world, Eigen::Vector2d& px) const;
  bool inImage(const Eigen::Vector2d& px) const {
    return px.x() > -0.5 && px.y() > -0.5 && px.x() < width - 0.5 && px.y() < height - 0.5;
  }
  // Unit direction in world coordinates of the ray through pixel position (u, v).
  Eigen::Vector3d rayDirection(double u, double v) const;

  // A camera at eye looking at target, image up roughly along worldUp, with the given horizontal
  // field of view, principal point at the image centre and square pixels.
  static Camera lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                       const Eigen::Vector3d& worldUp, uint32_t width, uint32_t height,
                       double horizontalFovDeg);
  // The same camera for an image scaled to width x height (intrinsics scaled, pose kept).
  Camera resized(uint32_t newWidth, uint32_t newHeight) const;
};

}  // namespace hg
