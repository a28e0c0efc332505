#pragma once
// The simulated robot controller: it follows a piecewise-linear joint-space path at the fastest
// speed its joint limits and each segment's speed cap allow (host/planning/path_timing.h), one
// control period at a time. A lowered cap, or stop(), brakes at the acceleration limit along the
// path it is on: a real arm cannot leave its path faster than that either.
#include <vector>

#include "host/planning/path_timing.h"

namespace hg {

class RobotController {
 public:
  RobotController(JointLimits limits, Config q, double period);

  // Follows `path` from the robot's configuration: path.front() must be q() (within
  // kSameConfig). Returns false (and changes nothing) when the turn from the current motion into
  // the path's first segment is sharper than the current speed allows (cornerSpeed).
  bool follow(std::vector<Config> path, std::vector<double> caps);
  // New caps for the path being followed (same waypoints), e.g. after a new snapshot.
  void setCaps(std::vector<double> caps);
  // Brakes to rest on the current path.
  void stop();
  void step();

  const Config& q() const { return q_; }
  const Config& velocity() const { return qdot_; }  // joint velocities (rad/s)
  double pathSpeed() const { return speed_; }
  double period() const { return period_; }
  bool moving() const { return speed_ > 0; }
  bool atEnd() const { return path_.empty() || (segment_ + 1 >= path_.size() && speed_ == 0); }
  // The cap of the segment the robot is on (0 after stop(), or without a path).
  double cap() const { return segment_ + 1 < path_.size() ? profileCaps_[segment_] : 0; }
  // Whether the last step braked harder than the path's own profile would (a cap that dropped).
  bool braking() const { return braking_; }
  // The remaining path from the robot's configuration: q(), then the waypoints still ahead.
  std::vector<Config> remaining() const;
  size_t segment() const { return segment_; }
  const std::vector<Config>& path() const { return path_; }
  // The largest speed any joint has as a fraction of its limit.
  double jointSpeedFraction() const;

 private:
  void reprofile();
  JointLimits limits_;
  Config q_, qdot_;
  double period_;
  std::vector<Config> path_;
  std::vector<double> profileCaps_;
  PathProfile profile_;
  size_t segment_ = 0;
  double offset_ = 0;  // along the current segment
  double speed_ = 0;   // path speed
  bool braking_ = false;
};

}  // namespace hg
