#include "host/planning/path_timing.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "engine/error.h"

namespace hg {

JointLimits JointLimits::of(const RobotModel& robot) {
  JointLimits l;
  for (const DhJoint& j : robot.joints) {
    l.velocity.push_back(j.vMax);
    l.acceleration.push_back(j.aMax);
  }
  return l;
}

double direction(const Config& a, const Config& b, std::vector<double>& u) {
  u.resize(a.size());
  double len = 0;
  for (size_t j = 0; j < a.size(); ++j) {
    u[j] = b[j] - a[j];
    len += u[j] * u[j];
  }
  len = std::sqrt(len);
  for (double& v : u) v = len > 0 ? v / len : 0;
  return len;
}

double pathLength(const std::vector<Config>& w) {
  double s = 0;
  std::vector<double> u;
  for (size_t i = 1; i < w.size(); ++i) s += direction(w[i - 1], w[i], u);
  return s;
}

double cornerSpeed(const std::vector<double>& u, const std::vector<double>& v, const JointLimits& limits, double period) {
  double best = std::numeric_limits<double>::infinity();
  for (size_t j = 0; j < u.size(); ++j) {
    const double jump = std::abs(v[j] - u[j]);
    if (jump > 0) best = std::min(best, limits.acceleration[j] * period / jump);
  }
  return best;
}

namespace {

// Time over length L from v0 to v1 (both reachable) with peak vmax and acceleration a.
double segmentTime(double L, double v0, double v1, double vmax, double a) {
  if (L <= 0) return 0;
  const double peak = std::min(vmax, std::sqrt(std::max(0.0, a * L + 0.5 * (v0 * v0 + v1 * v1))));
  const double up = std::max(0.0, peak - v0) / a, down = std::max(0.0, peak - v1) / a;
  const double covered = (peak * peak - v0 * v0) / (2 * a) + (peak * peak - v1 * v1) / (2 * a);
  const double cruise = peak > 0 ? std::max(0.0, L - covered) / peak : 0;
  return up + down + cruise;
}

}  // namespace

PathProfile profilePath(const std::vector<Config>& w, const std::vector<double>& caps, const JointLimits& limits,
                        double startSpeed, double period) {
  if (w.empty() || caps.size() + 1 != w.size())
    throw InputError("path timing: " + std::to_string(w.size()) + " waypoints and " + std::to_string(caps.size()) +
                     " segment caps");
  const size_t dof = limits.velocity.size();
  for (const Config& q : w)
    if (q.size() != dof) throw InputError("path timing: a waypoint of " + std::to_string(q.size()) + " joints");
  PathProfile p;
  const size_t n = caps.size();
  std::vector<std::vector<double>> dir(n);
  for (size_t i = 0; i < n; ++i) {
    const double L = direction(w[i], w[i + 1], dir[i]);
    double vmax = std::numeric_limits<double>::infinity(), amax = vmax;
    for (size_t j = 0; j < dof; ++j) {
      const double uj = std::abs(dir[i][j]);
      if (uj > 0) {
        vmax = std::min(vmax, limits.velocity[j] / uj);
        amax = std::min(amax, limits.acceleration[j] / uj);
      }
    }
    if (L <= 0) vmax = amax = std::numeric_limits<double>::infinity();
    p.length.push_back(L);
    p.topSpeed.push_back(std::clamp(caps[i], 0.0, 1.0) * vmax);
    p.accel.push_back(amax);
  }
  // Node limits: the corners, rest at the end; then what braking into each allows (backward)
  // and what acceleration out of the start allows (forward).
  std::vector<double> v(n + 1, std::numeric_limits<double>::infinity());
  v[n] = 0;
  for (size_t k = 1; k < n; ++k) {
    v[k] = std::min(p.topSpeed[k - 1], p.topSpeed[k]);
    if (p.length[k - 1] > 0 && p.length[k] > 0) v[k] = std::min(v[k], cornerSpeed(dir[k - 1], dir[k], limits, period));
  }
  for (size_t k = n; k-- > 0;)
    if (std::isfinite(p.accel[k])) v[k] = std::min(v[k], std::sqrt(v[k + 1] * v[k + 1] + 2 * p.accel[k] * p.length[k]));
  const double start = std::max(0.0, startSpeed);
  v[0] = n ? std::min(start, p.topSpeed[0]) : 0;
  for (size_t k = 0; k < n; ++k)
    if (std::isfinite(p.accel[k])) v[k + 1] = std::min(v[k + 1], std::sqrt(v[k] * v[k] + 2 * p.accel[k] * p.length[k]));
  // Braking from a start above the first cap takes (start - cap) / a on top.
  double t = (n && start > v[0] && std::isfinite(p.accel[0])) ? (start - v[0]) / p.accel[0] : 0;
  for (size_t k = 0; k < n; ++k) {
    if (p.length[k] <= 0) continue;
    if (p.topSpeed[k] <= 0) {  // a segment it may not move on: never arrives
      p.nodeSpeed = v;
      p.duration = std::numeric_limits<double>::infinity();
      return p;
    }
    t += segmentTime(p.length[k], v[k], v[k + 1], p.topSpeed[k], p.accel[k]);
  }
  p.nodeSpeed = v;
  p.duration = t;
  return p;
}

}  // namespace hg
