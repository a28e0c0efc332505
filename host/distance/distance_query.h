#pragma once
// d(q) = min(d_dyn(q), d_stat(q)) of paper 000 section 2.3: the minimum distance from the robot's
// movable links in pose q to the octree's obstacles (dynamic) and to the static B-Reps, with the
// closest pair of points. Exact (the minimum over all leaf pairs, rounded towards zero by
// kDistanceSlack), with a cut-off (any distance >= lambda is reported as lambda and flagged: all
// the speed heuristic needs), and as a collision query (d <= margin).
//
// One DistanceQuery per thread: it owns the robot's hierarchy (rebuilt per pose) and scratch
// space; the obstacle hierarchies are shared, read-only, between threads.
#include <limits>
#include <memory>
#include <vector>

#include "host/distance/brep_hierarchy.h"
#include "host/distance/octree_obstacles.h"
#include "host/distance/robot_hierarchy.h"

namespace hg {

enum class DistanceSource : uint8_t { None = 0, Dynamic = 1, Static = 2 };

struct DistanceResult {
  // Conservative: never above the true distance; 0 for touching or penetrating. With a cut-off
  // and nothing closer, the cut-off itself (beyondCutoff). With no obstacle at all: +inf.
  double distance = std::numeric_limits<double>::infinity();
  bool beyondCutoff = false;
  DistanceSource source = DistanceSource::None;
  ClosestPair pair;            // robot point (a) and obstacle point (b), when source != None
  uint32_t robotTriangle = 0;  // the primitives of the pair
  uint32_t obstacle = 0;       // octree leaf or B-Rep face index
  TraversalCounts counts;
};

class DistanceQuery {
 public:
  // Either obstacle set may be null (or empty).
  DistanceQuery(const RobotModel& robot, std::shared_ptr<const OctreeObstacles> octree,
                std::shared_ptr<const BrepHierarchy> breps);

  // The robot's hierarchy at pose q (the rebuild the paper does per query). Throws InputError
  // for a q of the wrong size.
  void setPose(const std::vector<double>& q) { robot_.setPose(q); }

  // At the last setPose. cutoff: +inf for the exact distance. tolerance > 0: the distance may
  // come out up to that much below the exact one (never above it), which skips the leaf pairs
  // that could only improve it by less (the speed heuristic needs no sub-millimetre answer).
  DistanceResult distance(double cutoff = std::numeric_limits<double>::infinity(), double tolerance = 0);
  DistanceResult distance(const std::vector<double>& q, double cutoff = std::numeric_limits<double>::infinity(),
                          double tolerance = 0) {
    setPose(q);
    return distance(cutoff, tolerance);
  }
  // Whether some obstacle is within `margin` of the robot at the last setPose.
  bool collides(double margin = 0);

  // The same minimum by brute force: every robot triangle against every obstacle primitive
  // (box-box bounds skip the exact test only where it cannot win). The tests' and benches'
  // reference.
  DistanceResult bruteForce();

  const RobotHierarchy& robot() const { return robot_; }
  const OctreeObstacles* octree() const { return octree_.get(); }
  const BrepHierarchy* breps() const { return breps_.get(); }

 private:
  DistanceResult query(double cutoff, double stopAt, double tolerance);

  RobotHierarchy robot_;
  std::shared_ptr<const OctreeObstacles> octree_;
  std::shared_ptr<const BrepHierarchy> breps_;
  TraversalScratch scratch_;
};

}  // namespace hg
