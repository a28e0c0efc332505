#include "host/planning/planning_world.h"

namespace hg {

WorldDistance::WorldDistance(const RobotModel& robot, double cutoff, double tolerance)
    : robot_(robot), cutoff_(cutoff), tolerance_(tolerance) {}

void WorldDistance::use(const std::shared_ptr<const PlanningWorld>& world) {
  if (world == world_) return;
  world_ = world;
  dynamic_ = world && world->octree ? std::make_unique<DistanceQuery>(robot_, world->octree, nullptr) : nullptr;
  statics_ = world && world->breps ? std::make_unique<DistanceQuery>(robot_, nullptr, world->breps) : nullptr;
  memo_.clear();
  memoNext_ = 0;
}

SplitDistance WorldDistance::split(const Config& q) {
  for (const Memo& m : memo_)
    if (m.q == q) return m.d;
  ++queries_;
  SplitDistance d;
  if (dynamic_) d.dynamic = dynamic_->distance(q, cutoff_, tolerance_).distance;
  if (statics_) d.statics = statics_->distance(q, cutoff_, tolerance_).distance;
  constexpr size_t kMemo = 8;
  if (memo_.size() < kMemo) {
    memo_.push_back({q, d});
  } else {
    memo_[memoNext_] = {q, d};
    memoNext_ = (memoNext_ + 1) % kMemo;
  }
  return d;
}

}  // namespace hg
