// d_H against brute force over all leaf pairs, on thousands of random poses and random octrees up
// to depth 6, on B-Reps with either split rule, and on the degenerate cases (empty octree, one
// voxel, zero-area faces, far, touching, penetrating); the self-filter against a person touching
// the arm; certified segments against dense sampling.
#include <gtest/gtest.h>

#include <functional>
#include <random>

#include "engine/error.h"
#include "host/conformance/distance_scenes.h"
#include "host/distance/distance_batch.h"
#include "host/distance/distance_query.h"
#include "host/distance/path_certification.h"
#include "kernels/octree/octree.h"

namespace hg {
namespace {

void expectAgrees(DistanceQuery& dq, double lambda, int& near) {
  const DistanceResult brute = dq.bruteForce();
  const DistanceResult exact = dq.distance();
  ASSERT_EQ(exact.source == DistanceSource::None, brute.source == DistanceSource::None);
  if (brute.source == DistanceSource::None) return;
  EXPECT_NEAR(exact.distance, brute.distance, 1e-9);
  EXPECT_LE(exact.distance, brute.distance + 1e-12);
  EXPECT_GE(exact.counts.leafPairs, 1u);
  const DistanceResult cut = dq.distance(lambda);
  if (brute.distance < lambda - 1e-9) {
    EXPECT_FALSE(cut.beyondCutoff);
    EXPECT_NEAR(cut.distance, brute.distance, 1e-9);
    ++near;
  } else if (cut.beyondCutoff) {
    EXPECT_EQ(cut.distance, lambda);
  }
  EXPECT_LE(cut.distance, brute.distance + 1e-9);
  EXPECT_EQ(dq.collides(0.05), brute.distance <= 0.05);
  // With a tolerance: never above the exact distance, at most the tolerance below it.
  const DistanceResult loose = dq.distance(std::numeric_limits<double>::infinity(), 0.01);
  EXPECT_LE(loose.distance, brute.distance + 1e-12);
  EXPECT_GE(loose.distance, brute.distance - 0.01 - 1e-9);
}

TEST(DistanceQuery, AgreesWithBruteForceOnRandomOctreesAndPoses) {
  std::mt19937 rng(2024);
  const RobotModel arm = defaultArm();
  int near = 0, zero = 0, poses = 0;
  for (int tree = 0; tree < 12; ++tree) {
    const HandTree t = randomTree(rng, 3 + tree % 4);
    auto obstacles = std::make_shared<OctreeObstacles>(t.view());
    DistanceQuery dq(arm, obstacles, nullptr);
    for (int p = 0; p < 100; ++p, ++poses) {
      dq.setPose(randomPose(rng, arm));
      expectAgrees(dq, 0.3, near);
      zero += dq.distance().distance == 0 ? 1 : 0;
    }
  }
  EXPECT_GT(near, poses / 10);  // the draw covers near and penetrating poses, not only far ones
  EXPECT_GT(zero, 10);
}

TEST(DistanceQuery, AgreesWithBruteForceOnBrepsEitherSplitRule) {
  std::mt19937 rng(5);
  const RobotModel arm = defaultArm();
  for (SplitRule rule : {SplitRule::MinOverlap, SplitRule::Sah}) {
    auto breps = std::make_shared<BrepHierarchy>(someBreps(), rule);
    EXPECT_EQ(breps->faceCount(), 19u);  // 3 boxes x 6 faces + the zero-area one
    const HandTree t = randomTree(rng, 5);
    DistanceQuery both(arm, std::make_shared<OctreeObstacles>(t.view()), breps);
    DistanceQuery statics(arm, nullptr, breps);
    int near = 0;
    for (int p = 0; p < 400; ++p) {
      const auto q = randomPose(rng, arm);
      statics.setPose(q);
      expectAgrees(statics, 0.5, near);
      both.setPose(q);
      expectAgrees(both, 0.5, near);
      EXPECT_LE(both.distance().distance, statics.distance().distance);
    }
    EXPECT_GT(near, 40);
  }
}

TEST(DistanceQuery, DegenerateOctrees) {
  const RobotModel arm = defaultArm();
  const std::vector<double> home(arm.dof(), 0.3);
  {  // empty: every leaf free, nothing to be near
    const HandTree t(4, [](uint32_t d, uint32_t, uint32_t, uint32_t) { return d < 2 ? -1 : int(HG_OCT_FREE); });
    DistanceQuery dq(arm, std::make_shared<OctreeObstacles>(t.view()), nullptr);
    EXPECT_TRUE(std::isinf(dq.distance(home).distance));
    const DistanceResult cut = dq.distance(home, 0.5);
    EXPECT_TRUE(cut.beyondCutoff);
    EXPECT_EQ(cut.distance, 0.5);
    EXPECT_FALSE(dq.collides(1.0));
  }
  {  // one voxel: the root, occupied; the arm is inside it
    const HandTree t(0, [](uint32_t, uint32_t, uint32_t, uint32_t) { return int(HG_OCT_OCCUPIED); });
    DistanceQuery dq(arm, std::make_shared<OctreeObstacles>(t.view()), nullptr);
    EXPECT_EQ(dq.distance(home).distance, 0.0);
    EXPECT_TRUE(dq.collides());
  }
  {  // a tree never updated: no words at all
    DistanceQuery dq(arm, std::make_shared<OctreeObstacles>(OctreeView()), nullptr);
    EXPECT_TRUE(std::isinf(dq.distance(home).distance));
  }
}

TEST(DistanceQuery, FarTouchingAndPenetratingBreps) {
  RobotModel arm = defaultArm();
  const std::vector<double> q(arm.dof(), 0.0);
  DistanceQuery probe(arm, nullptr, nullptr);
  probe.setPose(q);
  const Box3 bounds = probe.robot().tree().nodes[Hierarchy::root].box();
  double furthest = -1e9;  // the arm's furthest vertex along x
  for (uint32_t i = 0; i < probe.robot().triangleCount(); ++i)
    for (const Vec3& v : probe.robot().triangle(i).v) furthest = std::max(furthest, v.x());
  // A wall 3 m beyond the arm's furthest vertex along x.
  const double gap = 3.0;
  const double x = furthest + gap;
  auto wall = std::make_shared<BrepHierarchy>(std::vector<PolygonMesh>{makeBox("wall", {x, -5, -5}, {x + 0.1, 5, 5})});
  DistanceQuery far(arm, nullptr, wall);
  const DistanceResult r = far.distance(q);
  EXPECT_NEAR(r.distance, gap, 1e-6);
  EXPECT_LE(r.distance, gap);
  EXPECT_EQ(r.source, DistanceSource::Static);
  EXPECT_NEAR(r.pair.b.x(), x, 1e-12);
  EXPECT_TRUE(far.distance(q, 1.0).beyondCutoff);
  // Touching: the wall's face through the arm's furthest vertex.
  auto touching = std::make_shared<BrepHierarchy>(
      std::vector<PolygonMesh>{makeBox("wall", {furthest, -5, -5}, {furthest + 0.1, 5, 5})});
  EXPECT_EQ(DistanceQuery(arm, nullptr, touching).distance(q).distance, 0.0);
  // Penetrating: a block through the upper arm.
  const Vec3 mid = 0.5 * (bounds.lo + bounds.hi);
  auto block = std::make_shared<BrepHierarchy>(
      std::vector<PolygonMesh>{makeBox("block", mid - Vec3::Constant(0.05), mid + Vec3(2, 0.05, 0.05))});
  DistanceQuery pen(arm, nullptr, block);
  EXPECT_EQ(pen.distance(q).distance, 0.0);
  EXPECT_TRUE(pen.collides());
  EXPECT_EQ(pen.bruteForce().distance, 0.0);
}

TEST(DistanceQuery, RobotHierarchyBoundsItsTrianglesAtEveryPose) {
  std::mt19937 rng(9);
  const RobotModel arm = defaultArm();
  RobotHierarchy h(arm);
  size_t movable = 0;
  for (size_t l = 1; l < arm.links.size(); ++l) movable += arm.links[l].size();
  EXPECT_EQ(h.triangleCount(), movable);
  for (int p = 0; p < 20; ++p) {
    const auto q = randomPose(rng, arm);
    h.setPose(q);
    const TriangleMesh world = arm.worldMesh(q, /*includeBase=*/false);
    ASSERT_EQ(world.size(), h.triangleCount());
    // Every inner node's box holds its children's (which follow it); every leaf's its triangle.
    const Hierarchy& t = h.tree();
    size_t leaves = 0;
    for (uint32_t i = 0; i < t.nodes.size(); ++i) {
      const DistanceNode& n = t.nodes[i];
      const Box3 box = n.box();
      auto inside = [&](const Box3& in) {
        return (in.lo.array() >= box.lo.array()).all() && (in.hi.array() <= box.hi.array()).all();
      };
      if (n.leaf()) {
        ++leaves;
        for (const Vec3& v : h.triangle(n.begin).v) EXPECT_TRUE(inside({v, v}));
      } else {
        EXPECT_GT(n.begin, i);
        for (uint32_t c = 0; c < n.count; ++c) EXPECT_TRUE(inside(t.nodes[n.begin + c].box()));
      }
    }
    EXPECT_EQ(leaves, h.triangleCount());
  }
  EXPECT_THROW(h.setPose({0.0, 1.0}), InputError);
}

// The arm in the octree as the cameras leave it: every finest leaf its surface passes through
// and the leaves inside its base, occupied; plus a person's capsule touching the forearm.
HandTree armTree(const RobotModel& arm, const std::vector<double>& q, uint32_t depth, const Vec3* person,
                 double personRadius) {
  const TriangleMesh m = arm.worldMesh(q);
  std::vector<Triangle3> tris;
  for (const auto& t : m.triangles)
    tris.push_back({{m.vertices[t[0]].cast<double>(), m.vertices[t[1]].cast<double>(), m.vertices[t[2]].cast<double>()}});
  const OctreeView geometry(std::span<const uint32_t>(), distanceSceneCell(), depth, depth);
  auto occupied = [&](const Box3& b) {
    for (const Triangle3& t : tris)
      if (triangleOverlapsBox(t, b)) return true;
    const Vec3 c = 0.5 * (b.lo + b.hi) - arm.base.translation();
    if (std::hypot(c.x(), c.y()) < 0.22 && c.z() > 0 && c.z() < 0.25) return true;
    return person && std::sqrt(pointBoxDistanceSquared(*person, b)) <= personRadius;
  };
  return HandTree(depth, [&](uint32_t d, uint32_t x, uint32_t y, uint32_t z) {
    if (d < depth) return -1;
    return occupied(geometry.box(d, x, y, z)) ? int(HG_OCT_OCCUPIED) : int(HG_OCT_FREE);
  });
}

TEST(DistanceQuery, SelfFilterLeavesTheArmOutButSeesAPersonTouchingIt) {
  const RobotModel arm = defaultArm();
  const std::vector<double> q = {0.4, -0.6, 1.2, 0.0, 0.8, 0.0};
  const uint32_t depth = 6;
  SelfFilter filter;
  filter.robot = &arm;
  filter.q = q;
  {  // the arm alone: all of it filtered, nothing left near the robot
    const HandTree t = armTree(arm, q, depth, nullptr, 0);
    auto obstacles = std::make_shared<OctreeObstacles>(t.view(), filter);
    EXPECT_GT(obstacles->counts().filteredLeaves, 100u);
    EXPECT_EQ(obstacles->counts().occupiedLeaves, 0u);
    DistanceQuery dq(arm, obstacles, nullptr);
    EXPECT_TRUE(std::isinf(dq.distance(q).distance));
    // Without the filter the robot touches itself.
    DistanceQuery unfiltered(arm, std::make_shared<OctreeObstacles>(t.view()), nullptr);
    EXPECT_EQ(unfiltered.distance(q).distance, 0.0);
  }
  // A person's hand or head (a ball of 5 or 10 cm) touching the arm from above: seen at a distance
  // no larger than the margin (the leaf diagonal at depth 6, about 9.6 cm).
  RobotHierarchy posed(arm);
  posed.setPose(q);
  Vec3 c = posed.triangle(0).v[0];  // the arm's highest point: a ball above it touches it there
  for (uint32_t i = 0; i < posed.triangleCount(); ++i)
    for (const Vec3& v : posed.triangle(i).v)
      if (v.z() > c.z()) c = v;
  for (double radius : {0.05, 0.1}) {
    const Vec3 person = c + Vec3(0, 0, radius);
    const HandTree t = armTree(arm, q, depth, &person, radius);
    auto obstacles = std::make_shared<OctreeObstacles>(t.view(), filter);
    DistanceQuery dq(arm, obstacles, nullptr);
    const DistanceResult r = dq.distance(q);
    ASSERT_EQ(r.source, DistanceSource::Dynamic) << radius;
    EXPECT_LE(r.distance, obstacles->margin()) << radius;
    EXPECT_NEAR(obstacles->margin(), (distanceSceneCell().hi - distanceSceneCell().lo).norm() / 64, 1e-12);
    EXPECT_NEAR(dq.bruteForce().distance, r.distance, 1e-9);
  }
}

TEST(DistanceBatch, TwoThreadsGiveTheSequentialAnswers) {
  std::mt19937 rng(12);
  const RobotModel arm = defaultArm();
  const HandTree t = randomTree(rng, 5);
  auto octree = std::make_shared<OctreeObstacles>(t.view());
  auto breps = std::make_shared<BrepHierarchy>(someBreps());
  std::vector<std::vector<double>> poses;
  for (int i = 0; i < 333; ++i) poses.push_back(randomPose(rng, arm));
  DistanceBatch batch(arm, octree, breps, 2);
  EXPECT_EQ(batch.threads(), 2u);
  std::vector<DistanceResult> out;
  batch.run(poses, out, 0.4);
  ASSERT_EQ(out.size(), poses.size());
  DistanceQuery one(arm, octree, breps);
  for (size_t i = 0; i < poses.size(); ++i) EXPECT_EQ(out[i].distance, one.distance(poses[i], 0.4).distance) << i;
  poses[200].pop_back();
  EXPECT_THROW(batch.run(poses, out), InputError);
}

TEST(PathCertification, JointRadiiBoundEveryPointsDistanceFromItsAxis) {
  std::mt19937 rng(4);
  const RobotModel arm = defaultArm();
  const auto r = jointRadii(arm);
  ASSERT_EQ(r.size(), arm.dof());
  for (int p = 0; p < 50; ++p) {
    const auto q = randomPose(rng, arm);
    const auto f = arm.frames(q);
    for (size_t j = 1; j <= arm.dof(); ++j) {
      const Vec3 o = f[j - 1].translation(), axis = f[j - 1].linear().col(2);
      for (size_t k = j; k < arm.links.size(); ++k)
        for (const auto& v : arm.links[k].vertices) {
          const Vec3 w = f[k] * v.cast<double>() - o;
          EXPECT_LE((w - axis * axis.dot(w)).norm(), r[j - 1] + 1e-9);
        }
    }
  }
}

TEST(PathCertification, CertifiedSegmentsKeepTheirClearanceEverywhere) {
  std::mt19937 rng(8);
  const RobotModel arm = defaultArm();
  const auto radii = jointRadii(arm);
  auto breps = std::make_shared<BrepHierarchy>(someBreps());
  DistanceQuery dq(arm, nullptr, breps);
  DistanceQuery check(arm, nullptr, breps);
  auto lowerBound = [&](const std::vector<double>& q) { return dq.distance(q, 0.5).distance; };
  int free = 0, contact = 0;
  for (int s = 0; s < 60; ++s) {
    const auto qa = randomPose(rng, arm);
    auto qb = qa;
    for (double& v : qb) v += std::uniform_real_distribution<double>(-0.5, 0.5)(rng);
    CertifyOptions opt;
    opt.lambda = 0.5;
    const SegmentCertificate c = certifySegment(qa, qb, radii, lowerBound, opt);
    if (c.verdict == SegmentCertificate::Verdict::Free) {
      ++free;
      EXPECT_GE(c.pieces, 1u);
      EXPECT_NEAR(c.speed, std::min(1.0, c.clearance / 0.5), 1e-12);
      for (int i = 0; i <= 40; ++i) {
        std::vector<double> q(qa.size());
        for (size_t j = 0; j < q.size(); ++j) q[j] = qa[j] + (qb[j] - qa[j]) * i / 40.0;
        EXPECT_GE(check.distance(q).distance, c.clearance - 1e-9);
      }
    } else if (c.verdict == SegmentCertificate::Verdict::Contact) {
      ++contact;
      EXPECT_LE(check.distance(c.contact).distance, opt.margin + 1e-9);
    }
  }
  EXPECT_GT(free, 10);
  EXPECT_GT(contact, 3);
}

}  // namespace
}  // namespace hg
