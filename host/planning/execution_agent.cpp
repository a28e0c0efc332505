#include "host/planning/execution_agent.h"

#include <cmath>

#include "engine/error.h"

namespace hg {

namespace {
double maxGap(const Config& a, const Config& b) {
  double m = 0;
  for (size_t j = 0; j < a.size(); ++j) m = std::max(m, std::abs(a[j] - b[j]));
  return m;
}
double gap2(const Config& a, const Config& b) {
  double s = 0;
  for (size_t j = 0; j < a.size(); ++j) s += (a[j] - b[j]) * (a[j] - b[j]);
  return s;
}
}  // namespace

ExecutionAgent::ExecutionAgent(const AnnotationContext& ctx, RobotController& controller, const RobotTask& task)
    : ctx_(ctx), ctl_(controller), task_(task), distance_(*ctx.robot, ctx.cutoff()) {
  if (task.goals.empty()) throw InputError("the robot's task has no goals");
  for (const Config& g : task.goals)
    if (g.size() != controller.q().size()) throw InputError("a task goal of " + std::to_string(g.size()) + " joints");
  // Starting at the first goal counts as having reached it.
  if (maxGap(controller.q(), task.goals[0]) <= kSameConfig) goal_ = uint32_t(1 % task.goals.size());
}

void ExecutionAgent::decide(const std::shared_ptr<const PlanningWorld>& world,
                            const std::vector<PathSuggestion>& suggestions) {
  ++counts_.decisions;
  distance_.use(world);
  const Config q = ctl_.q();
  struct Candidate {
    std::vector<Config> path;
    std::vector<double> caps;
    double duration = std::numeric_limits<double>::infinity();
    uint64_t id = 0;
    std::string agent;
  };
  std::vector<Candidate> cands;
  std::vector<double> clearance, caps;
  bool noSpeed = false;  // a valid path that has a segment without speed
  // The path being followed, from here on.
  if (hasPath_ && !ctl_.atEnd()) {
    Candidate c;
    c.path = ctl_.remaining();
    if (certifyPath(c.path, distance_, ctx_, clearance, c.caps)) {
      c.duration = profilePath(c.path, c.caps, ctx_.limits, ctl_.pathSpeed(), ctx_.period).duration;
      c.id = following_;
      c.agent = agent_;
      cands.push_back(std::move(c));
    }
  }
  for (const PathSuggestion& s : suggestions) {
    if (!s.valid || s.goal != goal_ || s.checkedFrame != world->frame || s.waypoints.size() < 2 || s.id == following_) continue;
    Candidate c;
    c.id = s.id;
    c.agent = s.agent;
    if (maxGap(s.waypoints.front(), q) <= kSameConfig) {
      c.path = s.waypoints;
      c.path.front() = q;
      c.caps = s.caps;
    } else {
      // Joined at the waypoint nearest the robot (past the first: that is behind it).
      size_t k = 1;
      for (size_t i = 2; i < s.waypoints.size(); ++i)
        if (gap2(s.waypoints[i], q) < gap2(s.waypoints[k], q)) k = i;
      const std::vector<Config> join{q, s.waypoints[k]};
      if (!certifyPath(join, distance_, ctx_, clearance, caps)) continue;
      c.path = join;
      c.caps = caps;
      c.path.insert(c.path.end(), s.waypoints.begin() + long(k) + 1, s.waypoints.end());
      c.caps.insert(c.caps.end(), s.caps.begin() + long(k), s.caps.end());
    }
    c.duration = profilePath(c.path, c.caps, ctx_.limits, ctl_.pathSpeed(), ctx_.period).duration;
    if (std::isfinite(c.duration)) cands.push_back(std::move(c));
    else noSpeed = true;
  }
  std::sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.duration < b.duration; });
  for (Candidate& c : cands) {
    if (!std::isfinite(c.duration)) break;
    const uint64_t id = c.id;
    std::string agent = c.agent;
    if (ctl_.follow(std::move(c.path), std::move(c.caps))) {
      if (id != following_) ++counts_.switches;
      following_ = id;
      agent_ = std::move(agent);
      hasPath_ = true;
      return;
    }
    ++counts_.cornerRefused;
  }
  ++(noSpeed ? counts_.noSpeed : counts_.noPath);
  hasPath_ = false;
  ctl_.stop();
}

void ExecutionAgent::step(double t) {
  if (!dwelling(t)) ctl_.step();
  if (hasPath_ && ctl_.atEnd() && maxGap(ctl_.q(), task_.goals[goal_]) <= 1e-9) {
    ++counts_.goalsReached;
    goal_ = uint32_t((goal_ + 1) % task_.goals.size());
    dwellUntil_ = t + task_.dwell;
    hasPath_ = false;
    following_ = 0;
    agent_.clear();
  }
}

}  // namespace hg
