#pragma once
// An agent of the blackboard (paper 000 section 2.3): given the robot's configuration, the goal
// and the latest world, it works for a budget and posts (or replaces) path suggestions. Agents
// run concurrently, each on its own thread with its own distance query; the deterministic mode
// runs them one after the other with a budget counted in iterations.
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>

#include "host/planning/blackboard.h"
#include "host/planning/path_annotation.h"

namespace hg {

struct PlanningRequest {
  uint32_t goal = 0;  // the task goal's index
  Config start, target;
  std::shared_ptr<const PlanningWorld> world;
};

struct AgentBudget {
  // Deterministic mode: planner iterations (OMPL: termination-condition checks, one per sample;
  // the spline agent: a tenth as many shortcut attempts). 0: by the deadline instead.
  uint32_t iterations = 0;
  std::chrono::steady_clock::time_point deadline{};
  bool exhausted(uint32_t done) const {
    return iterations ? done >= iterations : std::chrono::steady_clock::now() >= deadline;
  }
};

struct AgentCounts {
  uint64_t requests = 0, posted = 0, replaced = 0, failed = 0;
  uint64_t queries = 0;  // distance queries
  double busyMs = 0;
};

class PlannerAgent {
 public:
  virtual ~PlannerAgent() = default;
  virtual const std::string& name() const = 0;
  virtual void work(const PlanningRequest& request, Blackboard& board, const AgentBudget& budget) = 0;
  const AgentCounts& counts() const { return counts_; }

 protected:
  // Counts one request, its time and the distance queries it made, however work() returns.
  class Request {
   public:
    Request(PlannerAgent& agent, const WorldDistance& d)
        : agent_(agent), d_(d), queries_(d.queries()), t0_(std::chrono::steady_clock::now()) {
      ++agent_.counts_.requests;
    }
    ~Request() {
      agent_.counts_.queries += d_.queries() - queries_;
      agent_.counts_.busyMs += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0_).count();
    }
    Request(const Request&) = delete;
    Request& operator=(const Request&) = delete;

   private:
    PlannerAgent& agent_;
    const WorldDistance& d_;
    uint64_t queries_;
    std::chrono::steady_clock::time_point t0_;
  };

  // Annotates s against d's world and posts it when it is valid; counts either way.
  void offer(PathSuggestion s, WorldDistance& d, const AnnotationContext& ctx, Blackboard& board) {
    annotate(s, d, ctx);
    if (s.valid) {
      board.post(std::move(s));
      ++counts_.posted;
    } else {
      ++counts_.failed;
    }
  }

  AgentCounts counts_;
};

struct AgentOptions {
  uint64_t seed = 1;
  uint32_t keepRoadmap = 1;  // PRM: keep the roadmap between requests
};

// "prm" (OMPL's LazyPRM: a roadmap kept between requests, edges checked lazily against the
// current world), "rrt" (OMPL's RRT-Connect, a fresh pair of trees per request), "spline" (ours:
// shortcuts and smooths the board's best suggestion; with none, it offers the straight move).
// The baselines' agents: "direct" (the straight joint move to the goal, never a detour: a
// robot program's point-to-point move under speed-and-separation monitoring) and "fcl-rrt"
// (RRT-Connect with FCL's collision test and OMPL's discrete motion checks, replanning only when
// its path is no longer valid: what a MoveIt user would run). Throws InputError for another name.
std::unique_ptr<PlannerAgent> makeAgent(const std::string& name, const AnnotationContext& ctx,
                                        const AgentOptions& options);

}  // namespace hg
