#pragma once
// The truth the closed loop is judged by, from the scene itself and never from the
// reconstruction: the exact minimum distance from the robot's movable links at q to the people's
// capsules at time t and to the static obstacles' faces.
#include <memory>
#include <vector>

#include "host/distance/distance_query.h"
#include "host/synth/capsule.h"
#include "host/synth/scene.h"

namespace hg {

// The exact distance from the robot's triangles at its hierarchy's pose to the capsules
// (segment-triangle distance less the radius; 0 when touching or inside).
double trueCapsuleDistance(const RobotHierarchy& robot, const std::vector<Capsule>& capsules);

struct TrueSeparation {
  double people = std::numeric_limits<double>::infinity();
  double statics = std::numeric_limits<double>::infinity();
  double min() const { return std::min(people, statics); }
};

class GroundTruthSeparation {
 public:
  explicit GroundTruthSeparation(const Scene& scene);
  TrueSeparation at(const std::vector<double>& q, double t);

 private:
  const Scene& scene_;
  DistanceQuery statics_;
};

}  // namespace hg
