#include "host/planning/separation.h"

#include <algorithm>
#include <cmath>

namespace hg {

SegmentSpeed segmentSpeed(double c, const std::vector<double>& u, const std::vector<double>& radii, double topSpeed,
                          double accel, const SeparationParams& p) {
  SegmentSpeed s;
  const double d = c;
  if (!(d > 0) || !(topSpeed > 0)) return s;
  s.heuristic = p.lambda > 0 ? std::min(1.0, d / p.lambda) : 1.0;
  double R = 0;
  for (size_t j = 0; j < u.size(); ++j) R += radii[j] * std::abs(u[j]);
  double stop = topSpeed;
  if (R > 0 && std::isfinite(accel) && accel > 0) {
    const double A = R / (2 * accel), B = R * p.reactionTime + p.humanSpeed / accel;
    stop = (-B + std::sqrt(B * B + 4 * A * d)) / (2 * A);
  }
  s.cap = std::clamp(std::min(s.heuristic, stop / topSpeed), 0.0, 1.0);
  return s;
}

double pointSpeedBound(const std::vector<double>& qdot, const std::vector<double>& radii) {
  double v = 0;
  for (size_t j = 0; j < qdot.size(); ++j) v += radii[j] * std::abs(qdot[j]);
  return v;
}

}  // namespace hg
