#pragma once
// Path annotation (paper 000 section 2.3): a suggestion re-checked against one world. Every
// segment is certified collision-free with the margin (host/distance/path_certification.h); its
// guaranteed clearance sets its speed cap (host/planning/separation.h); the caps and the joint
// limits give the time to the goal (host/planning/path_timing.h). One uncertified segment makes
// the whole suggestion invalid: the robot never moves on an unchecked segment.
#include <memory>
#include <vector>

#include "host/distance/path_certification.h"
#include "host/planning/blackboard.h"
#include "host/planning/planning_world.h"
#include "host/planning/separation.h"

namespace hg {

struct AnnotationContext {
  const RobotModel* robot = nullptr;
  std::vector<double> radii;  // jointRadii(*robot)
  JointLimits limits;
  SeparationParams separation;
  double margin = 0.02;       // m: no certified segment comes closer to an obstacle
  double period = 0.01;       // s: the controller's
  double framePeriod = 0.1;   // s: between snapshots (how long one stays the latest)
  uint32_t maxQueries = 512;  // per segment, then it is not certified
  static AnnotationContext of(const RobotModel& robot);
  // How old a world's snapshot may be while its annotation is in force.
  double ageBound(const PlanningWorld& w) const { return (w.availableAt - w.captureTime) + framePeriod; }
  // The distance beyond which nothing changes (a segment at full speed): the queries' cut-off.
  double cutoff() const;
};

// Annotates `s` in place against `d`'s world (its frame and times).
void annotate(PathSuggestion& s, WorldDistance& d, const AnnotationContext& ctx);

// Speed caps and clearances of `waypoints` against `d`'s world; false (and the failing segment's
// index in `bad`) when some segment is not certified.
bool certifyPath(const std::vector<Config>& waypoints, WorldDistance& d, const AnnotationContext& ctx,
                 std::vector<double>& clearance, std::vector<double>& caps, uint32_t* queries = nullptr,
                 size_t* bad = nullptr);

// Annotates every suggestion on the board not yet checked against `world`, on `threads` threads
// (one WorldDistance each); results do not depend on the thread count.
class PathAnnotator {
 public:
  PathAnnotator(const AnnotationContext& ctx, unsigned threads);
  // Returns the number annotated.
  size_t annotate(Blackboard& board, const std::shared_ptr<const PlanningWorld>& world);

 private:
  const AnnotationContext& ctx_;
  std::vector<std::unique_ptr<WorldDistance>> distances_;
};

}  // namespace hg
