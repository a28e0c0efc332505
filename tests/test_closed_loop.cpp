// The closed loop in deterministic mode on the default cell at a small image size: the same run
// twice, the robot within its caps and limits, and the true separation from a worker who stands
// at the robot reaching into its space never below the protective separation while it moves.
#include <gtest/gtest.h>

#include "backends/backends.h"
#include "engine/error.h"
#include "host/loop/closed_loop.h"

namespace hg {
namespace {

Scene smallScene(bool workerAtRobot) {
  nlohmann::json j = nlohmann::json::parse(defaultSceneJson());
  if (workerAtRobot)
    j["people"][0]["path"] = {{{"t", 0.0}, {"pos", {0.95, 0.1}}, {"heading_deg", 180}, {"reach", 1.0}}};
  Scene s = parseScene(j, ".", "test scene");
  s.setImageSize(160, 90);  // below this the arm's unknown shell reaches past the self-filter
  s.fps = 15;
  return s;
}

struct LoopRun {
  std::vector<Config> q;
  LoopTotals totals;
};

LoopRun runLoop(const Scene& scene, uint32_t frames) {
  auto dev = createDevice(BackendKind::Cpu);
  ClosedLoopOptions o;
  o.frames = frames;
  o.iterations = 30;
  o.threads = 2;
  ClosedLoop loop(*dev, scene, o);
  LoopRun r;
  while (loop.done() < loop.frames()) r.q.push_back(loop.step().q);
  r.totals = loop.totals();
  return r;
}

TEST(ClosedLoop, DeterministicModeRepeatsItselfAndKeepsItsBounds) {
  const Scene scene = smallScene(false);
  const LoopRun a = runLoop(scene, 16), b = runLoop(scene, 16);
  EXPECT_EQ(a.q, b.q) << "same seed, same run";
  EXPECT_GT(a.totals.movingTime, 0.3) << "the robot has to move for the bounds to mean anything";
  EXPECT_NE(a.q.back(), scene.jointsAt(0));
  EXPECT_EQ(a.totals.capExceeded, 0u);
  EXPECT_EQ(a.totals.contactsMoving, 0u);
  EXPECT_EQ(a.totals.protectiveViolations, 0u);
}

TEST(ClosedLoop, AWorkerAtTheRobotIsNeverTouchedByItWhileItMoves) {
  const Scene scene = smallScene(true);
  const LoopRun r = runLoop(scene, 16);
  EXPECT_EQ(r.totals.contactsMoving, 0u);
  EXPECT_EQ(r.totals.protectiveViolations, 0u);
  EXPECT_EQ(r.totals.capExceeded, 0u);
  EXPECT_GT(r.totals.minSeparation, 0.0);
}

TEST(ClosedLoop, RefusesWhatItCannotRun) {
  auto dev = createDevice(BackendKind::Cpu);
  Scene s = smallScene(false);
  ClosedLoopOptions o;
  o.silhouettes = "psychic";
  EXPECT_THROW(ClosedLoop(*dev, s, o), InputError);
  o = {};
  o.planners = {"dijkstra"};
  EXPECT_THROW(ClosedLoop(*dev, s, o), InputError);
  o = {};
  s.task.goals.clear();
  EXPECT_THROW(ClosedLoop(*dev, s, o), InputError);
}

}  // namespace
}  // namespace hg
