#include "host/capture/brep_alignment.h"

#include <cmath>
#include <cstdio>

#include "host/capture/plane_geometry.h"
#include "host/distance/distance_geometry.h"

namespace hg {

namespace {

const Eigen::Vector3d kUp = Eigen::Vector3d::UnitZ();

Polygon2 facePolygon(const CapturedFace& f, PlaneFrame& frame) {
  Plane p{f.normal, f.offset};
  frame = PlaneFrame::of(p, f.outline.empty() ? Eigen::Vector3d::Zero() : f.outline[0]);
  return projectOutline(frame, f.outline);
}

Eigen::Isometry3d rotationZ(double a) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(a, kUp).toRotationMatrix();
  return T;
}

// Captured area (m^2) lying within `dist` of the robot's surface.
double areaOnRobot(const CapturedFace& f, const std::vector<Triangle3>& tris, const Box3& box, double dist) {
  PlaneFrame fr;
  const Polygon2 poly = facePolygon(f, fr);
  const std::vector<Eigen::Vector3d> pts = samplePolygon(fr, poly, 0.02, 400);
  if (pts.empty()) return 0;
  size_t near = 0;
  for (const auto& p : pts) {
    if ((p.array() < box.lo.array() - dist).any() || (p.array() > box.hi.array() + dist).any()) continue;
    for (const auto& t : tris)
      if ((closestPointOnTriangle(p, t) - p).squaredNorm() <= dist * dist) {
        ++near;
        break;
      }
  }
  return f.area * double(near) / double(pts.size());
}

}  // namespace

void transformBrep(CapturedBrep& brep, const Eigen::Isometry3d& T) {
  for (auto& f : brep.faces) {
    Plane p{f.normal, f.offset};
    p = p.transformed(T);
    f.normal = p.normal;
    f.offset = p.offset;
    for (auto& v : f.outline) v = T * v;
  }
}

std::string AlignmentResult::summary() const {
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "floor %s, %u walls, yaw quarter %d (robot area %.3f/%.3f/%.3f/%.3f m^2), fine fit to the robot %.1f mm "
                "%.3f deg (%u point pairs)",
                floorFound ? "found" : "missing", walls, yawQuarter, robotArea[0], robotArea[1], robotArea[2],
                robotArea[3], 1e3 * fineShift, fineYawDeg, finePairs);
  return buf;
}

