#pragma once
// The robot's hierarchy for distance queries (paper 000 section 2.3): boxes over the model
// triangles of the movable links (the fixed base is left out, as in the paper), one triangle per
// leaf, rebuilt for every queried pose.
//
// The paper classifies the triangles by Morton code and merges them bottom-up. A link is rigid,
// so the order of its triangles' Morton codes in the link's own frame does not change with the
// pose: each link's triangles are sorted once, merged bottom-up pairwise, and the links' subtrees
// are merged pairwise along the chain. Per pose only the vertices are transformed and the boxes
// refit, children before parents (the paper's incremental rebuild), which keeps the rebuild to
// a few microseconds.
#include <vector>

#include "host/distance/hierarchy.h"
#include "host/robot/robot.h"

namespace hg {

class RobotHierarchy {
 public:
  // includeBase: the fixed base too (the self-filter's volume is the whole robot, as its masks).
  explicit RobotHierarchy(const RobotModel& robot, bool includeBase = false);

  // Transforms the movable links to pose q and refits every box. Throws InputError for a q of
  // the wrong size.
  void setPose(const std::vector<double>& q);

  const Hierarchy& tree() const { return tree_; }
  const Triangle3& triangle(uint32_t i) const { return world_[i]; }
  // Triangle i's separating axes at the current pose, made on first use after setPose.
  const TriangleAxes& axes(uint32_t i) const {
    if (!axesValid_[i]) {
      axes_[i] = TriangleAxes(world_[i]);
      axesValid_[i] = 1;
    }
    return axes_[i];
  }
  size_t triangleCount() const { return world_.size(); }
  uint32_t linkOf(uint32_t triangle) const { return link_[triangle]; }
  // Triangle i's vertex indices (shared vertices share an index: the mesh's connectivity).
  const std::array<uint32_t, 3>& corners(uint32_t i) const { return corner_[i]; }
  size_t vertexCount() const { return local_.size(); }
  // Vertex i in its link's frame, and that link.
  const Eigen::Vector3d& localVertex(uint32_t i) const { return local_[i]; }
  uint32_t vertexLink(uint32_t i) const { return vertexLink_[i]; }
  const RobotModel& model() const { return *robot_; }

 private:
  const RobotModel* robot_;
  std::vector<uint32_t> link_;                       // per triangle (sorted order)
  std::vector<std::array<uint32_t, 3>> corner_;      // per triangle: indices into vertices_
  std::vector<Eigen::Vector3d> local_;                // vertices in their link's frame
  std::vector<uint32_t> vertexLink_;
  std::vector<Eigen::Vector3d> vertices_;             // in the world, at the current pose
  std::vector<Triangle3> world_;
  mutable std::vector<TriangleAxes> axes_;
  mutable std::vector<uint8_t> axesValid_;
  Hierarchy tree_;
};

// 30-bit Morton code of a point in box b (10 bits per axis), the classification of the
// bottom-up builds.
uint32_t mortonCode(const Vec3& p, const Box3& b);

// Merges the nodes `level` of h pairwise, bottom-up, until one is left, and returns it (an odd
// node out moves up a level unchanged).
uint32_t mergeBottomUp(BuildTree& h, std::vector<uint32_t> level);

}  // namespace hg
