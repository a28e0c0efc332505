#pragma once
// The static B-Reps' hierarchy (paper 000 section 2.3), built once: one leaf per planar face (its
// convex polygon, fanned into triangles for the exact distance), split top-down. At each node
// the faces are sorted along each axis by their boxes' centres; every split between neighbours
// is a candidate, and the paper's rule takes the one whose two children's boxes intersect in the
// least volume. The surface-area heuristic (SAH) is the usual alternative and is offered beside
// it for comparison.
#include <string>
#include <vector>

#include "host/distance/hierarchy.h"
#include "host/io/mesh_io.h"

namespace hg {

enum class SplitRule { MinOverlap, Sah };

struct BrepFace {
  std::vector<Triangle3> fan;
  Box3 box;
  Vec3 normal = Vec3::Zero();  // unit, from the fan's largest triangle; zero for a degenerate face
  double offset = 0;           // normal . x on the plane
  uint32_t obstacle = 0, face = 0;  // which obstacle and which of its faces
};

class BrepHierarchy {
 public:
  // Faces with fewer than three vertices are skipped; a degenerate (zero-area) face stays, as
  // the segment or point it is.
  explicit BrepHierarchy(const std::vector<PolygonMesh>& obstacles, SplitRule rule = SplitRule::MinOverlap);

  const Hierarchy& tree() const { return tree_; }
  const BrepFace& face(uint32_t i) const { return faces_[i]; }
  size_t faceCount() const { return faces_.size(); }
  const std::vector<std::string>& names() const { return names_; }
  // The summed volume of all inner nodes' children's pairwise box intersections: what the
  // paper's rule minimises (reported beside SAH's).
  double overlapVolume() const;

 private:
  uint32_t build(BuildTree& tree, std::vector<uint32_t>& faces, size_t lo, size_t hi, SplitRule rule);
  std::vector<BrepFace> faces_;
  std::vector<std::string> names_;
  Hierarchy tree_;
};

// The exact distance between a triangle and a face (its fan's closest triangle).
// `bound`: as triangleTriangle's.
ClosestPair triangleFace(const Triangle3& t, const BrepFace& f, double bound = std::numeric_limits<double>::infinity());
// A cheap lower bound of it: the triangle's distance from the face's plane, the face's box's from
// the triangle's, and `lb`.
double triangleFaceBound(const Triangle3& t, const BrepFace& f, double lb);

}  // namespace hg
