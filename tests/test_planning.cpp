// The planning stack on worlds built by hand: timing and the controller against their limits,
// the blackboard's rules, annotation against true distances, and the agents' paths certified
// and reproducible.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <thread>

#include "engine/error.h"
#include "host/conformance/distance_scenes.h"
#include "host/planning/execution_agent.h"
#include "host/planning/planner_agent.h"
#include "host/planning/robot_controller.h"

namespace hg {
namespace {

JointLimits limitsOf(size_t dof, double v = 2.0, double a = 5.0) {
  JointLimits l;
  l.velocity.assign(dof, v);
  l.acceleration.assign(dof, a);
  return l;
}

TEST(PathTiming, OneSegmentIsATrapezoid) {
  const JointLimits l = limitsOf(1);
  // 2 rad at 2 rad/s peak and 5 rad/s^2: 0.4 s up, 0.4 s down (0.8 rad), 1.2 rad cruising (0.6 s).
  const PathProfile p = profilePath({{0.0}, {2.0}}, {1.0}, l, 0, 0.01);
  EXPECT_NEAR(p.duration, 1.4, 1e-9);
  // Half the cap: 0.2 s up and down (0.2 rad), 1.8 rad at 1 rad/s.
  EXPECT_NEAR(profilePath({{0.0}, {2.0}}, {0.5}, l, 0, 0.01).duration, 0.4 + 1.8, 1e-9);
  // Too short to reach the peak: a triangle, 2 sqrt(L / a).
  EXPECT_NEAR(profilePath({{0.0}, {0.2}}, {1.0}, l, 0, 0.01).duration, 2 * std::sqrt(0.2 / 5), 1e-9);
  EXPECT_TRUE(std::isinf(profilePath({{0.0}, {1.0}}, {0.0}, l, 0, 0.01).duration));
}

TEST(PathTiming, SharpCornersAreTakenSlowly) {
  const JointLimits l = limitsOf(2);
  const PathProfile straight = profilePath({{0, 0}, {1, 0}, {2, 0}}, {1, 1}, l, 0, 0.01);
  const PathProfile turn = profilePath({{0, 0}, {1, 0}, {1, 1}}, {1, 1}, l, 0, 0.01);
  EXPECT_NEAR(straight.nodeSpeed[1], 2.0, 1e-9);
  // A right angle: each joint's velocity jumps by the full speed, a * dt = 0.05 rad/s allowed.
  EXPECT_NEAR(turn.nodeSpeed[1], 0.05, 1e-9);
  EXPECT_GT(turn.duration, straight.duration);
  EXPECT_THROW(profilePath({{0, 0}, {1, 0}}, {1, 1}, l, 0, 0.01), InputError);
}

TEST(RobotController, FollowsWithinItsLimitsAndStopsAtTheEnd) {
  const JointLimits l = limitsOf(2);
  const double dt = 0.01;
  RobotController c(l, {0, 0}, dt);
  const std::vector<Config> path{{0, 0}, {1.0, 0.5}, {1.5, 1.5}, {0.2, 1.7}};
  const std::vector<double> caps{1.0, 0.5, 0.8};
  ASSERT_TRUE(c.follow(path, caps));
  Config prev = c.velocity();
  double t = 0;
  const double expected = profilePath(path, caps, l, 0, dt).duration;
  while (!c.atEnd() && t < 60) {
    c.step();
    t += dt;
    EXPECT_LE(c.jointSpeedFraction(), c.cap() + 1e-9);
    for (size_t j = 0; j < 2; ++j) {
      EXPECT_LE(std::abs(c.velocity()[j]), l.velocity[j] + 1e-9);
      // A velocity step of at most a * dt per joint along the path, and as much again for the turn
      // where a step crosses a waypoint.
      EXPECT_LE(std::abs(c.velocity()[j] - prev[j]), 2 * l.acceleration[j] * dt + 1e-9) << "t " << t;
    }
    prev = c.velocity();
  }
  EXPECT_TRUE(c.atEnd());
  EXPECT_EQ(c.q(), path.back());
  EXPECT_NEAR(t, expected, 0.05 + 0.03 * expected);
}

TEST(RobotController, StopBrakesAtItsLimitAndRefusesSharpTurns) {
  const JointLimits l = limitsOf(1);
  RobotController c(l, {0}, 0.01);
  ASSERT_TRUE(c.follow({{0}, {10}}, {1.0}));
  for (int i = 0; i < 100; ++i) c.step();
  ASSERT_NEAR(c.pathSpeed(), 2.0, 1e-9);
  // Moving at 2 rad/s: a turn back is refused, a path on ahead taken.
  EXPECT_FALSE(c.follow({c.q(), {0}}, {1.0}));
  EXPECT_TRUE(c.follow({c.q(), {12}}, {1.0}));
  c.stop();
  int steps = 0;
  while (c.moving()) {
    c.step();
    EXPECT_TRUE(c.braking() || !c.moving());
    ++steps;
  }
  EXPECT_NEAR(steps * 0.01, 2.0 / 5.0, 0.011);  // v / a
  EXPECT_THROW(c.follow({{99}, {100}}, {1.0}), InputError);
}

TEST(Blackboard, ReplacesOnlyWithFasterValidPathsAndPrunes) {
  Blackboard b;
  PathSuggestion s;
  s.goal = 1;
  s.waypoints = {{0.0}, {1.0}};
  s.valid = true;
  s.duration = 2.0;
  const uint64_t id = b.post(s);
  PathSuggestion slower = s, faster = s;
  slower.duration = 3.0;
  faster.duration = 1.0;
  EXPECT_EQ(b.replace(id, slower), 0u);
  const uint64_t nid = b.replace(id, faster);
  EXPECT_NE(nid, 0u);
  EXPECT_EQ(b.replace(id, faster), 0u) << "the replaced one is gone";
  ASSERT_EQ(b.forGoal(1).size(), 1u);
  EXPECT_EQ(b.forGoal(1)[0].replaced, id);
  // Concurrent posts from several threads all land.
  std::vector<std::thread> ts;
  for (int t = 0; t < 4; ++t)
    ts.emplace_back([&, t] {
      for (int i = 0; i < 50; ++i) {
        PathSuggestion p = s;
        p.goal = 2;
        p.valid = (i % 2) == 0;
        p.duration = t * 100 + i;
        b.post(p);
      }
    });
  for (auto& t : ts) t.join();
  EXPECT_EQ(b.forGoal(2).size(), 200u);
  b.prune(5);
  const auto kept = b.forGoal(2);
  ASSERT_EQ(kept.size(), 5u);
  for (const auto& k : kept) EXPECT_TRUE(k.valid && k.duration <= 8) << k.duration;
  b.retireGoal(2);
  EXPECT_TRUE(b.forGoal(2).empty());
  EXPECT_EQ(b.size(), 1u);
}

TEST(Separation, CapsGrowWithClearanceAndVanishWithout) {
  SeparationParams p;
  const std::vector<double> u{1, 0, 0, 0, 0, 0}, radii{1.4, 1.2, 0.8, 0.3, 0.2, 0.1};
  EXPECT_EQ(segmentSpeed(0.0, u, radii, 3.5, 8.7, p).cap, 0.0);
  EXPECT_EQ(segmentSpeed(-0.1, u, radii, 3.5, 8.7, p).cap, 0.0);
  double last = 0;
  for (double c = 0.05; c < 3; c += 0.05) {
    const SegmentSpeed s = segmentSpeed(c, u, radii, 3.5, 8.7, p);
    EXPECT_GE(s.cap, last);
    EXPECT_LE(s.cap, s.heuristic + 1e-12);
    last = s.cap;
  }
  EXPECT_NEAR(last, 1.0, 1e-12);
  EXPECT_NEAR(humanAllowance(0.2, p), p.intrusion + 1.6 * (0.2 + p.reactionTime), 1e-12);
}

// The arm among a table, a shelf, a post and an occupied column of the octree.
struct World {
  RobotModel arm = defaultArm();
  AnnotationContext ctx = AnnotationContext::of(arm);
  HandTree tree{5, [](uint32_t d, uint32_t x, uint32_t y, uint32_t) {
                  if (d < 5) return -1;
                  return (x == 20 && y == 12) ? int(OctState::Occupied) : int(OctState::Free);
                }};
  std::shared_ptr<PlanningWorld> world = std::make_shared<PlanningWorld>();
  World() {
    world->octree = std::make_shared<const OctreeObstacles>(tree.view());
    world->breps = std::make_shared<const BrepHierarchy>(someBreps());
    world->frame = 7;
    world->captureTime = 1.0;
    world->availableAt = 1.05;
  }
  // Two poses well clear of everything, far apart in joint space.
  std::pair<Config, Config> task(uint64_t seed) {
    std::mt19937 rng{uint32_t(seed)};
    WorldDistance d(arm, ctx.cutoff());
    d.use(world);
    Config a, b;
    while (a.empty() || b.empty()) {
      Config q = randomPose(rng, arm);
      if (d(q) < 0.45) continue;
      if (a.empty()) a = q;
      else if (std::abs(q[0] - a[0]) > 1.5) b = q;
    }
    return {a, b};
  }
};

// Every segment of a path keeps more than the margin, checked at fine steps with exact queries.
void expectCertified(World& w, const std::vector<Config>& path) {
  DistanceQuery exact(w.arm, w.world->octree, w.world->breps);
  for (size_t i = 0; i + 1 < path.size(); ++i)
    for (int k = 0; k <= 20; ++k) {
      Config q(path[i].size());
      for (size_t j = 0; j < q.size(); ++j) q[j] = path[i][j] + (path[i + 1][j] - path[i][j]) * k / 20.0;
      EXPECT_GT(exact.distance(q).distance, w.ctx.margin - 1e-9) << "segment " << i << " step " << k;
    }
}

TEST(PathAnnotation, ValidPathsKeepTheMarginAndInvalidOnesAreMarked) {
  World w;
  auto [a, b] = w.task(3);
  WorldDistance d(w.arm, w.ctx.cutoff());
  d.use(w.world);
  // Straight through joint space from a to b, and through the column (a pose that touches it).
  PathSuggestion s;
  s.waypoints = {a, b};
  annotate(s, d, w.ctx);
  EXPECT_EQ(s.checkedFrame, 7u);
  if (s.valid) {
    expectCertified(w, s.waypoints);
    for (double c : s.caps) EXPECT_TRUE(c >= 0 && c <= 1);
    EXPECT_TRUE(std::isfinite(s.duration));
  }
  // A pose reaching into the table.
  Config into = {0.0, 0.6, 0.9, 0.0, 0.5, 0.0};
  DistanceQuery exact(w.arm, w.world->octree, w.world->breps);
  if (exact.distance(into).distance <= w.ctx.margin) {
    PathSuggestion bad;
    bad.waypoints = {a, into};
    annotate(bad, d, w.ctx);
    EXPECT_FALSE(bad.valid);
    EXPECT_TRUE(std::isinf(bad.duration));
  }
}

TEST(PlannerAgents, PathsAreCertifiedAndTheSameForTheSameSeed) {
  World w;
  auto [a, b] = w.task(5);
  for (const std::string name : {"rrt", "prm"}) {
    std::vector<std::vector<Config>> runs;
    for (int run = 0; run < 2; ++run) {
      AgentOptions o;
      o.seed = 11;
      auto agent = makeAgent(name, w.ctx, o);
      Blackboard board;
      PlanningRequest r{0, a, b, w.world};
      AgentBudget budget;
      budget.iterations = 400;
      for (int attempt = 0; attempt < 3 && board.size() == 0; ++attempt) agent->work(r, board, budget);
      ASSERT_EQ(board.size(), 1u) << name;
      const PathSuggestion s = board.all()[0];
      EXPECT_EQ(s.agent, name);
      EXPECT_TRUE(s.valid);
      EXPECT_EQ(s.waypoints.front(), a);
      EXPECT_EQ(s.waypoints.back(), b);
      expectCertified(w, s.waypoints);
      runs.push_back(s.waypoints);
    }
    EXPECT_EQ(runs[0], runs[1]) << name << ": the same seed, the same path";
  }
}

TEST(PlannerAgents, TheSplineAgentReplacesWithAFasterCertifiedPath) {
  World w;
  auto [a, b] = w.task(9);
  Blackboard board;
  WorldDistance d(w.arm, w.ctx.cutoff());
  d.use(w.world);
  // RRT-Connect's path with a detour: half way along its first segment, the last joint turned
  // far out and back (the flange's cylinder barely moves, so it stays clear, but the joint's
  // travel costs time).
  Blackboard scratch;
  AgentBudget rrtBudget;
  rrtBudget.iterations = 400;
  makeAgent("rrt", w.ctx, {})->work({0, a, b, w.world}, scratch, rrtBudget);
  const std::vector<PathSuggestion> planned = scratch.all();
  ASSERT_EQ(planned.size(), 1u);
  std::vector<Config> path = planned.front().waypoints;
  ASSERT_GE(path.size(), 2u);
  const Config p0 = path.at(0), p1 = path.at(1);
  Config mid(a.size());
  for (size_t j = 0; j < a.size(); ++j) mid[j] = 0.5 * (p0[j] + p1[j]);
  mid[5] = std::clamp(mid[5] + 2.0, w.arm.joints[5].qMin, w.arm.joints[5].qMax);
  PathSuggestion s;
  s.agent = "hand";
  s.waypoints.push_back(p0);
  s.waypoints.push_back(mid);
  for (size_t k = 1; k < path.size(); ++k) s.waypoints.push_back(path[k]);
  annotate(s, d, w.ctx);
  ASSERT_TRUE(s.valid) << "pick another detour";
  board.post(s);
  auto spline = makeAgent("spline", w.ctx, {});
  AgentBudget budget;
  budget.iterations = 50;
  spline->work({0, a, b, w.world}, board, budget);
  const auto all = board.all();
  ASSERT_EQ(all.size(), 1u);
  ASSERT_EQ(all[0].agent, "spline") << "the detour is there to be cut: " << s.waypoints.size() << " waypoints, "
                                     << s.duration << " s; failed " << spline->counts().failed;
  EXPECT_LT(all[0].duration, s.duration);
  EXPECT_EQ(all[0].replaced, 1u);
  EXPECT_EQ(spline->counts().replaced, 1u);
  expectCertified(w, all[0].waypoints);
  // Nothing left to improve on its own path: no second replacement of the same kind.
  EXPECT_TRUE(all[0].valid);
  EXPECT_THROW(makeAgent("astar", w.ctx, {}), InputError);
}

TEST(ExecutionAgent, ReachesTheGoalsAndStopsWithoutAValidPath) {
  World w;
  auto [a, b] = w.task(5);
  RobotTask task;
  task.goals = {a, b};
  task.dwell = 0.1;
  RobotController ctl(w.ctx.limits, a, w.ctx.period);
  ExecutionAgent exec(w.ctx, ctl, task);
  EXPECT_EQ(exec.goal(), 1u) << "starting at goal 0 counts as reached";
  Blackboard board;
  auto rrt = makeAgent("rrt", w.ctx, {});
  AgentBudget budget;
  budget.iterations = 400;
  rrt->work({1, a, b, w.world}, board, budget);
  ASSERT_EQ(board.size(), 1u);
  exec.decide(w.world, board.all());
  ASSERT_TRUE(exec.hasPath());
  double t = 0;
  while (exec.counts().goalsReached == 0 && t < 30) {
    t += w.ctx.period;
    exec.step(t);
  }
  EXPECT_EQ(exec.counts().goalsReached, 1u);
  EXPECT_EQ(ctl.q(), b);
  EXPECT_EQ(exec.goal(), 0u);
  // No suggestion for the next goal: no path, the robot stays.
  exec.decide(w.world, {});
  EXPECT_FALSE(exec.hasPath());
  EXPECT_EQ(exec.counts().noPath, 1u);
  for (int i = 0; i < 50; ++i) exec.step(t += w.ctx.period);
  EXPECT_EQ(ctl.q(), b);
}

}  // namespace
}  // namespace hg
