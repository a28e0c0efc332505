#pragma once
// FCL 0.7 (Debian's libfcl-dev, built with OctoMap) as the distance queries' peer, the library a
// user of this field would pick instead: the robot's movable links as OBBRSS meshes (built once
// in each link's frame, posed by transform), the obstacle leaves of an OctreeObstacles as an
// fcl::OcTree, and the B-Rep faces as one OBBRSS mesh. OctoMap needs cubic cells on a grid through
// the origin and hullgraph's finest cells may be flat, so (as the .bt export) an OctoMap voxel of
// the finest x size is occupied where it touches an obstacle leaf: FCL sees a superset of the
// obstacles, at most one voxel diagonal nearer.
#include <memory>
#include <vector>

#include "host/distance/brep_hierarchy.h"
#include "host/distance/octree_obstacles.h"
#include "host/robot/robot.h"

namespace hg {

class FclPeer {
 public:
  FclPeer(const RobotModel& robot, const OctreeObstacles* octree, const BrepHierarchy* breps, double resolution);
  ~FclPeer();
  FclPeer(const FclPeer&) = delete;
  FclPeer& operator=(const FclPeer&) = delete;

  struct Result {
    double distance = std::numeric_limits<double>::infinity();  // FCL's, 0 or negative in contact
    Vec3 a = Vec3::Zero(), b = Vec3::Zero();                     // its nearest points
  };
  // The minimum over the links of FCL's distance to the octree and to the B-Reps.
  Result distance(const std::vector<double>& q) const;
  // Whether some link touches the octree's voxels or the B-Reps' faces (FCL's collision test: a
  // link wholly inside a B-Rep box is not found, as with any mesh pair in FCL).
  bool collides(const std::vector<double>& q) const;
  size_t voxels() const { return voxels_; }

 private:
  // fn(link, obstacle) for every movable link at q against the octree and the B-Reps, until it
  // returns false.
  template <class Fn>
  void forEachPair(const std::vector<double>& q, Fn&& fn) const;
  struct Impl;
  std::unique_ptr<Impl> impl_;
  size_t voxels_ = 0;
};

}  // namespace hg
