#include "host/distance/octree_obstacles.h"

#include <cmath>
#include <limits>
#include <numeric>

#include "engine/error.h"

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
    bounds_ = h_.tree().empty() ? emptyBox() : h_.tree().nodes[Hierarchy::root].box();
  }

  const Box3& bounds() const { return bounds_; }

  // The distance from p to the surface, exact below `cap`; any value >= cap when it is further.
  double surfaceDistance(const Vec3& p, double cap) const {
    double best = cap;
    if (!h_.tree().empty()) descend(Hierarchy::root, p, best);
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
    if (pointBoxDistanceSquared(p, node.box()) >= best * best) return;
    if (node.leaf()) {
      const Vec3 c = closestPointOnTriangle(p, h_.triangle(node.begin));
      best = std::min(best, (p - c).norm());
      return;
    }
    // Nearer child first, so the bound tightens early.
    uint32_t a = node.begin, b = node.begin + 1;
    if (pointBoxDistanceSquared(p, h_.tree().nodes[b].box()) < pointBoxDistanceSquared(p, h_.tree().nodes[a].box()))
      std::swap(a, b);
    descend(a, p, best);
    descend(b, p, best);
  }

  RobotHierarchy h_;
  std::vector<Part> parts_;
  Box3 bounds_;
};

// The robot's masks per camera with summed-area tables, so that "is this rectangle all robot"
// costs four reads.
class ArmShadow {
 public:
  ArmShadow(const std::vector<Camera>& cameras, const std::vector<std::vector<uint8_t>>& masks,
            const StaticOcclusion* statics)
      : cameras_(cameras), statics_(statics) {
    if (statics && statics->cameraCount() != cameras.size())
      throw InputError("self-filter: a static occlusion octree for " + std::to_string(statics->cameraCount()) +
                       " cameras, not " + std::to_string(cameras.size()));
    if (cameras.size() != masks.size())
      throw InputError("self-filter: " + std::to_string(masks.size()) + " robot masks for " +
                       std::to_string(cameras.size()) + " cameras");
    for (size_t c = 0; c < cameras.size(); ++c) {
      const uint32_t w = cameras[c].width, h = cameras[c].height;
      if (masks[c].size() != size_t(w) * h)
        throw InputError("self-filter: camera " + cameras[c].name + "'s robot mask has " + std::to_string(masks[c].size()) +
                         " pixels, not " + std::to_string(size_t(w) * h));
      std::vector<uint32_t> sat(size_t(w + 1) * (h + 1), 0);
      for (uint32_t y = 0; y < h; ++y) {
        uint32_t row = 0;
        for (uint32_t x = 0; x < w; ++x) {
          row += masks[c][size_t(y) * w + x] ? 1 : 0;
          sat[size_t(y + 1) * (w + 1) + x + 1] = sat[size_t(y) * (w + 1) + x + 1] + row;
        }
      }
      sat_.push_back(std::move(sat));
    }
  }

