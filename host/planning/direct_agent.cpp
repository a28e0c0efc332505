// The straight joint move to the goal, certified and posted as it is: the speed-and-separation
// monitoring baseline (an industrial robot program's point-to-point move slowed by v(q), stopped
// while the move is blocked, never replanned around an obstacle).
#include "host/planning/planner_agent.h"

namespace hg {

namespace {

class DirectAgent : public PlannerAgent {
 public:
  explicit DirectAgent(const AnnotationContext& ctx) : ctx_(ctx), distance_(*ctx.robot, ctx.cutoff()) {}
  const std::string& name() const override { return name_; }

  void work(const PlanningRequest& r, Blackboard& board, const AgentBudget&) override {
    distance_.use(r.world);
    const Request count(*this, distance_);
    PathSuggestion s;
    s.agent = name_;
    s.goal = r.goal;
    s.waypoints = {r.start, r.target};
    offer(std::move(s), distance_, ctx_, board);
  }

 private:
  std::string name_ = "direct";
  const AnnotationContext& ctx_;
  WorldDistance distance_;
};

}  // namespace

std::unique_ptr<PlannerAgent> makeDirectAgent(const AnnotationContext& ctx) { return std::make_unique<DirectAgent>(ctx); }

}  // namespace hg
