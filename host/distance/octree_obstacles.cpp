#include "host/distance/octree_obstacles.h"

#include <numeric>

#include "host/distance/robot_hierarchy.h"

namespace hg {

namespace {

// The robot's solid at one pose: the distance of a point to its surface, and whether the point is
// inside. The mesh is a union of closed parts that may overlap (links, housings), so inside is
// tested per connected part by the parity of a ray's crossings: inside any part is inside.
class RobotSolid {
 public:
  RobotSolid(const RobotModel& robot, const std::vector<double>& q) : h_(robot, /*includeBase=*/true) {
    h_.setPose(q);
    const size_t nt = h_.triangleCount();
    std::vector<uint32_t> parent(h_.vertexCount());
    std::iota(parent.begin(), parent.end(), 0u);
    auto find = [&](uint32_t v) {
      while (parent[v] != v) v = parent[v] = parent[parent[v]];
      return v;
    };
    for (uint32_t t = 0; t < nt; ++t) {
      const auto& c = h_.corners(t);
      parent[find(c[1])] = find(c[0]);
      parent[find(c[2])] = find(c[0]);
    }
    std::vector<int> partOf(parent.size(), -1);
    for (uint32_t t = 0; t < nt; ++t) {
      const uint32_t root = find(h_.corners(t)[0]);
      if (partOf[root] < 0) {
        partOf[root] = int(parts_.size());
        parts_.push_back({emptyBox(), {}});
      }
      Part& p = parts_[partOf[root]];
      p.triangles.push_back(t);
      const Triangle3& tri = h_.triangle(t);
      for (const Vec3& v : tri.v) p.box = merge(p.box, {v, v});
    }
    bounds_ = h_.tree().empty() ? emptyBox() : h_.tree().nodes[h_.tree().root].box;
  }

  const Box3& bounds() const { return bounds_; }

  // The distance from p to the surface, exact below `cap`; any value >= cap when it is further.
  double surfaceDistance(const Vec3& p, double cap) const {
    double best = cap;
    if (!h_.tree().empty()) descend(h_.tree().root, p, best);
    return best;
  }

  bool inside(const Vec3& p) const {
    // A direction no face of an axis-aligned or DH-generated mesh lies along.
    const Vec3 dir = Vec3(0.8017, 0.4363, 0.4086).normalized();
    for (const Part& part : parts_) {
      if ((p.array() < part.box.lo.array()).any() || (p.array() > part.box.hi.array()).any()) continue;
      const Vec3 far = p + dir * (part.box.hi - part.box.lo).norm() * 2.0;
      uint32_t crossings = 0;
      Vec3 hit;
      for (uint32_t t : part.triangles) crossings += segmentHitsTriangle(p, far, h_.triangle(t), hit) ? 1 : 0;
      if (crossings % 2) return true;
    }
    return false;
  }

 private:
  struct Part {
    Box3 box;
    std::vector<uint32_t> triangles;
  };

  void descend(uint32_t n, const Vec3& p, double& best) const {
    const DistanceNode& node = h_.tree().nodes[n];
    if (pointBoxDistanceSquared(p, node.box) >= best * best) return;
    if (node.leaf()) {
      const Vec3 c = closestPointOnTriangle(p, h_.triangle(node.begin));
      best = std::min(best, (p - c).norm());
      return;
    }
    // Nearer child first, so the bound tightens early.
    uint32_t a = h_.tree().children[node.begin], b = h_.tree().children[node.begin + 1];
    if (pointBoxDistanceSquared(p, h_.tree().nodes[b].box) < pointBoxDistanceSquared(p, h_.tree().nodes[a].box))
      std::swap(a, b);
    descend(a, p, best);
    descend(b, p, best);
  }

  RobotHierarchy h_;
  std::vector<Part> parts_;
  Box3 bounds_;
};

struct Builder {
  const OctreeView& view;
  const RobotSolid* solid;
  double margin;
  std::vector<Box3>& leaves;
  Hierarchy& tree;
  ObstacleCounts& counts;
  double cellVolume;

  bool filtered(const Box3& b) const {
    if (!solid || boxBoxDistance(b, solid->bounds()) > margin) return false;
    const Vec3 c = 0.5 * (b.lo + b.hi);
    const double h = 0.5 * (b.hi - b.lo).norm();
    const double u = solid->surfaceDistance(c, h + margin + 1e-12);
    if (u + h <= margin) return true;                // within the margin of the surface, inside or out
    return u >= h - margin && solid->inside(c);      // deep enough inside the solid
  }

  // The node's index in `tree`, or -1 when nothing below it is an obstacle.
  int64_t walk(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z) {
    const OctNode node = view.node(n);
    if (node.firstChild == 0) {
      if (node.state == OctState::Free) return -1;
      const Box3 b = view.box(d, x, y, z);
      if (filtered(b)) {
        ++counts.filteredLeaves;
        counts.filteredVolume += cellVolume / double(uint64_t(1) << (3 * d));
        return -1;
      }
      ++(node.state == OctState::Unknown ? counts.unknownLeaves : counts.occupiedLeaves);
      DistanceNode leaf;
      leaf.box = b;
      leaf.begin = uint32_t(leaves.size());
      leaves.push_back(b);
      tree.nodes.push_back(leaf);
      return int64_t(tree.nodes.size() - 1);
    }
    uint32_t kids[8];
    uint32_t k = 0;
    for (uint32_t i = 0; i < 8; ++i) {
      const int64_t c = walk(node.firstChild + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2));
      if (c >= 0) kids[k++] = uint32_t(c);
    }
    if (k == 0) return -1;
    if (k == 1) return kids[0];
    DistanceNode inner;
    inner.box = emptyBox();
    inner.begin = uint32_t(tree.children.size());
    inner.count = k;
    for (uint32_t i = 0; i < k; ++i) {
      tree.children.push_back(kids[i]);
      inner.box = merge(inner.box, tree.nodes[kids[i]].box);
    }
    tree.nodes.push_back(inner);
    return int64_t(tree.nodes.size() - 1);
  }
};

}  // namespace

OctreeObstacles::OctreeObstacles(const OctreeView& octree, const SelfFilter& filter) {
  if (octree.words().empty()) return;
  std::unique_ptr<RobotSolid> solid;
  const Vec3 cell = octree.root().hi - octree.root().lo;
  if (filter.robot) {
    margin_ = filter.margin >= 0 ? filter.margin : (cell / double(1u << octree.maxDepth())).norm();
    solid = std::make_unique<RobotSolid>(*filter.robot, filter.q);
  }
  Builder b{octree, solid.get(), margin_, leaves_, tree_, counts_, cell.prod()};
  const int64_t root = b.walk(0, 0, 0, 0, 0);
  if (root < 0) {
    tree_ = {};
  } else {
    tree_.root = uint32_t(root);
  }
  counts_.nodes = tree_.nodes.size();
}

}  // namespace hg