  // Whether every camera with all of b in view has a robot pixel where the server's check of b
  // looks (the quadtree cells over b's footprint, the bounding rectangle of its corners'
  // projections), and some camera has: then no camera could judge all of b past the arm (one
  // with b partly out of view cannot judge it at all). A corner behind a camera makes b count as
  // seen (kept).
  bool hides(const Box3& b) const {
    bool seen = false;
    const uint32_t behindStatics = statics_ ? statics_->partialIn(b) : 0;
    for (size_t c = 0; c < cameras_.size(); ++c) {
      const Camera& cam = cameras_[c];
      double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
      for (int k = 0; k < 8; ++k) {
        const Vec3 p(k & 1 ? b.hi.x() : b.lo.x(), k & 2 ? b.hi.y() : b.lo.y(), k & 4 ? b.hi.z() : b.lo.z());
        Eigen::Vector2d px;
        if (!cam.project(p, px)) return false;
        x0 = std::min(x0, px.x()), x1 = std::max(x1, px.x()), y0 = std::min(y0, px.y()), y1 = std::max(y1, px.y());
      }
      // Pixel i covers [i - 0.5, i + 0.5), grown by 1/64 as the server's projection grows it
      // (HG_OCT_C_LO / HG_OCT_C_HI in kernels/octree/octree_core.h): a corner a hair short of a
      // pixel's edge touches that pixel there too, and a robot pixel it alone reads makes its
      // vote undecided.
      const int64_t w = cam.width, h = cam.height;
      const double lo = 0.5 - 1.0 / 64, hi = 0.5 + 1.0 / 64;
      const int64_t ix0 = std::max<int64_t>(0, int64_t(std::floor(x0 + lo))), ix1 = std::min(w - 1, int64_t(std::floor(x1 + hi)));
      const int64_t iy0 = std::max<int64_t>(0, int64_t(std::floor(y0 + lo))), iy1 = std::min(h - 1, int64_t(std::floor(y1 + hi)));
      if (ix0 > ix1 || iy0 > iy1) continue;  // out of this camera's view
      // Partly out of view: the server does not let this camera free b either (it cannot see
      // all of it), so it does not speak against the arm's shadow.
      if (std::floor(x0 + lo) < 0 || std::floor(x1 + hi) > double(w - 1) || std::floor(y0 + lo) < 0 ||
          std::floor(y1 + hi) > double(h - 1))
        continue;
      // The server reads the robot's quadtree at cells as large as the footprint (up to 2 x 2
      // of them): a robot pixel anywhere in those cells makes its vote undecided. The same cells
      // here, aligned to the smallest power of two covering the footprint.
      int64_t cellSide = 1;
      while (cellSide < std::max(ix1 - ix0 + 1, iy1 - iy0 + 1)) cellSide *= 2;
      const int64_t cx0 = ix0 / cellSide * cellSide, cy0 = iy0 / cellSide * cellSide;
      const int64_t cx1 = std::min(w - 1, (ix1 / cellSide + 1) * cellSide - 1);
      const int64_t cy1 = std::min(h - 1, (iy1 / cellSide + 1) * cellSide - 1);
      const auto& s = sat_[c];
      auto at = [&](int64_t x, int64_t y) { return int64_t(s[size_t(y) * (w + 1) + x]); };
      const int64_t robot = at(cx1 + 1, cy1 + 1) - at(cx0, cy1 + 1) - at(cx1 + 1, cy0) + at(cx0, cy0);
      if (robot == 0) {
        if ((behindStatics >> c) & 1u) continue;  // cannot free it past the static obstacle either
        return false;
      }
      seen = true;
    }
    return seen;
  }

 private:
  const std::vector<Camera>& cameras_;
  const StaticOcclusion* statics_;
  std::vector<std::vector<uint32_t>> sat_;
};

struct Builder {
  const OctreeView& view;
  const RobotSolid* solid;
  const ArmShadow* shadow;
  double margin, reach;
  std::vector<Box3>& leaves;
  BuildTree& tree;
  ObstacleCounts& counts;
  double cellVolume;

  // Whether all of b lies within the margin of the robot's solid (left out), part of it does
  // (split further), or none of it does (kept whole).
  enum class Near { None, Part, All, Shadow };
  Near near(const Box3& b, OctState state, double& reachOut) const {
    const double far = std::max(margin, shadow ? reach : 0.0);
    if (!solid || boxBoxDistance(b, solid->bounds()) > far) return Near::None;
    const Vec3 c = 0.5 * (b.lo + b.hi);
    const double h = 0.5 * (b.hi - b.lo).norm();
    const double u = solid->surfaceDistance(c, h + far + 1e-12);
    if (u + h <= margin) return Near::All;  // within the margin of the surface, inside or out
    const bool in = solid->inside(c);
    if (in && u >= h - margin) return Near::All;  // deep enough inside the solid
    if (shadow && state == OctState::Unknown && u - h <= reach && shadow->hides(b)) {
      reachOut = u + h;
      return Near::Shadow;
    }
    // The box reaches within the margin of the surface (or holds part of the solid), but not all.
    return (u - h <= margin || in) ? Near::Part : Near::None;
  }

