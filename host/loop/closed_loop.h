#pragma once
// The whole system in a closed loop (paper 000 Figure 6), in simulated time: the synthetic
// workcell is rendered with the robot where the controller has driven it, the camera nodes (or
// the ground-truth silhouettes) and the server reconstruct it, the snapshot becomes a planning
// world, the blackboard's suggestions are re-annotated and the agents plan, and after the
// latency the snapshot's compute is charged, the execution agent chooses a path that the
// simulated controller follows for the next frame period, while the true separation from the
// people and the static obstacles is checked at every control period.
//
// Deterministic mode: agents run one after the other with a budget of planner iterations per
// frame and the latency charged is a fixed figure; with the same seed a run is the same. Wall-
// clock mode: agents run concurrently, one thread each, for a time slice per frame, and the
// latency charged is the measured compute of perception, world building, annotation and
// planning (the server's step runs between planning rounds, not beside them).
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "engine/device.h"
#include "host/server/server.h"
#include "host/loop/ground_truth_separation.h"
#include "host/planning/execution_agent.h"
#include "host/planning/planner_agent.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"

namespace hg {

struct ClosedLoopOptions {
  uint32_t frames = 0;             // 0: the scene's
  std::string silhouettes = "gt";  // gt: the renderer's person masks grown by a pixel; segment: the camera nodes
  std::vector<std::string> planners{"prm", "rrt", "spline"};
  SeparationParams separation;
  double margin = 0.02;            // m: certified segments keep more than this
  // m: the self-filter's margin around the arm (OctreeObstacles; < 0: one finest leaf's
  // diagonal); d_dyn comes down by it.
  double selfMargin = -1;
  uint32_t depth = 8;              // the octree's
  // Where the octree stops refining unknown space (Workcell::unknownDepth; < 0: depth - 1, one
  // level above the finest): the server's default, depth - 2, leaves unknown leaves reaching
  // 6 cm out of the table's shadow in the default cell, and every one of those centimetres is
  // taken off d_dyn.
  int unknownDepth = -1;
  bool deterministic = true;
  uint32_t iterations = 200;       // deterministic: per agent and frame
  double agentMs = 15;             // wall clock: per agent and frame
  double latency = 0.05;           // deterministic: seconds charged from capture to the robot acting
  uint64_t seed = 1;
  double controlPeriod = 0.01;     // s
  uint32_t keepPerGoal = 6;        // suggestions the board keeps per goal
  int threads = 0;                 // renderer and annotation threads; 0: every core
};

struct LoopFrame {
  uint32_t frame = 0;
  double time = 0;                 // simulated seconds at capture
  double perceptionMs = 0, worldMs = 0, annotateMs = 0, planMs = 0;  // wall clock
  double pathLatencyMs = -1;       // snapshot -> a valid annotated path on the board (-1: none this frame)
  double latency = 0;              // charged, simulated seconds
  double distance = 0;             // d(q) at the robot's pose in this frame's world (cut off)
  double heuristic = 0;            // v(q) = min(1, d / lambda)
  double cap = 0;                  // the controller's cap at the frame's end
  double jointSpeed = 0;           // the largest joint speed fraction over the frame
  double trueSeparation = 0;       // the smallest true separation over the frame's control periods
  double protective = 0;           // the smallest (true separation - S_p) while moving (+inf: not moving)
  uint32_t validPaths = 0, suggestions = 0;
  uint32_t goalsReached = 0;       // so far
  bool moving = false;
  std::string following;           // the agent whose path the robot is on
  Config q;                        // at the frame's end
};

struct LoopTotals {
  uint32_t frames = 0, goalsReached = 0;
  uint64_t contactsMoving = 0, contactsStopped = 0;  // contact events (true separation reaching 0)
  uint64_t protectiveViolations = 0;  // control periods moving with true separation below S_p
  uint64_t capExceeded = 0;           // control periods faster than the cap in force (not braking)
  double minSeparation = std::numeric_limits<double>::infinity();
  double minSeparationMoving = std::numeric_limits<double>::infinity();
  double minProtective = std::numeric_limits<double>::infinity();
  double movingTime = 0, simulatedTime = 0;
  double meanSpeed = 0;               // mean joint speed fraction over the run
  uint64_t controlSteps = 0;
};

class ClosedLoop {
 public:
  // Throws InputError for a scene without a robot or task, or options that do not fit it.
  ClosedLoop(Device& device, const Scene& scene, const ClosedLoopOptions& options);
  ~ClosedLoop();

  uint32_t frames() const { return frames_; }
  uint32_t done() const { return frame_; }
  LoopFrame step();

  const LoopTotals& totals() const { return totals_; }
  const Blackboard& board() const { return board_; }
  const std::vector<std::unique_ptr<PlannerAgent>>& agents() const { return agents_; }
  const ExecutionAgent& execution() const { return *exec_; }
  const AnnotationContext& context() const { return ctx_; }
  // The last frame's rendering of camera c (rgb), for previews and videos.
  const CameraImage& image(size_t c) const;
  // The last frame's reconstruction (null before the first step).
  const std::shared_ptr<const Reconstruction>& snapshot() const;
  const Scene& scene() const { return scene_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  const Scene& scene_;
  ClosedLoopOptions options_;
  AnnotationContext ctx_;
  Blackboard board_;
  std::vector<std::unique_ptr<PlannerAgent>> agents_;
  std::unique_ptr<RobotController> controller_;
  std::unique_ptr<ExecutionAgent> exec_;
  uint32_t frames_ = 0, frame_ = 0;
  double lastLatency_ = 0;
  LoopTotals totals_;
};

}  // namespace hg
