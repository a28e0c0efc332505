#pragma once
// Many poses at once on the host's cores: what a planner checking an edge (or a roadmap) asks.
// One DistanceQuery per thread over the shared, read-only obstacle hierarchies; poses are dealt
// out in blocks. (The batched kernel family of issue 17 item 5 is the device-side version.)
#include <memory>
#include <span>
#include <vector>

#include "host/distance/distance_query.h"

namespace hg {

class DistanceBatch {
 public:
  // threads = 0: every core.
  DistanceBatch(const RobotModel& robot, std::shared_ptr<const OctreeObstacles> octree,
                std::shared_ptr<const BrepHierarchy> breps, unsigned threads = 0);

  // out[i] = d(poses[i]) with the cut-off and tolerance of DistanceQuery::distance. Throws
  // InputError for a pose of the wrong size (before any work).
  void run(std::span<const std::vector<double>> poses, std::vector<DistanceResult>& out,
           double cutoff = std::numeric_limits<double>::infinity(), double tolerance = 0);

  unsigned threads() const { return unsigned(queries_.size()); }

 private:
  std::vector<std::unique_ptr<DistanceQuery>> queries_;
  size_t dof_;
};

}  // namespace hg