  // An obstacle leaf of the octree (or a piece of one): kept, left out, or, where it straddles the
  // margin's boundary, split in octants down to the finest depth so that only the pieces wholly
  // within the margin are left out (a coarse unknown leaf inside the arm that pokes out of it
  // would otherwise touch the robot wherever it is). The pieces keep the leaf's state.
  int64_t obstacle(const Box3& b, uint32_t d, OctState state) {
    double shadowReach = 0;
    const Near n = near(b, state, shadowReach);
    if (n == Near::All || n == Near::Shadow) {
      const double volume = cellVolume / double(uint64_t(1) << (3 * d));
      ++counts.filteredLeaves;
      counts.filteredVolume += volume;
      if (n == Near::Shadow) {
        ++counts.shadowLeaves;
        counts.shadowVolume += volume;
        counts.shadowDepth = std::max(counts.shadowDepth, shadowReach);
      }
      return -1;
    }
    if (n == Near::Part && d < view.maxDepth()) {
      uint32_t kids[8];
      uint32_t k = 0;
      for (uint32_t i = 0; i < 8; ++i) {
        const int64_t c = obstacle(octant(b, i), d + 1, state);
        if (c >= 0) kids[k++] = uint32_t(c);
      }
      ++counts.splitLeaves;
      return inner(kids, k);
    }
    ++(state == OctState::Unknown ? counts.unknownLeaves : counts.occupiedLeaves);
    BuildNode leaf;
    leaf.box = b;
    leaf.begin = uint32_t(leaves.size());
    leaves.push_back(b);
    tree.nodes.push_back(leaf);
    return int64_t(tree.nodes.size() - 1);
  }

  int64_t inner(const uint32_t* kids, uint32_t k) {
    if (k == 0) return -1;
    if (k == 1) return kids[0];
    BuildNode node;
    node.box = emptyBox();
    node.begin = uint32_t(tree.children.size());
    node.count = k;
    for (uint32_t i = 0; i < k; ++i) {
      tree.children.push_back(kids[i]);
      node.box = merge(node.box, tree.nodes[kids[i]].box);
    }
    tree.nodes.push_back(node);
    return int64_t(tree.nodes.size() - 1);
  }

  // The node's index in `tree`, or -1 when nothing below it is an obstacle.
  int64_t walk(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z) {
    const OctNode node = view.node(n);
    if (node.firstChild == 0) return node.state == OctState::Free ? -1 : obstacle(view.box(d, x, y, z), d, node.state);
    uint32_t kids[8];
    uint32_t k = 0;
    for (uint32_t i = 0; i < 8; ++i) {
      const int64_t c = walk(node.firstChild + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2));
      if (c >= 0) kids[k++] = uint32_t(c);
    }
    return inner(kids, k);
  }
};

}  // namespace

OctreeObstacles::OctreeObstacles(const OctreeView& octree, const SelfFilter& filter) {
  if (octree.words().empty()) return;
  std::unique_ptr<RobotSolid> solid;
  std::unique_ptr<ArmShadow> shadow;
  const Vec3 cell = octree.root().hi - octree.root().lo;
  if (filter.robot) {
    margin_ = filter.margin >= 0 ? filter.margin : (cell / double(1u << octree.maxDepth())).norm();
    solid = std::make_unique<RobotSolid>(*filter.robot, filter.q);
    if (!filter.masks.empty()) shadow = std::make_unique<ArmShadow>(filter.cameras, filter.masks, filter.statics);
  }
  BuildTree build;
  Builder b{octree, solid.get(), shadow.get(), margin_, filter.reach, leaves_, build, counts_, cell.prod()};
  const int64_t root = b.walk(0, 0, 0, 0, 0);
  if (root >= 0) {
    build.root = uint32_t(root);
    tree_ = Hierarchy::pack(build);
  }
  counts_.nodes = tree_.nodes.size();
}

}  // namespace hg