AlignmentResult alignToCell(CapturedBrep& brep, const Box3& cell, const RobotModel* robot, const std::vector<double>& q,
                            const AlignmentOptions& o) {
  AlignmentResult res;
  Eigen::Isometry3d T = o.initial.value_or(Eigen::Isometry3d::Identity());
  transformBrep(brep, T);

  std::vector<Triangle3> tris;
  Box3 robotBox{Eigen::Vector3d::Constant(1e30), Eigen::Vector3d::Constant(-1e30)};
  if (robot) {
    const TriangleMesh m = robot->worldMesh(q, true);
    for (const auto& t : m.triangles) {
      Triangle3 tri;
      for (int k = 0; k < 3; ++k) {
        tri.v[k] = m.vertices[t[k]].cast<double>();
        robotBox.lo = robotBox.lo.cwiseMin(tri.v[k]);
        robotBox.hi = robotBox.hi.cwiseMax(tri.v[k]);
      }
      tris.push_back(tri);
    }
  }

  if (o.automatic) {
    // 1. Floor: level, and at the cell's floor height.
    int floor = -1;
    for (size_t i = 0; i < brep.faces.size(); ++i) {
      const auto& f = brep.faces[i];
      if (f.area < o.floorMinArea || angleDeg(f.normal, kUp) > 15) continue;
      if (floor < 0 || f.offset < brep.faces[floor].offset) floor = int(i);
    }
    if (floor >= 0) {
      res.floorFound = true;
      Eigen::Isometry3d L = Eigen::Isometry3d::Identity();
      L.linear() = Eigen::Quaterniond::FromTwoVectors(brep.faces[floor].normal, kUp).toRotationMatrix();
      transformBrep(brep, L);
      Eigen::Isometry3d H = Eigen::Isometry3d::Identity();
      H.translation().z() = cell.lo.z() - brep.faces[floor].offset;
      transformBrep(brep, H);
      T = H * L * T;
    }
    // 2. Walls: yaw modulo 90 degrees from the area-weighted mean of 4 x heading.
    std::vector<int> walls;
    double c4 = 0, s4 = 0;
    for (size_t i = 0; i < brep.faces.size(); ++i) {
      const auto& f = brep.faces[i];
      if (f.area < o.wallMinArea || std::abs(f.normal.z()) > std::sin(10 * M_PI / 180)) continue;
      walls.push_back(int(i));
      const double a = std::atan2(f.normal.y(), f.normal.x());
      c4 += f.area * std::cos(4 * a);
      s4 += f.area * std::sin(4 * a);
    }
    if (!walls.empty()) {
      const double yaw = std::atan2(s4, c4) / 4;
      const Eigen::Isometry3d Y = rotationZ(-yaw);
      transformBrep(brep, Y);
      T = Y * T;
      // 3. Four yaws; per candidate the offset from the outermost wall of each direction.
      double bestScore = -1e30;
      Eigen::Isometry3d best = Eigen::Isometry3d::Identity();
      for (int k = 0; k < 4; ++k) {
        const Eigen::Isometry3d Rk = rotationZ(k * M_PI / 2);
        // direction index: 0 +x, 1 -x, 2 +y, 3 -y (the normal, i.e. facing into the cell)
        double outer[4] = {1e30, 1e30, 1e30, 1e30};
        double outerArea[4] = {0, 0, 0, 0};
        for (int w : walls) {
          const Eigen::Vector3d n = Rk.linear() * brep.faces[w].normal;
          const int dir = std::abs(n.x()) > std::abs(n.y()) ? (n.x() > 0 ? 0 : 1) : (n.y() > 0 ? 2 : 3);
          if (brep.faces[w].offset < outer[dir]) {
            outer[dir] = brep.faces[w].offset;
            outerArea[dir] = brep.faces[w].area;
          }
        }
        // Cell walls: normal +x at x = lo.x (n.x = offset -> shift = lo.x - offset), -x at
        // x = hi.x (-x = offset -> shift = hi.x + offset).
        double sx = 0, sy = 0, wx = 0, wy = 0, mismatch = 0;
        if (outerArea[0] > 0) { sx += outerArea[0] * (cell.lo.x() - outer[0]); wx += outerArea[0]; }
        if (outerArea[1] > 0) { sx += outerArea[1] * (cell.hi.x() + outer[1]); wx += outerArea[1]; }
        if (outerArea[2] > 0) { sy += outerArea[2] * (cell.lo.y() - outer[2]); wy += outerArea[2]; }
        if (outerArea[3] > 0) { sy += outerArea[3] * (cell.hi.y() + outer[3]); wy += outerArea[3]; }
        if (outerArea[0] > 0 && outerArea[1] > 0)
          mismatch += std::abs((-outer[1] - outer[0]) - (cell.hi.x() - cell.lo.x()));
        if (outerArea[2] > 0 && outerArea[3] > 0)
          mismatch += std::abs((-outer[3] - outer[2]) - (cell.hi.y() - cell.lo.y()));
        Eigen::Isometry3d S = Eigen::Isometry3d::Identity();
        S.translation() = Eigen::Vector3d(wx > 0 ? sx / wx : 0, wy > 0 ? sy / wy : 0, 0);
        const Eigen::Isometry3d C = S * Rk;
        double onRobot = 0;
        if (!tris.empty()) {
          CapturedBrep moved = brep;
          transformBrep(moved, C);
          for (const auto& f : moved.faces)
            if (f.area < o.wallMinArea) onRobot += areaOnRobot(f, tris, robotBox, o.robotDistance);
        }
        res.robotArea[k] = onRobot;
        // Wall spacing decides where it differs by more than a few centimetres; the robot
        // decides the rest.
        const double score = onRobot - 10.0 * std::max(0.0, mismatch - 0.05);
        if (score > bestScore + 1e-9) {
          bestScore = score;
          best = C;
          res.yawQuarter = k;
        }
      }
      transformBrep(brep, best);
      T = best * T;
      res.walls = uint32_t(walls.size());
    }
  }
  res.trackerToWorld = T;
  if (o.automatic || o.initial) {
    brep.floorHeight = cell.lo.z();
    brep.cell = cell;
  }

  // 4. Roles, and what lies outside the cell.
  std::vector<CapturedFace> kept;
  const double e = o.enclosureDistance;
  for (auto& f : brep.faces) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e30), hi = -lo;
    for (const auto& v : f.outline) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    }
    if ((hi.array() < cell.lo.array() - e).any() || (lo.array() > cell.hi.array() + e).any()) {
      ++res.outsideFaces;
      continue;
    }
    // A face is the floor or a wall when every vertex lies near that plane of the cell: within
    // the enclosure distance, or 2 % of the face's extent (a 4 m wall bent by left-over drift).
    const double tol = std::max(e, 0.02 * (hi - lo).maxCoeff());
    auto allNear = [&](int axis, double value) {
      for (const auto& v : f.outline)
        if (std::abs(v(axis) - value) > tol) return false;
      return true;
    };
    const bool vertical = std::abs(f.normal.z()) < std::sin(10 * M_PI / 180);
    bool wall = false;
    if (vertical && std::abs(f.normal.x()) > 0.98) wall = allNear(0, f.normal.x() > 0 ? cell.lo.x() : cell.hi.x());
    if (vertical && std::abs(f.normal.y()) > 0.98) wall = allNear(1, f.normal.y() > 0 ? cell.lo.y() : cell.hi.y());
    if (angleDeg(f.normal, kUp) < 10 && allNear(2, cell.lo.z())) {
      f.role = FaceRole::Floor;
      ++res.floorFaces;
    } else if (wall) {
      f.role = FaceRole::Wall;
      ++res.wallFaces;
    } else if (!tris.empty() && areaOnRobot(f, tris, robotBox, o.robotDistance) >= o.robotFraction * f.area) {
      f.role = FaceRole::Robot;
      ++res.robotFaces;
    } else {
      f.role = FaceRole::Obstacle;
    }
    kept.push_back(std::move(f));
  }
  brep.faces = std::move(kept);

  // 5. The fine fit: the robot stands where its controller says, so the faces on it pin the
  // model to the robot's frame more closely than walls metres away. Points on the robot's faces
  // against its surface (closest points, pairs beyond robotDistance left out), solved for yaw
  // and horizontal shift only (the floor already fixed tilt and height), a few rounds.
  if (o.automatic && o.fineFit && !tris.empty()) {
    std::vector<Eigen::Vector3d> pts;
    for (const auto& f : brep.faces) {
      if (f.role != FaceRole::Robot) continue;
      PlaneFrame fr;
      const Polygon2 poly = facePolygon(f, fr);
      for (const auto& p : samplePolygon(fr, poly, 0.02, 200)) pts.push_back(p);
    }
    Eigen::Isometry3d F = Eigen::Isometry3d::Identity();
    for (int round = 0; round < 8 && pts.size() >= 20; ++round) {
      // Least squares of the 2D rigid motion (yaw, x, y) taking the points to their closest
      // robot points.
      Eigen::Vector2d ms = Eigen::Vector2d::Zero(), mt = Eigen::Vector2d::Zero();
      std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> pairs;
      for (const auto& p0 : pts) {
        const Eigen::Vector3d p = F * p0;
        double best = o.robotDistance * o.robotDistance;
        Eigen::Vector3d q = p;
        bool found = false;
        for (const auto& t : tris) {
          const Eigen::Vector3d c = closestPointOnTriangle(p, t);
          const double d2 = (c - p).squaredNorm();
          if (d2 < best) { best = d2; q = c; found = true; }
        }
        if (found) pairs.push_back({p.head<2>(), q.head<2>()});
      }
      if (pairs.size() < 20) break;
      for (const auto& [a, b2] : pairs) { ms += a; mt += b2; }
      ms /= double(pairs.size());
      mt /= double(pairs.size());
      double sxx = 0, sxy = 0;
      for (const auto& [a, b2] : pairs) {
        const Eigen::Vector2d da = a - ms, db = b2 - mt;
        sxx += da.dot(db);
        sxy += da.x() * db.y() - da.y() * db.x();
      }
      const double yaw = std::atan2(sxy, sxx);
      Eigen::Isometry3d D = rotationZ(yaw);
      const Eigen::Vector2d shift = mt - Eigen::Rotation2Dd(yaw) * ms;
      D.translation() = Eigen::Vector3d(shift.x(), shift.y(), 0);
      F = D * F;
      res.fineShift = F.translation().head<2>().norm();
      res.fineYawDeg = std::atan2(F.linear()(1, 0), F.linear()(0, 0)) * 180 / M_PI;
      res.finePairs = uint32_t(pairs.size());
      if (shift.norm() < 1e-5 && std::abs(yaw) < 1e-6) break;
    }
    // A fit that would move the model by more than the robot distance found the wrong surface.
    if (res.fineShift <= 2 * o.robotDistance && std::abs(res.fineYawDeg) < 2) {
      transformBrep(brep, F);
      res.trackerToWorld = F * res.trackerToWorld;
    } else {
      res.fineShift = 0;
      res.fineYawDeg = 0;
    }
  }
  return res;
}

}  // namespace hg
