#include "engine/camera.h"

#include <cmath>

#include "engine/error.h"

namespace hg {

bool Camera::hasDistortion() const {
  for (double d : dist)
    if (d != 0) return true;
  return false;
}

Eigen::Matrix3d Camera::cameraMatrix() const {
  Eigen::Matrix3d K;
  K << fx, 0, cx, 0, fy, cy, 0, 0, 1;
  return K;
}

Eigen::Vector2d Camera::distort(const Eigen::Vector2d& xn) const {
  const double x = xn.x(), y = xn.y();
  const double r2 = x * x + y * y;
  const double radial = 1 + r2 * (dist[0] + r2 * (dist[1] + r2 * dist[4]));
  const double p1 = dist[2], p2 = dist[3];
  return {x * radial + 2 * p1 * x * y + p2 * (r2 + 2 * x * x),
          y * radial + p1 * (r2 + 2 * y * y) + 2 * p2 * x * y};
}

Eigen::Vector2d Camera::undistort(const Eigen::Vector2d& xd) const {
  if (!hasDistortion()) return xd;
  Eigen::Vector2d x = xd;
  for (int it = 0; it < 50; ++it) {
    const Eigen::Vector2d err = distort(x) - xd;
    x -= err;
    if (err.squaredNorm() < 1e-26) break;
  }
  return x;
}

bool Camera::project(const Eigen::Vector3d& world, Eigen::Vector2d& px) const {
  const Eigen::Vector3d c = toCamera(world);
  if (c.z() <= 1e-9) return false;
  Eigen::Vector2d xn(c.x() / c.z(), c.y() / c.z());
  if (hasDistortion()) xn = distort(xn);
  px = {fx * xn.x() + cx, fy * xn.y() + cy};
  return true;
}

Eigen::Vector3d Camera::rayDirection(double u, double v) const {
  Eigen::Vector2d xd((u - cx) / fx, (v - cy) / fy);
  const Eigen::Vector2d xn = undistort(xd);
  return (R.transpose() * Eigen::Vector3d(xn.x(), xn.y(), 1.0)).normalized();
}

Camera Camera::lookAt(const Eigen::Vector3d& eye, const Eigen::Vector3d& target,
                      const Eigen::Vector3d& worldUp, uint32_t width, uint32_t height,
                      double horizontalFovDeg) {
  if (width == 0 || height == 0) throw InputError("camera image size must be positive");
  if (!(horizontalFovDeg > 1 && horizontalFovDeg < 179))
    throw InputError("camera field of view must lie in (1, 179) degrees");
  const Eigen::Vector3d z = (target - eye).normalized();
  Eigen::Vector3d x = z.cross(worldUp);  // image x to the right, so y = z × x points down
  if (x.squaredNorm() < 1e-12) throw InputError("camera looks along its up vector");
  x.normalize();
  const Eigen::Vector3d y = z.cross(x);
  Camera cam;
  cam.width = width;
  cam.height = height;
  cam.fx = cam.fy = 0.5 * width / std::tan(0.5 * horizontalFovDeg * M_PI / 180.0);
  cam.cx = 0.5 * (width - 1.0);
  cam.cy = 0.5 * (height - 1.0);
  cam.R.row(0) = x.transpose();
  cam.R.row(1) = y.transpose();
  cam.R.row(2) = z.transpose();
  cam.t = -cam.R * eye;
  return cam;
}

Camera Camera::resized(uint32_t newWidth, uint32_t newHeight) const {
  Camera c = *this;
  const double sx = double(newWidth) / width, sy = double(newHeight) / height;
  c.width = newWidth;
  c.height = newHeight;
  c.fx = fx * sx;
  c.fy = fy * sy;
  // Pixel centres sit at integers, so the image spans [-0.5, w - 0.5].
  c.cx = (cx + 0.5) * sx - 0.5;
  c.cy = (cy + 0.5) * sy - 0.5;
  return c;
}

}  // namespace hg
