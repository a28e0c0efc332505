#include "host/distance/distance_kernel_scene.h"

#include <algorithm>
#include <cmath>

#include "engine/error.h"

namespace hg {

namespace {

double largestCoordinate(const DistanceNode& n) {
  double m = 0;
  for (int i = 0; i < 3; ++i) m = std::max({m, std::abs(double(n.lo[i])), std::abs(double(n.hi[i]))});
  return std::isfinite(m) ? m : 0.0;
}

}  // namespace

DistanceKernelScene makeDistanceKernelScene(const RobotHierarchy& robot, const OctreeObstacles* octree,
                                            const BrepHierarchy* breps, uint32_t leafTriangles) {
  if (leafTriangles == 0 || leafTriangles > HG_DIST_MAX_LEAF_TRIANGLES)
    throw InputError("distance kernel: a robot leaf holds 1 to 4 triangles, not " + std::to_string(leafTriangles));
  DistanceKernelScene out;
  out.leafTriangles = leafTriangles;
  const RobotModel& model = robot.model();

  DistanceRobotData r;
  for (const DhJoint& j : model.joints)
    r.joints.push_back({float(j.a), float(j.d), float(std::cos(j.alpha)), float(std::sin(j.alpha)), float(j.thetaOffset)});
  for (int i = 0; i < 3; ++i) {
    for (int k = 0; k < 3; ++k) r.base[4 * i + k] = float(model.base.linear()(i, k));
    r.base[4 * i + 3] = float(model.base.translation()[i]);
  }
  for (uint32_t v = 0; v < robot.vertexCount(); ++v) {
    const Eigen::Vector3d& p = robot.localVertex(v);
    r.vertices.push_back({float(p.x()), float(p.y()), float(p.z()), robot.vertexLink(v)});
  }
  for (uint32_t t = 0; t < robot.triangleCount(); ++t) r.triangles.push_back(robot.corners(t));

  // Leaves: runs of up to leafTriangles consecutive triangles of one link (the host's order is
  // Morton order within each link), merged bottom-up per link, then the links along the chain.
  BuildTree build;
  std::vector<std::pair<uint32_t, uint32_t>> leaves;  // (first triangle, count) per leaf primitive
  std::vector<uint32_t> linkRoots;
  for (uint32_t t = 0; t < robot.triangleCount();) {
    const uint32_t link = robot.linkOf(t);
    std::vector<uint32_t> level;
    while (t < robot.triangleCount() && robot.linkOf(t) == link) {
      uint32_t n = 0;
      while (n < leafTriangles && t + n < robot.triangleCount() && robot.linkOf(t + n) == link) ++n;
      BuildNode leaf;
      leaf.begin = uint32_t(leaves.size());
      leaves.emplace_back(t, n);
      level.push_back(uint32_t(build.nodes.size()));
      build.nodes.push_back(leaf);
      t += n;
    }
    linkRoots.push_back(mergeBottomUp(build, std::move(level)));
  }
  if (!linkRoots.empty()) {
    build.root = mergeBottomUp(build, std::move(linkRoots));
    for (BuildNode& n : build.nodes) n.box = {Vec3::Zero(), Vec3::Zero()};
    const Hierarchy packed = Hierarchy::pack(build);
    for (const DistanceNode& n : packed.nodes)
      r.nodes.push_back(n.leaf() ? std::array<uint32_t, 2>{leaves[n.begin].first, HG_DIST_LEAF | leaves[n.begin].second}
                                 : std::array<uint32_t, 2>{n.begin, n.count});
  }

  DistanceObstacleData o;
  auto addTree = [&](const Hierarchy& h, auto&& leafWords) {
    const uint32_t base = uint32_t(o.nodes.size());
    for (const DistanceNode& n : h.nodes) {
      DistanceObstacleNode k;
      std::copy(n.lo, n.lo + 3, k.lo);
      std::copy(n.hi, n.hi + 3, k.hi);
      if (n.leaf()) {
        leafWords(n, k);
      } else {
        k.first = base + n.begin;
        k.info = n.count;
      }
      o.nodes.push_back(k);
    }
    if (!h.empty()) o.extent = std::max(o.extent, largestCoordinate(h.nodes[0]));
  };
  if (octree && !octree->tree().empty()) {
    o.octree = true;
    o.octreeOffset = float(octree->margin());
    addTree(octree->tree(), [](const DistanceNode&, DistanceObstacleNode& k) {
      k.first = 0;
      k.info = HG_DIST_LEAF;
    });
  }
  if (breps && !breps->tree().empty()) {
    o.breps = true;
    o.brepRoot = uint32_t(o.nodes.size());
    addTree(breps->tree(), [&](const DistanceNode& n, DistanceObstacleNode& k) {
      const BrepFace& f = breps->face(n.begin);
      k.first = uint32_t(o.brepTriangles.size());
      k.info = HG_DIST_LEAF | HG_DIST_BREP | uint32_t(f.fan.size());
      for (const Triangle3& t : f.fan) {
        std::array<float, 9> w;
        for (int v = 0; v < 3; ++v)
          for (int i = 0; i < 3; ++i) w[3 * v + i] = float(t.v[v][i]);
        o.brepTriangles.push_back(w);
        out.brepFace.push_back(n.begin);
      }
    });
  }
  out.scene = packDistanceScene(r, o);
  return out;
}

ClosestPair DistanceKernelScene::closestPair(DistanceQuery& query, const std::vector<double>& q,
                                             const DistanceKernelResult& r) const {
  query.setPose(q);
  const Triangle3& t = query.robot().triangle(r.robotTriangle);
  if (r.brep()) {
    const BrepFace& f = query.breps()->face(brepFace[r.obstacleIndex()]);
    // The kernel names one triangle of the face's fan: that triangle's distance.
    const uint32_t first = [&] {
      uint32_t i = r.obstacleIndex();
      while (i > 0 && brepFace[i - 1] == brepFace[r.obstacleIndex()]) --i;
      return i;
    }();
    return triangleTriangle(t, f.fan[r.obstacleIndex() - first]);
  }
  const DistanceNode& n = query.octree()->tree().nodes[r.obstacleIndex()];
  ClosestPair c = triangleBox(t, n.box());
  c.distance = std::max(0.0, c.distance - query.octree()->margin());
  return c;
}

std::vector<float> packPoses(const std::vector<std::vector<double>>& poses) {
  std::vector<float> out;
  for (const auto& q : poses)
    for (double v : q) out.push_back(float(v));
  return out;
}

}  // namespace hg
