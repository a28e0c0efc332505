#pragma once
// The distance queries' hierarchies as the distance kernel family reads them
// (kernels/distance/distance.h): the robot's triangles in the host hierarchy's Morton order,
// grouped `leafTriangles` to a leaf (the per-pose refit and the traversal's stack both shrink
// with the leaf count), the octree's obstacle hierarchy as it is (its leaf boxes are the
// obstacles), and the B-Reps' hierarchy with each face fanned into triangles.
#include <memory>
#include <vector>

#include "host/distance/distance_query.h"
#include "kernels/distance/distance.h"

namespace hg {

struct DistanceKernelScene {
  DistanceScene scene;
  std::vector<uint32_t> brepFace;  // per B-Rep triangle of the kernel: its face
  uint32_t leafTriangles = 0;

  // The exact pair of a result at pose q (double, the host's primitives): what the reported
  // distance must not exceed by more than the float rounding. Requires !r.none().
  ClosestPair closestPair(DistanceQuery& query, const std::vector<double>& q, const DistanceKernelResult& r) const;
};

// Either obstacle set may be null. leafTriangles: 1 to HG_DIST_MAX_LEAF_TRIANGLES.
DistanceKernelScene makeDistanceKernelScene(const RobotHierarchy& robot, const OctreeObstacles* octree,
                                            const BrepHierarchy* breps, uint32_t leafTriangles = 4);

// Poses as the kernel reads them: pose-major floats.
std::vector<float> packPoses(const std::vector<std::vector<double>>& poses);

}  // namespace hg
