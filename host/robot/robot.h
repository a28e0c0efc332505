#pragma once
// A serial arm given by standard Denavit-Hartenberg parameters, its link meshes, and a joint
// trajectory through keyframes. Frame i follows frame i-1 by
//   A_i(q_i) = Rz(theta_offset_i + q_i) * Tz(d_i) * Tx(a_i) * Rx(alpha_i),
// frame 0 is the base (world pose `base`), and link i rigidly moves with frame i.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "host/io/mesh_io.h"

namespace hg {

struct DhJoint {
  double a = 0, alpha = 0, d = 0, thetaOffset = 0;
  double qMin = -M_PI, qMax = M_PI;
  // What the controller may command (rad/s, rad/s^2; metres for a prismatic joint): the planners'
  // timing and the simulated controller hold every joint within them.
  double vMax = M_PI, aMax = 4 * M_PI;
};

struct RobotModel {
  std::string name = "robot";
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  std::vector<DhJoint> joints;
  // links[0] is the fixed base geometry in frame 0, links[i] the geometry of link i in frame i.
  std::vector<TriangleMesh> links;
  Eigen::Vector3f color{0.95f, 0.55f, 0.10f};  // one uniform colour, for the hue model later

  size_t dof() const { return joints.size(); }
  // World poses of frames 0..dof (frame 0 = base). Throws InputError on a wrong-sized q.
  std::vector<Eigen::Isometry3d> frames(const std::vector<double>& q) const;
  // All link geometry in world coordinates; the base (links[0]) only when includeBase, since
  // occlusion and distance queries may leave the fixed base out, as the paper does.
  TriangleMesh worldMesh(const std::vector<double>& q, bool includeBase = true) const;
};

// The default arm: a Staubli RX130-like 6-axis geometry (shoulder height 0.55 m, upper arm and
// forearm 0.625 m, flange 0.11 m: about 1.36 m reach) with generated cylinder links. Joint speeds
// are the RX130's catalogue maxima (200, 200, 255, 315, 360, 870 deg/s); accelerations, which the
// catalogue does not give, are set so each joint reaches full speed in 0.4 s.
RobotModel defaultArm();

// Cylinder links generated from the DH chain: for each link the segment from the previous
// joint's origin, along its z axis by d, then along the new x axis by a, plus a housing around
// each joint axis. Radii shrink towards the wrist.
void generateLinkMeshes(RobotModel& robot, double baseRadius, double linkRadius);

struct JointKeyframe {
  double time = 0;
  std::vector<double> q;
};

// Keyframes interpolated with a smoothstep per segment (zero joint velocity at each keyframe,
// as a point-to-point industrial move), held constant before the first and after the last.
struct JointTrajectory {
  std::vector<JointKeyframe> keys;
  std::vector<double> at(double time) const;
};

// The robot's job when the planners drive it (`hullgraph run`): goal configurations visited in
// turn, cycling, with a dwell at each (a pick or a place). Without "task" in the scene: the
// scripted trajectory's distinct keyframes, in order.
struct RobotTask {
  std::vector<std::vector<double>> goals;  // radians
  double dwell = 0.3;                      // seconds at each goal
};

}  // namespace hg
