#pragma once
// Planes, point moments and polygons on planes: the small geometry the capture's per-frame
// extraction, fusion, alignment and export share. Polygons are Boost.Geometry's, in a 2D frame
// on the plane, counter-clockwise seen from the normal side.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <boost/geometry.hpp>
#include <boost/geometry/geometries/point_xy.hpp>
#include <boost/geometry/geometries/polygon.hpp>
#include <boost/geometry/geometries/multi_polygon.hpp>
#include <vector>

namespace hg {

namespace bg = boost::geometry;
using Point2 = bg::model::d2::point_xy<double>;
using Polygon2 = bg::model::polygon<Point2, /*clockwise=*/false, /*closed=*/true>;
using MultiPolygon2 = bg::model::multi_polygon<Polygon2>;

// Weighted first and second moments of a point set: what a least-squares plane needs, and what
// sums and moves rigidly without the points themselves.
struct PointMoments {
  double weight = 0;
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  Eigen::Matrix3d outer = Eigen::Matrix3d::Zero();  // sum of w p p^T

  void add(const Eigen::Vector3d& p, double w = 1) {
    weight += w;
    sum += w * p;
    outer += w * p * p.transpose();
  }
  void add(const PointMoments& o, double scale = 1) {
    weight += scale * o.weight;
    sum += scale * o.sum;
    outer += scale * o.outer;
  }
  Eigen::Vector3d mean() const { return weight > 0 ? Eigen::Vector3d(sum / weight) : Eigen::Vector3d::Zero(); }
  Eigen::Matrix3d covariance() const;
  // The moments of the same points after x -> T x.
  PointMoments transformed(const Eigen::Isometry3d& T) const;
};

struct Plane {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();
  double offset = 0;  // normal . x = offset
  double distance(const Eigen::Vector3d& p) const { return normal.dot(p) - offset; }
  // The least-squares plane of the moments; rms receives the points' RMS distance from it.
  static Plane fit(const PointMoments& m, double* rms = nullptr);
  Plane transformed(const Eigen::Isometry3d& T) const;
  void flip() { normal = -normal; offset = -offset; }
};

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b);

// An orthonormal frame on a plane: x = origin + a u + b v with u x v = normal.
struct PlaneFrame {
  Eigen::Vector3d origin = Eigen::Vector3d::Zero(), u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY(),
                  normal = Eigen::Vector3d::UnitZ();
  static PlaneFrame of(const Plane& p, const Eigen::Vector3d& near = Eigen::Vector3d::Zero());
  Point2 to2d(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - origin;
    return {d.dot(u), d.dot(v)};
  }
  Eigen::Vector3d to3d(const Point2& p) const { return origin + p.x() * u + p.y() * v; }
};

// A 3D outline projected into the frame as a valid polygon (orientation corrected; an invalid
// self-touching ring replaced by its convex hull, which covers it). Empty below three points.
Polygon2 projectOutline(const PlaneFrame& f, const std::vector<Eigen::Vector3d>& outline);
std::vector<Eigen::Vector3d> liftRing(const PlaneFrame& f, const Polygon2& poly);
// Points inside the polygon on a square grid of the given spacing (coarsened until at most
// maxPoints), at least the centroid for a non-empty polygon.
std::vector<Eigen::Vector3d> samplePolygon(const PlaneFrame& f, const Polygon2& poly, double spacing, size_t maxPoints);
double outlineArea(const std::vector<Eigen::Vector3d>& outline, const Eigen::Vector3d& normal);

}  // namespace hg
