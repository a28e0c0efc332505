// The spline agent: takes the fastest valid suggestion on the board for the goal, shortcuts it
// (a random pair of its waypoints joined straight where that segment certifies and the path gets
// faster, its speed caps counted), rounds every
// remaining corner with a quadratic Bezier blend sampled as short chords (what the controller
// follows: through a blend the direction turns a little per chord, so the corner speed limit of
// path_timing.h stays high instead of forcing a near-stop), and replaces the original when the
// result is certified and faster. The chords are what is certified and executed, so no curve
// leaves the checked segments.
#include <random>
#include <set>

#include "host/planning/planner_agent.h"

namespace hg {

namespace {

class SplineAgent : public PlannerAgent {
 public:
  SplineAgent(const AnnotationContext& ctx, const AgentOptions& options)
      : ctx_(ctx), rng_(options.seed * 0xD1B54A32D192ED03ull + 7), distance_(*ctx.robot, ctx.cutoff()) {}

  const std::string& name() const override { return name_; }

  void work(const PlanningRequest& r, Blackboard& board, const AgentBudget& budget) override {
    distance_.use(r.world);
    const Request count(*this, distance_);
    // The source: the fastest valid suggestion checked against this world, preferring one this
    // agent has not worked on yet.
    const PathSuggestion* src = nullptr;
    const auto all = board.forGoal(r.goal);
    for (int pass = 0; pass < 2 && !src; ++pass)
      for (const PathSuggestion& s : all)
        if (s.valid && s.checkedFrame == r.world->frame && (pass == 1 || !done_.count(s.id)) &&
            (!src || s.duration < src->duration))
          src = &s;
    if (!src) {  // nothing to improve on: the straight move, if it certifies
      PathSuggestion s;
      s.agent = name_;
      s.goal = r.goal;
      s.waypoints = {r.start, r.target};
      offer(std::move(s), distance_, ctx_, board);
      return;
    }
    done_.insert(src->id);
    std::vector<Config> w = src->waypoints;
    // From where the robot is now: the source began where it was when planned.
    w.front() = r.start;
    // Shortcuts that make the path faster, not only shorter: a straight segment passing closer
    // to an obstacle than the detour did gets a lower speed cap.
    PathSuggestion cur;
    cur.agent = name_;
    cur.goal = r.goal;
    cur.waypoints = std::move(w);
    annotate(cur, distance_, ctx_);
    uint32_t it = 0;
    std::vector<double> clearance, caps;
    // An attempt certifies a long segment twice (validity, then speed), about as many distance
    // queries as ten OMPL iterations: a tenth of the iteration budget.
    AgentBudget attempts = budget;
    if (attempts.iterations) attempts.iterations = std::max(1u, attempts.iterations / 10);
    while (cur.valid && cur.waypoints.size() > 2 && !attempts.exhausted(it++)) {
      const std::vector<Config>& p = cur.waypoints;
      const size_t i = std::uniform_int_distribution<size_t>(0, p.size() - 3)(rng_);
      const size_t j = std::uniform_int_distribution<size_t>(i + 2, p.size() - 1)(rng_);
      if (!certifyPath({p[i], p[j]}, distance_, ctx_, clearance, caps)) continue;
      PathSuggestion next = cur;
      next.waypoints.erase(next.waypoints.begin() + long(i) + 1, next.waypoints.begin() + long(j));
      next.caps.erase(next.caps.begin() + long(i), next.caps.begin() + long(j));
      next.caps.insert(next.caps.begin() + long(i), caps[0]);
      next.clearance.erase(next.clearance.begin() + long(i), next.clearance.begin() + long(j));
      next.clearance.insert(next.clearance.begin() + long(i), clearance[0]);
      next.duration = profilePath(next.waypoints, next.caps, ctx_.limits, 0, ctx_.period).duration;
      if (next.duration < cur.duration) cur = std::move(next);
    }
    // Then the corners rounded, where that is faster still.
    PathSuggestion s = cur;
    s.waypoints = blend(cur.waypoints);
    annotate(s, distance_, ctx_);
    if (!s.valid || !(s.duration < cur.duration)) s = std::move(cur);
    if (s.valid && s.duration < src->duration) {
      if (board.replace(src->id, s)) ++counts_.replaced;
      else ++counts_.failed;
    } else {
      ++counts_.failed;
    }
  }

 private:
  // Corners replaced by quadratic Bezier blends from rho before to rho after the corner.
  std::vector<Config> blend(const std::vector<Config>& w) const {
    if (w.size() < 3) return w;
    std::vector<Config> out{w.front()};
    std::vector<double> u;
    for (size_t k = 1; k + 1 < w.size(); ++k) {
      const double lp = direction(w[k - 1], w[k], u), ln = direction(w[k], w[k + 1], u);
      const double rho = std::min({0.4 * lp, 0.4 * ln, kBlendRadius});
      if (rho <= 1e-6) {
        out.push_back(w[k]);
        continue;
      }
      Config a(w[k].size()), b(w[k].size());
      for (size_t j = 0; j < a.size(); ++j) {
        a[j] = w[k][j] + (w[k - 1][j] - w[k][j]) * rho / lp;
        b[j] = w[k][j] + (w[k + 1][j] - w[k][j]) * rho / ln;
      }
      for (int c = 0; c <= kChords; ++c) {
        const double t = double(c) / kChords;
        Config p(a.size());
        for (size_t j = 0; j < a.size(); ++j)
          p[j] = (1 - t) * (1 - t) * a[j] + 2 * (1 - t) * t * w[k][j] + t * t * b[j];
        out.push_back(std::move(p));
      }
    }
    out.push_back(w.back());
    return out;
  }

  static constexpr double kBlendRadius = 0.35;  // rad
  static constexpr int kChords = 8;
  std::string name_ = "spline";
  const AnnotationContext& ctx_;
  std::mt19937_64 rng_;
  WorldDistance distance_;
  std::set<uint64_t> done_;
};

}  // namespace

std::unique_ptr<PlannerAgent> makeSplineAgent(const AnnotationContext& ctx, const AgentOptions& options) {
  return std::make_unique<SplineAgent>(ctx, options);
}

}  // namespace hg
