#include "host/distance/robot_hierarchy.h"

#include <algorithm>
#include <numeric>

#include "engine/error.h"

namespace hg {

namespace {

uint32_t spread10(uint32_t v) {
  v &= 0x3FFu;
  v = (v | (v << 16)) & 0x030000FFu;
  v = (v | (v << 8)) & 0x0300F00Fu;
  v = (v | (v << 4)) & 0x030C30C3u;
  v = (v | (v << 2)) & 0x09249249u;
  return v;
}

}  // namespace

uint32_t mergeBottomUp(BuildTree& h, std::vector<uint32_t> level) {
  while (level.size() > 1) {
    std::vector<uint32_t> up;
    for (size_t i = 0; i + 1 < level.size(); i += 2) {
      BuildNode n;
      n.begin = uint32_t(h.children.size());
      n.count = 2;
      h.children.push_back(level[i]);
      h.children.push_back(level[i + 1]);
      up.push_back(uint32_t(h.nodes.size()));
      h.nodes.push_back(n);
    }
    if (level.size() % 2) up.push_back(level.back());
    level = std::move(up);
  }
  return level.front();
}

uint32_t mortonCode(const Vec3& p, const Box3& b) {
  uint32_t code = 0;
  for (int a = 0; a < 3; ++a) {
    const double ext = b.hi[a] - b.lo[a];
    const double u = ext > 0 ? (p[a] - b.lo[a]) / ext : 0.0;
    const uint32_t q = uint32_t(std::clamp(u * 1024.0, 0.0, 1023.0));
    code |= spread10(q) << a;
  }
  return code;
}

RobotHierarchy::RobotHierarchy(const RobotModel& robot, bool includeBase) : robot_(&robot) {
  BuildTree build;
  std::vector<uint32_t> linkRoots;
  for (size_t l = includeBase ? 0 : 1; l < robot.links.size() && l <= robot.dof(); ++l) {
    const TriangleMesh& m = robot.links[l];
    if (m.triangles.empty()) continue;
    const uint32_t vbase = uint32_t(local_.size());
    Box3 bounds = emptyBox();
    for (const auto& v : m.vertices) {
      local_.push_back(v.cast<double>());
      vertexLink_.push_back(uint32_t(l));
      bounds.lo = bounds.lo.cwiseMin(local_.back());
      bounds.hi = bounds.hi.cwiseMax(local_.back());
    }
    std::vector<std::pair<uint32_t, uint32_t>> order;  // (Morton code of the centroid, triangle)
    for (uint32_t t = 0; t < m.triangles.size(); ++t) {
      const auto& tri = m.triangles[t];
      const Vec3 c = (local_[vbase + tri[0]] + local_[vbase + tri[1]] + local_[vbase + tri[2]]) / 3.0;
      order.emplace_back(mortonCode(c, bounds), t);
    }
    std::stable_sort(order.begin(), order.end());
    std::vector<uint32_t> leaves;
    for (const auto& [code, t] : order) {
      const auto& tri = m.triangles[t];
      BuildNode n;
      n.begin = uint32_t(corner_.size());
      corner_.push_back({vbase + tri[0], vbase + tri[1], vbase + tri[2]});
      link_.push_back(uint32_t(l));
      leaves.push_back(uint32_t(build.nodes.size()));
      build.nodes.push_back(n);
    }
    linkRoots.push_back(mergeBottomUp(build, std::move(leaves)));
  }
  if (!linkRoots.empty()) build.root = mergeBottomUp(build, std::move(linkRoots));
  tree_ = Hierarchy::pack(build);
  vertices_.resize(local_.size());
  world_.resize(corner_.size());
  axes_.assign(corner_.size(), TriangleAxes(Triangle3{}));
  axesValid_.assign(corner_.size(), 0);
}

void RobotHierarchy::setPose(const std::vector<double>& q) {
  const std::vector<Eigen::Isometry3d> f = robot_->frames(q);
  for (size_t i = 0; i < local_.size(); ++i) vertices_[i] = f[vertexLink_[i]] * local_[i];
  for (DistanceNode& n : tree_.nodes) {
    if (!n.leaf()) continue;
    Triangle3& t = world_[n.begin];
    const auto& c = corner_[n.begin];
    for (int k = 0; k < 3; ++k) t.v[k] = vertices_[c[k]];
    n.setBox({t.v[0].cwiseMin(t.v[1]).cwiseMin(t.v[2]), t.v[0].cwiseMax(t.v[1]).cwiseMax(t.v[2])});
  }
  tree_.refit();
  std::fill(axesValid_.begin(), axesValid_.end(), uint8_t(0));
}

}  // namespace hg
