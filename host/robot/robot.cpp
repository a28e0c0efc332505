#include "host/robot/robot.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace hg {

namespace {

Eigen::Isometry3d dhTransform(const DhJoint& j, double q) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.rotate(Eigen::AngleAxisd(j.thetaOffset + q, Eigen::Vector3d::UnitZ()));
  T.translate(Eigen::Vector3d(j.a, 0, j.d));
  T.rotate(Eigen::AngleAxisd(j.alpha, Eigen::Vector3d::UnitX()));
  return T;
}

}  // namespace

std::vector<Eigen::Isometry3d> RobotModel::frames(const std::vector<double>& q) const {
  if (q.size() != joints.size())
    throw InputError(name + ": expected " + std::to_string(joints.size()) + " joint values, got " +
                     std::to_string(q.size()));
  std::vector<Eigen::Isometry3d> f{base};
  for (size_t i = 0; i < joints.size(); ++i) f.push_back(f.back() * dhTransform(joints[i], q[i]));
  return f;
}

TriangleMesh RobotModel::worldMesh(const std::vector<double>& q, bool includeBase) const {
  const auto f = frames(q);
  TriangleMesh m;
  for (size_t i = includeBase ? 0 : 1; i < links.size() && i < f.size(); ++i) m.append(links[i], f[i]);
  return m;
}

void generateLinkMeshes(RobotModel& robot, double baseRadius, double linkRadius) {
  const size_t n = robot.joints.size();
  robot.links.assign(n + 1, TriangleMesh{});
  auto radiusOf = [&](size_t link) {
    // Heavier proximal links, slimmer wrist, as on real arms.
    return linkRadius * (link <= 3 ? 1.0 : link == 4 ? 0.75 : 0.6);
  };
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  robot.links[0].append(makeCylinder({0, 0, 0}, {0, 0, 0.25}, baseRadius, 24), id);
  for (size_t i = 1; i <= n; ++i) {
    const DhJoint& j = robot.joints[i - 1];
    const double r = radiusOf(i);
    // Previous origin and the elbow point (after d, before a), both constant in frame i.
    const Eigen::Vector3d prev(-j.a, -j.d * std::sin(j.alpha), -j.d * std::cos(j.alpha));
    const Eigen::Vector3d elbow(-j.a, 0, 0);
    robot.links[i].append(makeCylinder(prev, elbow, r), id);
    robot.links[i].append(makeCylinder(elbow, {0, 0, 0}, r), id);
    // The housing of joint i sits on the axis z of frame i-1 and moves with link i-1; joint 1
    // turns inside the base, whose frame sits on the floor, so it has none (it would reach
    // below the floor).
    if (i == 1) continue;
    const double h = 1.1 * r;
    robot.links[i - 1].append(makeCylinder({0, 0, -h}, {0, 0, h}, 1.15 * r), id);
  }
}

RobotModel defaultArm() {
  RobotModel r;
  r.name = "rx130";
  const double h = M_PI / 2;
  r.joints = {
      {0.0, -h, 0.55, 0.0, -M_PI, M_PI},
      {0.625, 0.0, 0.0, -h, -2.27, 2.27},
      {0.0, h, 0.0, h, -2.53, 2.53},
      {0.0, -h, 0.625, 0.0, -4.7, 4.7},
      {0.0, h, 0.0, 0.0, -2.1, 2.3},
      {0.0, 0.0, 0.11, 0.0, -4.7, 4.7},
  };
  const double speedsDeg[6] = {200, 200, 255, 315, 360, 870};
  for (size_t i = 0; i < r.joints.size(); ++i) {
    r.joints[i].vMax = speedsDeg[i] * M_PI / 180;
    r.joints[i].aMax = r.joints[i].vMax / 0.4;
  }
  generateLinkMeshes(r, 0.22, 0.11);
  return r;
}

std::vector<double> JointTrajectory::at(double time) const {
  if (keys.empty()) throw InputError("joint trajectory has no keyframes");
  if (time <= keys.front().time) return keys.front().q;
  if (time >= keys.back().time) return keys.back().q;
  size_t k = 1;
  while (keys[k].time < time) ++k;
  const JointKeyframe &k0 = keys[k - 1], &k1 = keys[k];
  const double s = (time - k0.time) / (k1.time - k0.time);
  const double w = s * s * (3 - 2 * s);
  std::vector<double> q(k0.q.size());
  for (size_t i = 0; i < q.size(); ++i) q[i] = k0.q[i] + w * (k1.q[i] - k0.q[i]);
  return q;
}

}  // namespace hg
