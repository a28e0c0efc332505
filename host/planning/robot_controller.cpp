#include "host/planning/robot_controller.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace hg {

RobotController::RobotController(JointLimits limits, Config q, double period)
    : limits_(std::move(limits)), q_(std::move(q)), qdot_(q_.size(), 0.0), period_(period) {
  if (limits_.velocity.size() != q_.size() || limits_.acceleration.size() != q_.size())
    throw InputError("controller: limits for " + std::to_string(limits_.velocity.size()) + " joints, pose of " +
                     std::to_string(q_.size()));
  if (!(period_ > 0)) throw InputError("controller: the control period must be positive");
}

namespace {
double gap(const Config& a, const Config& b) {
  double m = 0;
  for (size_t j = 0; j < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}
}  // namespace

bool RobotController::follow(std::vector<Config> path, std::vector<double> caps) {
  if (path.empty() || caps.size() + 1 != path.size())
    throw InputError("controller: " + std::to_string(path.size()) + " waypoints and " + std::to_string(caps.size()) + " caps");
  if (gap(path.front(), q_) > kSameConfig) throw InputError("controller: a path that does not start at the robot");
  path.front() = q_;
  if (speed_ > 0 && path.size() > 1) {
    std::vector<double> u, v;
    direction(path[0], path[1], v);
    for (size_t j = 0; j < q_.size(); ++j) u.push_back(qdot_[j] / speed_);
    if (cornerSpeed(u, v, limits_, period_) < speed_) return false;
  }
  if (speed_ > 0 && path.size() < 2) return false;
  path_ = std::move(path);
  profileCaps_ = std::move(caps);
  segment_ = 0;
  offset_ = 0;
  reprofile();
  return true;
}

void RobotController::setCaps(std::vector<double> caps) {
  if (caps.size() != profileCaps_.size()) throw InputError("controller: caps for another path");
  profileCaps_ = std::move(caps);
  reprofile();
}

void RobotController::stop() {
  std::fill(profileCaps_.begin(), profileCaps_.end(), 0.0);
  reprofile();
}

void RobotController::reprofile() {
  // Profile from the waypoint before the robot: node speeds ahead of it are what matter.
  profile_ = path_.empty() ? PathProfile{} : profilePath(path_, profileCaps_, limits_, 0, period_);
}

std::vector<Config> RobotController::remaining() const {
  std::vector<Config> r{q_};
  for (size_t k = segment_ + 1; k < path_.size(); ++k) r.push_back(path_[k]);
  return r;
}

double RobotController::jointSpeedFraction() const {
  double f = 0;
  for (size_t j = 0; j < q_.size(); ++j) f = std::max(f, std::abs(qdot_[j]) / limits_.velocity[j]);
  return f;
}

void RobotController::step() {
  braking_ = false;
  double dt = period_;
  while (dt > 0 && segment_ + 1 < path_.size()) {
    const double L = profile_.length[segment_], a = profile_.accel[segment_];
    if (L <= 0 || !std::isfinite(a)) {  // a repeated waypoint
      ++segment_;
      offset_ = 0;
      continue;
    }
    // The fastest speed here from which the profile's next node speed is still reachable.
    const double ahead = L - offset_;
    const double vNext = profile_.nodeSpeed[segment_ + 1];
    // The speed at the step's end must still brake to vNext over what is left after the step:
    // v1^2 <= vNext^2 + 2 a (ahead - (speed + v1) dt / 2), solved for v1.
    const double c = vNext * vNext + 2 * a * ahead - a * dt * speed_;
    const double brake = c > 0 ? 0.5 * (-a * dt + std::sqrt(a * a * dt * dt + 4 * c)) : 0.0;
    const double allowed = std::min(profile_.topSpeed[segment_], brake);
    double v1;
    if (speed_ - a * dt <= allowed) {
      v1 = std::clamp(allowed, std::max(0.0, speed_ - a * dt), speed_ + a * dt);
      if (v1 < speed_ && speed_ > profile_.topSpeed[segment_] + 1e-12) braking_ = true;
    } else {
      v1 = std::max(0.0, speed_ - a * dt);
      braking_ = true;
    }
    double travel = 0.5 * (speed_ + v1) * dt;
    if (v1 == 0 && speed_ == 0) {  // at rest and not allowed to move
      speed_ = 0;
      break;
    }
    if (travel >= ahead) {
      // Reaches the waypoint within this step: the rest of the step continues on the next
      // segment at the speed reached (the profile bounds it at the corner).
      const double used = ahead / std::max(1e-12, 0.5 * (speed_ + v1));
      speed_ = std::min(v1, std::max(vNext, 0.0));
      if (segment_ + 2 >= path_.size()) speed_ = 0;
      ++segment_;
      offset_ = 0;
      q_ = path_[segment_];
      dt -= std::min(dt, used);
      continue;
    }
    offset_ += travel;
    speed_ = v1;
    dt = 0;
    std::vector<double> u;
    direction(path_[segment_], path_[segment_ + 1], u);
    for (size_t j = 0; j < q_.size(); ++j) q_[j] = path_[segment_][j] + offset_ * u[j];
  }
  if (segment_ + 1 >= path_.size()) speed_ = 0;
  // Joint velocities along the current segment.
  if (speed_ > 0 && segment_ + 1 < path_.size()) {
    std::vector<double> u;
    direction(path_[segment_], path_[segment_ + 1], u);
    for (size_t j = 0; j < q_.size(); ++j) qdot_[j] = speed_ * u[j];
  } else {
    std::fill(qdot_.begin(), qdot_.end(), 0.0);
  }
}

}  // namespace hg
