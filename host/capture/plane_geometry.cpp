#include "host/capture/plane_geometry.h"

#include <Eigen/Eigenvalues>
#include <cmath>

namespace hg {

Eigen::Matrix3d PointMoments::covariance() const {
  if (weight <= 0) return Eigen::Matrix3d::Zero();
  const Eigen::Vector3d m = mean();
  return outer / weight - m * m.transpose();
}

PointMoments PointMoments::transformed(const Eigen::Isometry3d& T) const {
  const Eigen::Matrix3d R = T.linear();
  const Eigen::Vector3d t = T.translation();
  PointMoments o;
  o.weight = weight;
  o.sum = R * sum + weight * t;
  const Eigen::Vector3d Rs = R * sum;
  o.outer = R * outer * R.transpose() + Rs * t.transpose() + t * Rs.transpose() + weight * t * t.transpose();
  return o;
}

Plane Plane::fit(const PointMoments& m, double* rms) {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(m.covariance());
  Plane p;
  p.normal = es.eigenvectors().col(0).normalized();
  p.offset = p.normal.dot(m.mean());
  if (rms) *rms = std::sqrt(std::max(0.0, es.eigenvalues()(0)));
  return p;
}

Plane Plane::transformed(const Eigen::Isometry3d& T) const {
  Plane p;
  p.normal = (T.linear() * normal).normalized();
  p.offset = offset + p.normal.dot(T.translation());
  return p;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180.0 / M_PI;
}

PlaneFrame PlaneFrame::of(const Plane& p, const Eigen::Vector3d& near) {
  PlaneFrame f;
  f.normal = p.normal.normalized();
  f.origin = near - f.normal * (f.normal.dot(near) - p.offset);
  // u along the world axis least aligned with the normal, so the frame is stable as the normal
  // wobbles a little between frames.
  Eigen::Index axis;
  f.normal.cwiseAbs().minCoeff(&axis);
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  e(axis) = 1;
  f.u = (e - f.normal * f.normal.dot(e)).normalized();
  f.v = f.normal.cross(f.u);
  return f;
}

Polygon2 projectOutline(const PlaneFrame& f, const std::vector<Eigen::Vector3d>& outline) {
  Polygon2 poly;
  if (outline.size() < 3) return poly;
  for (const auto& p : outline) bg::append(poly.outer(), f.to2d(p));
  bg::correct(poly);
  if (!bg::is_valid(poly)) {
    Polygon2 hull;
    bg::convex_hull(poly, hull);
    bg::correct(hull);
    return hull;
  }
  return poly;
}

std::vector<Eigen::Vector3d> liftRing(const PlaneFrame& f, const Polygon2& poly) {
  std::vector<Eigen::Vector3d> out;
  const auto& ring = poly.outer();
  for (size_t i = 0; i + 1 < ring.size(); ++i) out.push_back(f.to3d(ring[i]));  // closed ring: drop the repeat
  return out;
}

std::vector<Eigen::Vector3d> samplePolygon(const PlaneFrame& f, const Polygon2& poly, double spacing, size_t maxPoints) {
  std::vector<Eigen::Vector3d> out;
  const double area = bg::area(poly);
  if (area <= 0) return out;
  spacing = std::max(spacing, std::sqrt(area / double(std::max<size_t>(1, maxPoints))));
  bg::model::box<Point2> box;
  bg::envelope(poly, box);
  for (double y = box.min_corner().y() + 0.5 * spacing; y < box.max_corner().y(); y += spacing)
    for (double x = box.min_corner().x() + 0.5 * spacing; x < box.max_corner().x(); x += spacing)
      if (bg::within(Point2(x, y), poly)) out.push_back(f.to3d({x, y}));
  if (out.empty()) {
    Point2 c;
    bg::centroid(poly, c);
    out.push_back(f.to3d(c));
  }
  return out;
}

double outlineArea(const std::vector<Eigen::Vector3d>& outline, const Eigen::Vector3d& normal) {
  Eigen::Vector3d a = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < outline.size(); ++i) a += outline[i].cross(outline[(i + 1) % outline.size()]);
  return 0.5 * std::abs(a.dot(normal));
}

}  // namespace hg
