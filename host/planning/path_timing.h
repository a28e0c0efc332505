#pragma once
// Time along a piecewise-linear joint-space path under the robot's joint velocity and
// acceleration limits: what the planners' durations, path choice and the simulated controller
// share, so a path's estimated time is the time the controller takes.
//
// The path parameter s is the Euclidean arc length in joint space. On segment i (unit direction
// u_i, length L_i) the path speed is at most cap_i * min_j vMax_j / |u_ij| (cap_i in [0, 1]: the
// speed heuristic's fraction) and the path acceleration at most min_j aMax_j / |u_ij|. At a
// waypoint the direction changes at once, so joint j's velocity jumps by sdot * |u_i+1,j - u_ij|;
// the controller allows a jump of at most aMax_j * period (what it could do in one control
// period), which bounds the speed through a corner. A sharp corner is taken near rest; the
// spline agent's dense, smooth paths keep their speed.
#include <vector>

#include "host/robot/robot.h"

namespace hg {

using Config = std::vector<double>;

struct JointLimits {
  std::vector<double> velocity, acceleration;
  static JointLimits of(const RobotModel& robot);
};

struct PathProfile {
  std::vector<double> length;      // per segment
  std::vector<double> topSpeed;    // per segment: path speed cap (after cap_i)
  std::vector<double> accel;       // per segment: path acceleration limit
  std::vector<double> nodeSpeed;   // per waypoint: the fastest the path may be crossed there
  double duration = 0;             // seconds, from startSpeed at waypoint 0 to rest at the end
};

// Waypoints closer than this (max |dq_j|) count as one.
inline constexpr double kSameConfig = 1e-9;

// The fastest profile (forward-backward passes): caps.size() == waypoints.size() - 1. A
// startSpeed above what the first segment allows is braked at its acceleration limit. Throws
// InputError for mismatched sizes.
PathProfile profilePath(const std::vector<Config>& waypoints, const std::vector<double>& caps,
                        const JointLimits& limits, double startSpeed, double period);

// The fastest path speed through the corner from direction u to direction v (unit vectors).
double cornerSpeed(const std::vector<double>& u, const std::vector<double>& v, const JointLimits& limits, double period);

// Unit direction and length of a -> b.
double direction(const Config& a, const Config& b, std::vector<double>& u);

// Joint-space length sum_i |w_i+1 - w_i|.
double pathLength(const std::vector<Config>& waypoints);

}  // namespace hg
