#include "host/planning/path_annotation.h"

#include <algorithm>
#include <atomic>
#include <thread>

namespace hg {

AnnotationContext AnnotationContext::of(const RobotModel& robot) {
  AnnotationContext c;
  c.robot = &robot;
  c.radii = jointRadii(robot);
  c.limits = JointLimits::of(robot);
  return c;
}

double AnnotationContext::cutoff() const {
  // Full speed needs d >= lambda after the allowances, and the braking distance at full speed;
  // beyond a reach of the arm's own length nothing is gained by knowing more.
  double reach = 0;
  for (double r : radii) reach = std::max(reach, r);
  return std::max(margin, separation.intrusion + separation.humanSpeed * (framePeriod * 3 + separation.reactionTime) +
                              std::max(separation.lambda, reach));
}

bool certifyPath(const std::vector<Config>& w, WorldDistance& d, const AnnotationContext& ctx,
                 std::vector<double>& clearance, std::vector<double>& caps, uint32_t* queries, size_t* bad) {
  clearance.clear();
  caps.clear();
  if (w.size() < 2) return !w.empty();
  const double age = d.world() ? ctx.ageBound(*d.world()) : 0;
  CertifyOptions opt;
  opt.lambda = ctx.separation.lambda;
  opt.margin = ctx.margin;
  opt.maxQueries = ctx.maxQueries;
  auto fn = d.function();
  auto effective = d.effectiveFunction(humanAllowance(age, ctx.separation));
  CertifyOptions speedOpt = opt;
  speedOpt.margin = 0;
  speedOpt.accept = 0.25;  // pieces short enough to keep 3/8 of their ends' clearance
  // The full path speed and acceleration of each segment (caps of 1).
  const PathProfile full = profilePath(w, std::vector<double>(w.size() - 1, 1.0), ctx.limits, 0, ctx.period);
  std::vector<double> u;
  for (size_t i = 0; i + 1 < w.size(); ++i) {
    const SegmentCertificate c = certifySegment(w[i], w[i + 1], ctx.radii, fn, opt);
    if (queries) *queries += c.queries;
    if (c.verdict != SegmentCertificate::Verdict::Free) {
      if (bad) *bad = i;
      return false;
    }
    // The clearance the speed goes by: a segment within the allowance of the octree stays valid
    // (the robot may wait on it) but gets no speed.
    const SegmentCertificate e = certifySegment(w[i], w[i + 1], ctx.radii, effective, speedOpt);
    if (queries) *queries += e.queries;
    direction(w[i], w[i + 1], u);
    clearance.push_back(c.clearance);
    const double ce = e.verdict == SegmentCertificate::Verdict::Free ? e.clearance : 0.0;
    caps.push_back(segmentSpeed(ce, u, ctx.radii, full.topSpeed[i], full.accel[i], ctx.separation).cap);
  }
  return true;
}

void annotate(PathSuggestion& s, WorldDistance& d, const AnnotationContext& ctx) {
  s.checkedFrame = d.world() ? d.world()->frame : kNeverChecked;
  s.queries = 0;
  s.valid = certifyPath(s.waypoints, d, ctx, s.clearance, s.caps, &s.queries);
  // Certified but with a segment of no speed (too close to the octree for the snapshot's age):
  // valid, and it takes forever until a newer snapshot allows speed there.
  s.duration = s.valid ? profilePath(s.waypoints, s.caps, ctx.limits, 0, ctx.period).duration
                       : std::numeric_limits<double>::infinity();
}

PathAnnotator::PathAnnotator(const AnnotationContext& ctx, unsigned threads) : ctx_(ctx) {
  for (unsigned t = 0; t < std::max(1u, threads); ++t)
    distances_.push_back(std::make_unique<WorldDistance>(*ctx.robot, ctx.cutoff()));
}

size_t PathAnnotator::annotate(Blackboard& board, const std::shared_ptr<const PlanningWorld>& world) {
  std::vector<PathSuggestion> todo;
  for (PathSuggestion& s : board.all())
    if (s.checkedFrame != world->frame) todo.push_back(std::move(s));
  std::atomic<size_t> next{0};
  auto work = [&](WorldDistance& d) {
    d.use(world);
    for (size_t i; (i = next.fetch_add(1)) < todo.size();) hg::annotate(todo[i], d, ctx_);
  };
  const size_t nt = std::min(distances_.size(), std::max<size_t>(1, todo.size()));
  std::vector<std::thread> pool;
  for (size_t t = 1; t < nt; ++t) pool.emplace_back(work, std::ref(*distances_[t]));
  work(*distances_[0]);
  for (auto& th : pool) th.join();
  for (const PathSuggestion& s : todo) board.annotate(s);
  return todo.size();
}

}  // namespace hg
