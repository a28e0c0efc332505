#include "host/distance/brep_hierarchy.h"

#include <algorithm>
#include <numeric>

namespace hg {

namespace {

double volume(const Box3& b) {
  const Vec3 e = (b.hi - b.lo).cwiseMax(0.0);
  return e.prod();
}
double area(const Box3& b) {
  const Vec3 e = (b.hi - b.lo).cwiseMax(0.0);
  return 2 * (e.x() * e.y() + e.y() * e.z() + e.z() * e.x());
}
Box3 intersection(const Box3& x, const Box3& y) { return {x.lo.cwiseMax(y.lo), x.hi.cwiseMin(y.hi)}; }

}  // namespace

ClosestPair triangleFace(const Triangle3& t, const BrepFace& f, double bound) {
  ClosestPair best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const Triangle3& s : f.fan) {
    const ClosestPair c = triangleTriangle(t, s, std::min(bound, best.distance));
    if (c.distance < best.distance) best = c;
    if (best.distance == 0) break;
  }
  return best;
}

double triangleFaceBound(const Triangle3& t, const BrepFace& f, double lb) {
  lb = std::max(lb, trianglePlaneBound(t, f.box));
  if (f.normal.isZero()) return lb;
  const double d0 = f.normal.dot(t.v[0]) - f.offset, d1 = f.normal.dot(t.v[1]) - f.offset,
               d2 = f.normal.dot(t.v[2]) - f.offset;
  double gap = 0;
  if (d0 > 0 && d1 > 0 && d2 > 0) gap = std::min({d0, d1, d2});
  if (d0 < 0 && d1 < 0 && d2 < 0) gap = -std::max({d0, d1, d2});
  return std::max(lb, gap * (1 - 1e-12));  // rounded down, as trianglePlaneBound
}

BrepHierarchy::BrepHierarchy(const std::vector<PolygonMesh>& obstacles, SplitRule rule) {
  for (uint32_t o = 0; o < obstacles.size(); ++o) {
    const PolygonMesh& m = obstacles[o];
    names_.push_back(m.name);
    for (uint32_t fi = 0; fi < m.faces.size(); ++fi) {
      const auto& poly = m.faces[fi];
      if (poly.size() < 3) continue;
      BrepFace f;
      f.obstacle = o;
      f.face = fi;
      f.box = emptyBox();
      for (uint32_t v : poly) f.box = merge(f.box, {m.vertices[v], m.vertices[v]});
      double largest = 0;
      for (size_t k = 1; k + 1 < poly.size(); ++k) {
        const Triangle3 t{{m.vertices[poly[0]], m.vertices[poly[k]], m.vertices[poly[k + 1]]}};
        f.fan.push_back(t);
        const Vec3 n = (t.v[1] - t.v[0]).cross(t.v[2] - t.v[0]);
        if (n.norm() > largest) {
          largest = n.norm();
          f.normal = n / largest;
          f.offset = f.normal.dot(t.v[0]);
        }
      }
      // A face that is not planar has no plane to bound by.
      for (uint32_t v : poly)
        if (std::abs(f.normal.dot(m.vertices[v]) - f.offset) > 1e-9) f.normal = Vec3::Zero();
      faces_.push_back(std::move(f));
    }
  }
  if (faces_.empty()) return;
  std::vector<uint32_t> order(faces_.size());
  std::iota(order.begin(), order.end(), 0u);
  BuildTree t;
  t.root = build(t, order, 0, order.size(), rule);
  tree_ = Hierarchy::pack(t);
}

uint32_t BrepHierarchy::build(BuildTree& tree, std::vector<uint32_t>& faces, size_t lo, size_t hi, SplitRule rule) {
  BuildNode node;
  node.box = emptyBox();
  for (size_t i = lo; i < hi; ++i) node.box = merge(node.box, faces_[faces[i]].box);
  const uint32_t self = uint32_t(tree.nodes.size());
  tree.nodes.push_back(node);
  if (hi - lo == 1) {
    tree.nodes[self].begin = faces[lo];
    return self;
  }
  // Every axis, every split between neighbours in centre order: prefix and suffix boxes give
  // each candidate's two children in O(n) after the sort.
  const size_t n = hi - lo;
  double bestCost = std::numeric_limits<double>::infinity();
  size_t bestSplit = n / 2;
  std::vector<uint32_t> sorted(faces.begin() + lo, faces.begin() + hi), bestOrder;
  std::vector<Box3> prefix(n), suffix(n);
  for (int axis = 0; axis < 3; ++axis) {
    std::stable_sort(sorted.begin(), sorted.end(), [&](uint32_t x, uint32_t y) {
      return faces_[x].box.lo[axis] + faces_[x].box.hi[axis] < faces_[y].box.lo[axis] + faces_[y].box.hi[axis];
    });
    prefix[0] = faces_[sorted[0]].box;
    for (size_t i = 1; i < n; ++i) prefix[i] = merge(prefix[i - 1], faces_[sorted[i]].box);
    suffix[n - 1] = faces_[sorted[n - 1]].box;
    for (size_t i = n - 1; i-- > 0;) suffix[i] = merge(suffix[i + 1], faces_[sorted[i]].box);
    for (size_t k = 1; k < n; ++k) {
      const Box3 &l = prefix[k - 1], &r = suffix[k];
      const double cost = rule == SplitRule::MinOverlap ? volume(intersection(l, r))
                                                        : area(l) * double(k) + area(r) * double(n - k);
      // Ties (flat faces overlap in zero volume everywhere) go to the more balanced split.
      const double balance = std::abs(double(k) - double(n) / 2);
      const double bestBalance = std::abs(double(bestSplit) - double(n) / 2);
      if (cost < bestCost || (cost == bestCost && balance < bestBalance)) {
        bestCost = cost;
        bestSplit = k;
        bestOrder = sorted;
      }
    }
  }
  std::copy(bestOrder.begin(), bestOrder.end(), faces.begin() + lo);
  const uint32_t left = build(tree, faces, lo, lo + bestSplit, rule);
  const uint32_t right = build(tree, faces, lo + bestSplit, hi, rule);
  tree.nodes[self].begin = uint32_t(tree.children.size());
  tree.nodes[self].count = 2;
  tree.children.push_back(left);
  tree.children.push_back(right);
  return self;
}

double BrepHierarchy::overlapVolume() const {
  double v = 0;
  for (const DistanceNode& n : tree_.nodes)
    if (!n.leaf())
      v += volume(intersection(tree_.nodes[n.begin].box(), tree_.nodes[n.begin + 1].box()));
  return v;
}

}  // namespace hg
