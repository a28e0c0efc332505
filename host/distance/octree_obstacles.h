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
// every point of the leaf is then within the margin. A coarser leaf that straddles the margin's
// boundary is split in octants (pieces of the same state) down to the finest depth, so only
// pieces wholly within the margin go. With margin = one finest leaf's diagonal, every finest cell
// the robot's surface passes through goes.
//
// The arm's shadow. Beyond the margin the octree still holds what the arm hides from every
// camera (no camera frees it): on the default cell unknown space reaches 8 cm and more from the
// arm (around the column under the shoulder, the floor around the base), and every pose of the
// arm would touch it. With the robot's masks given, unknown leaves within SelfFilter::reach that
// every camera sees partly through the arm's mask are left out too. That is a trade, stated:
// a body part wholly inside the shadow is seen by no camera and is not an obstacle here; one
// reaching into it from where cameras see it is an obstacle where it is seen, so the distance to
// it may be up to counts().shadowDepth (how far the left-out shadow reaches) too large. The
// dynamic distance comes down by the margin only (margin()); `--no-shadow` keeps the shadow.
#include <memory>
#include <vector>

#include "engine/camera.h"
#include "host/distance/hierarchy.h"
#include "host/reconstruct/octree_view.h"
#include "host/occlusion/static_occlusion.h"
#include "host/robot/robot.h"

namespace hg {

struct SelfFilter {
  const RobotModel* robot = nullptr;  // null: every non-free leaf is an obstacle
  std::vector<double> q;              // the pose the snapshot's robot masks were rendered at
  double margin = -1;                 // metres; < 0: the diagonal of one finest leaf
  // The robot's masks at q as the octree saw them (width * height bytes per camera, nonzero:
  // robot), in the cameras' order; empty: the margin alone. An unknown leaf (no camera saw
  // foreground or background on all of it) within `reach` of the solid that every camera with it
  // in view sees partly through the robot's mask is unknown because of the arm: the arm's
  // shadow, left out too. Occupied leaves are never taken for shadow: some camera saw something.
  std::vector<Camera> cameras;
  std::vector<std::vector<uint8_t>> masks;
  double reach = 0.2;  // metres
  // The static occlusion octree the server ran with (null: none): a camera that may see part of a
  // leaf only through a static obstacle cannot free it either, so it does not speak against the
  // arm's shadow (a leaf the table hides from one camera and the arm from the others).
  const StaticOcclusion* statics = nullptr;
};

struct ObstacleCounts {
  uint64_t occupiedLeaves = 0, unknownLeaves = 0;  // kept as obstacles
  uint64_t filteredLeaves = 0;                     // left out by the self-filter (leaves or pieces)
  uint64_t splitLeaves = 0;                        // leaves or pieces split where they straddle the margin
  uint64_t shadowLeaves = 0;                       // of the filtered, those left out as the arm's shadow
  double shadowVolume = 0;                         // m^3
  double shadowDepth = 0;  // the furthest a left-out shadow leaf reaches from the solid (m): what it can hide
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
  // What the dynamic distance comes down by (0 without a self-filter).
  double margin() const { return margin_; }
  const ObstacleCounts& counts() const { return counts_; }

 private:
  std::vector<Box3> leaves_;
  Hierarchy tree_;
  double margin_ = 0;
  ObstacleCounts counts_;
};

}  // namespace hg
