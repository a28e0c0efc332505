#pragma once
// What the planners plan against: the obstacles of one reconstruction snapshot (the octree's
// occupied and unknown leaves, self-filtered at the snapshot's arm pose, and the static B-Reps),
// with the times that say how old it is. Immutable once published; agents on other threads hold
// it as long as they need, while the loop publishes the next (WorldSlot), so nobody waits for
// the server.
#include <functional>
#include <memory>
#include <mutex>

#include "host/distance/distance_query.h"
#include "host/planning/path_timing.h"

namespace hg {

struct PlanningWorld {
  uint64_t frame = 0;        // the snapshot's frame
  double captureTime = 0;    // when its cameras captured it (simulated seconds)
  double availableAt = 0;    // when its annotated paths reach the execution agent
  std::shared_ptr<const OctreeObstacles> octree;
  std::shared_ptr<const BrepHierarchy> breps;
};

// The latest world, handed between threads.
class WorldSlot {
 public:
  void publish(std::shared_ptr<const PlanningWorld> w) {
    std::lock_guard<std::mutex> lock(m_);
    world_ = std::move(w);
  }
  std::shared_ptr<const PlanningWorld> latest() const {
    std::lock_guard<std::mutex> lock(m_);
    return world_;
  }

 private:
  mutable std::mutex m_;
  std::shared_ptr<const PlanningWorld> world_;
};

struct SplitDistance {
  double dynamic = std::numeric_limits<double>::infinity();  // to the octree's obstacles
  double statics = std::numeric_limits<double>::infinity();  // to the B-Reps
  double min() const { return std::min(dynamic, statics); }
};

// d(q) against one world for one thread: conservative lower bounds of the robot's distance to
// the octree's obstacles and to the B-Reps, each cut off at `cutoff` (what the speed caps need),
// re-targeted when the world changes. Remembers the last few poses it answered: consecutive
// segments of a path share their ends, and certifying a segment queries both.
class WorldDistance {
 public:
  WorldDistance(const RobotModel& robot, double cutoff, double tolerance = 1e-3);
  void use(const std::shared_ptr<const PlanningWorld>& world);
  SplitDistance split(const Config& q);
  double operator()(const Config& q) { return split(q).min(); }
  // min(d_dyn - allowance, d_stat): the clearance the speed caps go by (separation.h).
  double effective(const Config& q, double allowance) {
    const SplitDistance d = split(q);
    return std::min(d.dynamic - allowance, d.statics);
  }
  const std::shared_ptr<const PlanningWorld>& world() const { return world_; }
  uint64_t queries() const { return queries_; }
  std::function<double(const Config&)> function() {
    return [this](const Config& q) { return (*this)(q); };
  }
  std::function<double(const Config&)> effectiveFunction(double allowance) {
    return [this, allowance](const Config& q) { return effective(q, allowance); };
  }

 private:
  const RobotModel& robot_;
  double cutoff_, tolerance_;
  std::shared_ptr<const PlanningWorld> world_;
  std::unique_ptr<DistanceQuery> dynamic_, statics_;
  struct Memo {
    Config q;
    SplitDistance d;
  };
  std::vector<Memo> memo_;
  size_t memoNext_ = 0;
  uint64_t queries_ = 0;
};

}  // namespace hg
