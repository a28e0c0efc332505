// The distance kernel family's host side and its safety valves, on the CPU reference: the float
// kernel against the exact double query on thousands of poses (the measured gap against the
// slack), the work budget that stops a traversal early (still never above the true distance),
// and packing that refuses malformed scenes. The backends are compared in the conformance suite.
#include <gtest/gtest.h>

#include <bit>
#include <limits>
#include <random>

#include "engine/error.h"
#include "host/conformance/distance_scenes.h"
#include "host/distance/distance_kernel_scene.h"
#include "kernels/octree/octree_params.h"

namespace hg {
namespace {

struct Scene {
  RobotModel arm = defaultArm();
  std::shared_ptr<OctreeObstacles> octree;
  std::shared_ptr<BrepHierarchy> breps = std::make_shared<BrepHierarchy>(someBreps());
  std::unique_ptr<DistanceQuery> query;
  // occupied: the share of leaves that are obstacles (randomTree's 7 % touches every pose).
  Scene(std::mt19937& rng, uint32_t depth, double occupied) {
    // Nothing within 0.3 m of the base's axis, where link 1's column stands in every pose.
    const HandTree t(depth, [&](uint32_t d, uint32_t x, uint32_t y, uint32_t) {
      std::uniform_real_distribution<double> u(0, 1);
      const double size = 4.0 / double(1u << d), x0 = -2 + x * size, y0 = -2 + y * size;
      if (x0 < 0.3 && x0 + size > -0.3 && y0 < 0.3 && y0 + size > -0.3) return d < depth ? -1 : int(HG_OCT_FREE);
      if (d < depth && u(rng) < (d < 2 ? 0.95 : 0.45)) return -1;
      const double r = u(rng);
      return r < occupied * 0.6 ? int(HG_OCT_OCCUPIED) : r < occupied ? int(HG_OCT_UNKNOWN) : int(HG_OCT_FREE);
    });
    octree = std::make_shared<OctreeObstacles>(t.view());
    query = std::make_unique<DistanceQuery>(arm, octree, breps);
  }
};

TEST(DistanceKernel, WithinTheSlackBelowTheExactDistanceOnThousandsOfPoses) {
  std::mt19937 rng(17);
  Scene s(rng, 6, 0.004);
  for (uint32_t leaf : {1u, 4u}) {
    const DistanceKernelScene ks = makeDistanceKernelScene(s.query->robot(), s.octree.get(), s.breps.get(), leaf);
    std::vector<std::vector<double>> qs;
    for (int i = 0; i < 1500; ++i) qs.push_back(randomPose(rng, s.arm));
    const auto got = distanceReference(ks.scene, packPoses(qs), 1e6f);
    double worst = 0, below = 0;
    int zero = 0, positive = 0;
    for (size_t i = 0; i < qs.size(); ++i) {
      const DistanceResult exact = s.query->distance(qs[i]);
      ASSERT_FALSE(got[i].cutShort() || got[i].loopsCut());
      EXPECT_LE(got[i].distance, exact.distance + 1e-9) << "pose " << i;
      const double gap = exact.distance - got[i].distance;
      worst = std::max(worst, gap);
      if (exact.distance > 0) below = std::max(below, gap - ks.scene.slack());
      zero += exact.distance == 0;
      positive += exact.distance > 0.01;
    }
    // Everything the float kernel adds to the slack it subtracts: measured far below it.
    EXPECT_LE(worst, 2 * ks.scene.slack());
    EXPECT_LE(below, 0.5 * ks.scene.slack()) << "float error beyond half the slack";
    // The draw covers penetration and clearance alike.
    EXPECT_GT(zero, 50);
    EXPECT_GT(positive, 300);
    std::printf("leaf %u: slack %.3g m, largest gap below the exact %.3g m: float error up to %.3g m\n", leaf,
                ks.scene.slack(), worst, std::max(0.0, below));
  }
}

TEST(DistanceKernel, AWorkBudgetCutsTheTraversalShortButNeverReportsTooFar) {
  std::mt19937 rng(23);
  Scene s(rng, 6, 0.07);
  DistanceKernelScene ks = makeDistanceKernelScene(s.query->robot(), s.octree.get(), s.breps.get(), 4);
  std::vector<std::vector<double>> qs;
  for (int i = 0; i < 300; ++i) qs.push_back(randomPose(rng, s.arm));
  const std::vector<float> packed = packPoses(qs);
  const auto full = distanceReference(ks.scene, packed, 0.5f);
  for (uint32_t budget : {1u, 20u, 200u}) {
    ks.scene.params.budget = budget;
    const auto cut = distanceReference(ks.scene, packed, 0.5f);
    int shortened = 0;
    for (size_t i = 0; i < qs.size(); ++i) {
      const double exact = s.query->distance(qs[i], 0.5).distance;
      EXPECT_LE(cut[i].distance, exact + 1e-9) << "budget " << budget << " pose " << i;
      EXPECT_LE(cut[i].distance, full[i].distance) << "budget " << budget << " pose " << i;
      if (!cut[i].cutShort()) {
        EXPECT_EQ(cut[i].distance, full[i].distance);
      } else {
        ++shortened;
        EXPECT_GE(cut[i].distance, 0.0f);
      }
    }
    EXPECT_GT(shortened, 0) << "budget " << budget;
  }
}

// A chain of inner nodes whose boxes span the cell, each with seven leaf boxes beside it: the
// depth-first traversal descends the chain first and leaves seven pairs a level on its stack,
// 140 in all, past its 96. What does not fit is never explored; its bound must still count.
TEST(DistanceKernel, AFullStackStillReportsASafeDistance) {
  const RobotModel arm = defaultArm();
  RobotHierarchy robot(arm);
  DistanceKernelScene ks = makeDistanceKernelScene(robot, nullptr, nullptr, 4);
  DistanceObstacleData o;
  o.octree = true;
  constexpr uint32_t kLevels = 20;
  o.nodes.resize(1 + 8 * kLevels);
  std::vector<Box3> leaves;
  for (uint32_t l = 0; l < kLevels; ++l) {
    const uint32_t inner = l == 0 ? 0 : 1 + 8 * (l - 1), block = 1 + 8 * l;
    o.nodes[inner] = {{-2, -2, 0}, {2, 2, 2.5}, block, 8};
    for (uint32_t k = 0; k < 8; ++k) {
      if (k == 0 && l + 1 < kLevels) continue;  // the next inner node
      const Box3 b{{1.1 + 0.02 * l, -0.4 + 0.1 * k, 0.3 + 0.05 * l}, {1.12 + 0.02 * l, -0.38 + 0.1 * k, 0.32 + 0.05 * l}};
      leaves.push_back(b);
      DistanceObstacleNode n;
      for (int i = 0; i < 3; ++i) {
        n.lo[i] = DistanceNode::roundDown(b.lo[i]);
        n.hi[i] = DistanceNode::roundUp(b.hi[i]);
      }
      n.info = HG_DIST_LEAF;
      o.nodes[block + k] = n;
    }
  }
  o.extent = 2.5;
  DistanceRobotData r;  // the robot as makeDistanceKernelScene packed it, unpacked
  ks.scene = packDistanceScene(
      [&] {
        const DistanceScene& s = ks.scene;
        auto f = [&](uint32_t i) { return std::bit_cast<float>(s.robot[i]); };
        for (uint32_t j = 0; j < s.dof; ++j)
          r.joints.push_back({f(s.params.jointsOff + 5 * j), f(s.params.jointsOff + 5 * j + 1),
                              f(s.params.jointsOff + 5 * j + 2), f(s.params.jointsOff + 5 * j + 3),
                              f(s.params.jointsOff + 5 * j + 4)});
        for (int k = 0; k < 12; ++k) r.base[k] = f(s.params.baseOff + k);
        for (uint32_t v = 0; v < s.params.robotVertices; ++v)
          r.vertices.push_back({f(s.params.vertsOff + 4 * v), f(s.params.vertsOff + 4 * v + 1),
                                f(s.params.vertsOff + 4 * v + 2), s.robot[s.params.vertsOff + 4 * v + 3]});
        for (uint32_t t = 0; t < s.params.robotTriangles; ++t)
          r.triangles.push_back({s.robot[s.params.trisOff + 3 * t], s.robot[s.params.trisOff + 3 * t + 1],
                                 s.robot[s.params.trisOff + 3 * t + 2]});
        for (uint32_t n = 0; n < s.params.robotNodes; ++n)
          r.nodes.push_back({s.robot[s.params.nodesOff + 2 * n], s.robot[s.params.nodesOff + 2 * n + 1]});
        return r;
      }(),
      o);
  std::mt19937 rng(5);
  std::vector<std::vector<double>> qs;
  for (int i = 0; i < 40; ++i) qs.push_back(randomPose(rng, arm));
  const auto got = distanceReference(ks.scene, packPoses(qs), 1e6f);
  int overflowed = 0;
  for (size_t i = 0; i < qs.size(); ++i) {
    robot.setPose(qs[i]);
    double truth = std::numeric_limits<double>::infinity();
    for (uint32_t t = 0; t < robot.triangleCount(); ++t)
      for (const Box3& b : leaves) truth = std::min(truth, triangleBox(robot.triangle(t), b).distance);
    EXPECT_LE(got[i].distance, truth + 1e-9) << "pose " << i;
    overflowed += got[i].none() && got[i].distance < 1e6f;
  }
  EXPECT_GT(overflowed, 0);  // the stack did overflow, and the bound of what it dropped stood in
}

TEST(DistanceKernel, PackingRefusesMalformedScenes) {
  DistanceRobotData r;
  r.joints.resize(2);
  r.vertices = {{0, 0, 0, 1}, {1, 0, 0, 2}, {0, 1, 0, 2}};
  r.triangles = {{0, 1, 2}};
  r.nodes = {{0, HG_DIST_LEAF | 1}};
  DistanceObstacleData o;
  o.octree = true;
  o.nodes.push_back({{0, 0, 0}, {1, 1, 1}, 0, HG_DIST_LEAF});
  EXPECT_NO_THROW(packDistanceScene(r, o));
  auto refuses = [&](DistanceRobotData rr, DistanceObstacleData oo) {
    EXPECT_THROW(packDistanceScene(rr, oo), InputError);
  };
  {
    auto bad = r;
    bad.triangles[0][2] = 3;  // past the vertices
    refuses(bad, o);
  }
  {
    auto bad = r;
    bad.vertices[0].link = 3;  // a link the chain does not have
    refuses(bad, o);
  }
  {
    auto bad = r;
    bad.joints.resize(HG_DIST_MAX_DOF + 1);
    refuses(bad, o);
  }
  {
    auto bad = r;
    bad.nodes[0] = {0, HG_DIST_LEAF | 2};  // two triangles, one there
    refuses(bad, o);
  }
  {
    auto bad = o;
    bad.nodes[0] = {{0, 0, 0}, {1, 1, 1}, 0, 1};  // its child is itself
    refuses(r, bad);
  }
  {
    auto bad = o;
    bad.nodes.resize(11);
    bad.nodes[0].first = 1;
    bad.nodes[0].info = HG_DIST_MAX_CHILDREN + 1;
    refuses(r, bad);
  }
  {
    auto bad = o;
    bad.breps = true;
    bad.brepRoot = 0;  // a B-Rep root over an octree leaf
    refuses(r, bad);
  }
}

}  // namespace
}  // namespace hg
