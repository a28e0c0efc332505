#pragma once
// The octree as an obstacle hierarchy for the distance queries (paper 000 section 2.3): its
// occupied and unknown leaves are obstacles, free space is not. The octree's own nodes are the
// hierarchy; subtrees without an obstacle are dropped, chains of one child collapse, and every
// node's box shrinks to its obstacle leaves' union (tighter lower bounds than the octree cells).
//
// The self-filter. No camera frees the space behind the arm's mask, so the arm itself sits in the
// octree, and the robot would always be at distance 0 from itself. Leaves that lie wholly within
// `margin` of the robot's solid at the snapshot's pose (the volume its occlusion masks were
// rendered from) are left out, as MoveIt's self-filter does for point clouds, and the dynamic
// distance is then reduced by the margin: an obstacle hidden in a left-out leaf is within the
// margin of the robot at the snapshot's pose. A leaf is left out when its centre c (half
// diagonal h) has signed distance s(c) to the solid (negative inside) with s(c) + h <= margin:
// every point of the leaf is then within the margin. With margin = one finest leaf's diagonal,
// every finest leaf the robot's surface passes through goes; coarser leaves go only where they
// lie inside the solid.
#include <memory>
#include <vector>

#include "host/distance/hierarchy.h"
#include "host/reconstruct/octree_view.h"
#include "host/robot/robot.h"

namespace hg {

struct SelfFilter {
  const RobotModel* robot = nullptr;  // null: every non-free leaf is an obstacle
  std::vector<double> q;              // the pose the snapshot's robot masks were rendered at
  double margin = -1;                 // metres; < 0: the diagonal of one finest leaf
};

struct ObstacleCounts {
  uint64_t occupiedLeaves = 0, unknownLeaves = 0;  // kept as obstacles
  uint64_t filteredLeaves = 0;                     // left out by the self-filter
  double filteredVolume = 0;                       // m^3
  uint64_t nodes = 0;                              // of the hierarchy
};

class OctreeObstacles {
 public:
  // Throws InputError for a filter pose of the wrong size.
  explicit OctreeObstacles(const OctreeView& octree, const SelfFilter& filter = {});

  const Hierarchy& tree() const { return tree_; }
  const Box3& leaf(uint32_t i) const { return leaves_[i]; }
  size_t leafCount() const { return leaves_.size(); }
  double margin() const { return margin_; }  // 0 without a self-filter
  const ObstacleCounts& counts() const { return counts_; }

 private:
  std::vector<Box3> leaves_;
  Hierarchy tree_;
  double margin_ = 0;
  ObstacleCounts counts_;
};

}  // namespace hg
