#pragma once
// Path choice and the execution agent (paper 000 section 2.3): when a world's annotations reach
// the robot, the path it is on is re-certified from where the robot now is, every valid
// suggestion for the goal is joined to the robot's configuration by a certified segment, and the
// fastest of them (its time from the robot's current speed, path_timing.h) is sent to the
// controller with its speed caps. With no valid path the robot brakes to a stop on the path it
// is on and waits; it never moves on a segment not certified against the latest world.
#include <memory>
#include <vector>

#include "host/planning/blackboard.h"
#include "host/planning/path_annotation.h"
#include "host/planning/robot_controller.h"
#include "host/robot/robot.h"

namespace hg {

struct ExecutionCounts {
  uint64_t decisions = 0;
  uint64_t switches = 0;     // a different suggestion taken
  uint64_t noPath = 0;       // decisions that found no valid path (the robot brakes or waits)
  uint64_t noSpeed = 0;      // ... only valid paths with a segment the caps give no speed (it waits)
  uint64_t cornerRefused = 0;// faster suggestions not taken: too sharp a turn at the current speed
  uint32_t goalsReached = 0;
};

class ExecutionAgent {
 public:
  ExecutionAgent(const AnnotationContext& ctx, RobotController& controller, const RobotTask& task);

  // The world's annotations take effect: `suggestions` is the board as it was annotated against it.
  void decide(const std::shared_ptr<const PlanningWorld>& world, const std::vector<PathSuggestion>& suggestions);
  // One control period ending at time t.
  void step(double t);

  uint32_t goal() const { return goal_; }
  // The goal the planners should work on: the next one while dwelling at a reached goal.
  uint32_t planningGoal() const { return goal_; }
  bool dwelling(double t) const { return t < dwellUntil_; }
  bool hasPath() const { return hasPath_; }
  uint64_t followingId() const { return following_; }
  const std::string& followingAgent() const { return agent_; }
  const ExecutionCounts& counts() const { return counts_; }

 private:
  const AnnotationContext& ctx_;
  RobotController& ctl_;
  const RobotTask& task_;
  WorldDistance distance_;
  uint32_t goal_ = 0;
  double dwellUntil_ = 0;
  bool hasPath_ = false;
  uint64_t following_ = 0;
  std::string agent_;
  ExecutionCounts counts_;
};

}  // namespace hg
