// The OMPL agents: the robot's joint space as OMPL's real vector space within the joint limits,
// our distance query as the state validity checker (valid: more than the margin from every
// obstacle) and its clearance, certified segments as the motion validator (OMPL's default checks
// discrete samples and can step over a thin obstacle; a certificate cannot), and, for the PRM,
// the time a motion takes at the speed the heuristic allows as the optimisation objective.
#include <ompl/base/MotionValidator.h>
#include <ompl/base/OptimizationObjective.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateSampler.h>
#include <ompl/base/StateValidityChecker.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/datastructures/NearestNeighborsLinear.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <random>

#include "engine/error.h"
#include "host/distance/fcl_peer.h"
#include "host/planning/planner_agent.h"

namespace hg {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Config toConfig(const ob::State* s, size_t dof) {
  const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
  return Config(v->values, v->values + dof);
}

// Uniform in the joint limits from our own generator, so a seed fixes the run (OMPL's samplers
// draw seeds from a process-wide sequence).
class SeededSampler : public ob::StateSampler {
 public:
  SeededSampler(const ob::StateSpace* space, uint64_t seed) : ob::StateSampler(space), gen_(seed) {}
  void sampleUniform(ob::State* state) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    for (size_t j = 0; j < b.low.size(); ++j) v->values[j] = std::uniform_real_distribution<double>(b.low[j], b.high[j])(gen_);
  }
  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* n = near->as<ob::RealVectorStateSpace::StateType>();
    for (size_t j = 0; j < b.low.size(); ++j)
      v->values[j] = std::clamp(n->values[j] + std::uniform_real_distribution<double>(-distance, distance)(gen_), b.low[j], b.high[j]);
  }
  void sampleGaussian(ob::State* state, const ob::State* mean, double stdDev) override {
    const auto& b = space_->as<ob::RealVectorStateSpace>()->getBounds();
    auto* v = state->as<ob::RealVectorStateSpace::StateType>();
    const auto* m = mean->as<ob::RealVectorStateSpace::StateType>();
    for (size_t j = 0; j < b.low.size(); ++j)
      v->values[j] = std::clamp(m->values[j] + std::normal_distribution<double>(0, stdDev)(gen_), b.low[j], b.high[j]);
  }

 private:
  std::mt19937_64 gen_;
};

// What the agent's validators ask: one distance query on the agent's thread.
struct AgentWorld {
  const AnnotationContext* ctx = nullptr;
  std::unique_ptr<WorldDistance> distance;
};

class DistanceValidity : public ob::StateValidityChecker {
 public:
  DistanceValidity(const ob::SpaceInformationPtr& si, AgentWorld& w) : ob::StateValidityChecker(si), w_(w) {
    specs_.clearanceComputationType = ob::StateValidityCheckerSpecs::BOUNDED_APPROXIMATE;
  }
  bool isValid(const ob::State* s) const override { return clearance(s) > w_.ctx->margin; }
  double clearance(const ob::State* s) const override {
    return (*w_.distance)(toConfig(s, si_->getStateDimension()));
  }

 private:
  AgentWorld& w_;
};

class CertifiedMotion : public ob::MotionValidator {
 public:
  CertifiedMotion(const ob::SpaceInformationPtr& si, AgentWorld& w) : ob::MotionValidator(si), w_(w) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const size_t dof = si_->getStateDimension();
    CertifyOptions opt;
    opt.margin = w_.ctx->margin;
    opt.lambda = w_.ctx->separation.lambda;
    opt.maxQueries = w_.ctx->maxQueries;
    const bool ok = certifySegment(toConfig(a, dof), toConfig(b, dof), w_.ctx->radii, w_.distance->function(), opt)
                        .verdict == SegmentCertificate::Verdict::Free;
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& lastValid) const override {
    // The last valid state: bisect towards the first piece that does not certify.
    if (checkMotion(a, b)) return true;
    double lo = 0, hi = 1;
    ob::State* probe = si_->allocState();
    for (int i = 0; i < 8; ++i) {
      const double mid = 0.5 * (lo + hi);
      si_->getStateSpace()->interpolate(a, b, mid, probe);
      if (checkMotion(a, probe)) lo = mid;
      else hi = mid;
    }
    if (lastValid.first) si_->getStateSpace()->interpolate(a, b, lo, lastValid.first);
    lastValid.second = lo;
    si_->freeState(probe);
    return false;
  }

 private:
  AgentWorld& w_;
};

// The MoveIt user's check: FCL's collision test against the snapshot (its octree as an
// fcl::OcTree, the B-Reps as a mesh), motions sampled at OMPL's default resolution.
class FclValidity : public ob::StateValidityChecker {
 public:
  FclValidity(const ob::SpaceInformationPtr& si, const std::unique_ptr<FclPeer>& fcl) : ob::StateValidityChecker(si), fcl_(fcl) {}
  bool isValid(const ob::State* s) const override {
    return !fcl_ || !fcl_->collides(toConfig(s, si_->getStateDimension()));
  }

 private:
  const std::unique_ptr<FclPeer>& fcl_;
};

// The time a straight motion takes at full joint speed, stretched by the paper's speed factor at
// its middle: slow near obstacles costs like a detour.
class TraversalTime : public ob::OptimizationObjective {
 public:
  TraversalTime(const ob::SpaceInformationPtr& si, AgentWorld& w) : ob::OptimizationObjective(si), w_(w) {
    description_ = "time at the speed heuristic's speed";
    setCostThreshold(ob::Cost(0));  // never satisfied: improve until the budget ends
  }
  ob::Cost stateCost(const ob::State*) const override { return identityCost(); }
  ob::Cost motionCost(const ob::State* a, const ob::State* b) const override {
    const size_t dof = si_->getStateDimension();
    const Config qa = toConfig(a, dof), qb = toConfig(b, dof);
    double t = 0;
    Config mid(dof);
    for (size_t j = 0; j < dof; ++j) {
      t = std::max(t, std::abs(qb[j] - qa[j]) / w_.ctx->limits.velocity[j]);
      mid[j] = 0.5 * (qa[j] + qb[j]);
    }
    const double v = speedFactor((*w_.distance)(mid) - w_.ctx->margin, w_.ctx->separation.lambda);
    return ob::Cost(t / std::max(v, 0.05));
  }
  ob::Cost motionCostHeuristic(const ob::State* a, const ob::State* b) const override {
    const size_t dof = si_->getStateDimension();
    const Config qa = toConfig(a, dof), qb = toConfig(b, dof);
    double t = 0;
    for (size_t j = 0; j < dof; ++j) t = std::max(t, std::abs(qb[j] - qa[j]) / w_.ctx->limits.velocity[j]);
    return ob::Cost(t);
  }

 private:
  AgentWorld& w_;
};

// OMPL's planners give a nearest-neighbour structure set before setup() no distance function,
// and their default (GNAT) draws pivots from a process-wide random sequence; a linear scan with
// the planner's own distance is deterministic and, for the few thousand states an agent keeps,
// fast enough.
class LinearLazyPRM : public og::LazyPRM {
 public:
  explicit LinearLazyPRM(const ob::SpaceInformationPtr& si) : og::LazyPRM(si) {
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
  // OMPL 1.5's LazyPRM destructor is defaulted and leaves the roadmap's states allocated.
  ~LinearLazyPRM() override { freeMemory(); }
  void setup() override {
    og::LazyPRM::setup();
    nn_->setDistanceFunction([this](const Vertex a, const Vertex b) { return distanceFunction(a, b); });
    // The strategy made when the structure was set took the range before setup configured it (0).
    setDefaultConnectionStrategy();
  }
};

class LinearRRTConnect : public og::RRTConnect {
 public:
  explicit LinearRRTConnect(const ob::SpaceInformationPtr& si) : og::RRTConnect(si) {
    setNearestNeighbors<ompl::NearestNeighborsLinear>();
  }
  void setup() override {
    og::RRTConnect::setup();
    auto d = [this](const Motion* a, const Motion* b) { return distanceFunction(a, b); };
    tStart_->setDistanceFunction(d);
    tGoal_->setDistanceFunction(d);
  }
};

class OmplAgent : public PlannerAgent {
 public:
  OmplAgent(std::string kind, const AnnotationContext& ctx, const AgentOptions& options)
      : name_(std::move(kind)), ctx_(ctx), options_(options) {
    ompl::msg::setLogLevel(ompl::msg::LOG_NONE);
    world_.ctx = &ctx_;
    world_.distance = std::make_unique<WorldDistance>(*ctx.robot, ctx.cutoff());
    const size_t dof = ctx.robot->dof();
    auto space = std::make_shared<ob::RealVectorStateSpace>(unsigned(dof));
    ob::RealVectorBounds bounds{unsigned(dof)};
    for (size_t j = 0; j < dof; ++j) {
      bounds.setLow(unsigned(j), ctx.robot->joints[j].qMin);
      bounds.setHigh(unsigned(j), ctx.robot->joints[j].qMax);
    }
    space->setBounds(bounds);
    const uint64_t seed = options.seed;
    auto samplers = std::make_shared<uint64_t>(0);
    space->setStateSamplerAllocator([seed, samplers](const ob::StateSpace* s) {
      return std::make_shared<SeededSampler>(s, seed * 0x9E3779B97F4A7C15ull + (*samplers)++);
    });
    si_ = std::make_shared<ob::SpaceInformation>(space);
    if (name_ == "fcl-rrt") {
      si_->setStateValidityChecker(std::make_shared<FclValidity>(si_, fcl_));
    } else {
      si_->setStateValidityChecker(std::make_shared<DistanceValidity>(si_, world_));
      si_->setMotionValidator(std::make_shared<CertifiedMotion>(si_, world_));
    }
    si_->setup();
    makePlanner();
  }

  const std::string& name() const override { return name_; }

  void work(const PlanningRequest& r, Blackboard& board, const AgentBudget& budget) override {
    const Request count(*this, *world_.distance);
    if (world_.distance->world() != r.world) {
      world_.distance->use(r.world);
      if (auto* lazy = dynamic_cast<og::LazyPRM*>(planner_.get())) lazy->clearValidity();
      if (name_ == "fcl-rrt") {
        // The snapshot as FCL sees it, voxels of the finest cell's width.
        const double res = r.world->octree && r.world->octree->leafCount() ? finestWidth(*r.world->octree) : 0.01;
        fcl_ = std::make_unique<FclPeer>(*ctx_.robot, r.world->octree.get(), r.world->breps.get(), res);
      }
    }
    // The MoveIt user's policy: replan only when the path it has is no longer valid.
    if (name_ == "fcl-rrt")
      for (const PathSuggestion& s : board.forGoal(r.goal))
        if (s.agent == name_ && s.valid && s.checkedFrame == r.world->frame) return;
    // The roadmap is kept while it is small enough for the linear neighbour search.
    auto* lazy = dynamic_cast<og::LazyPRM*>(planner_.get());
    if (!lazy || !options_.keepRoadmap || lazy->milestoneCount() > kMaxRoadmap)
      planner_->clear();
    else planner_->clearQuery();
    auto pdef = std::make_shared<ob::ProblemDefinition>(si_);
    ob::ScopedState<> start(si_->getStateSpace()), goal(si_->getStateSpace());
    for (size_t j = 0; j < r.start.size(); ++j) {
      start[j] = r.start[j];
      goal[j] = r.target[j];
    }
    pdef->setStartAndGoalStates(start, goal);
    if (name_ == "prm") pdef->setOptimizationObjective(std::make_shared<TraversalTime>(si_, world_));
    planner_->setProblemDefinition(pdef);
    uint32_t iterations = 0;
    const ob::PlannerTerminationCondition ptc([&] { return budget.exhausted(iterations++); });
    const ob::PlannerStatus status = planner_->solve(ptc);
    if (status == ob::PlannerStatus::EXACT_SOLUTION) {
      auto* path = pdef->getSolutionPath()->as<og::PathGeometric>();
      PathSuggestion s;
      s.agent = name_;
      s.goal = r.goal;
      for (const ob::State* st : path->getStates()) s.waypoints.push_back(toConfig(st, r.start.size()));
      s.waypoints.front() = r.start;
      s.waypoints.back() = r.target;
      offer(std::move(s), *world_.distance, ctx_, board);
    } else {
      ++counts_.failed;
    }
  }

 private:
  static double finestWidth(const OctreeObstacles& o) {
    double w = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < o.leafCount(); ++i) w = std::min(w, o.leaf(uint32_t(i)).hi.x() - o.leaf(uint32_t(i)).lo.x());
    return w;
  }

  void makePlanner() {
    if (name_ == "prm") planner_ = std::make_shared<LinearLazyPRM>(si_);
    else planner_ = std::make_shared<LinearRRTConnect>(si_);
    planner_->setup();
  }

  static constexpr unsigned kMaxRoadmap = 3000;
  std::string name_;
  const AnnotationContext& ctx_;
  AgentOptions options_;
  AgentWorld world_;
  ob::SpaceInformationPtr si_;
  ob::PlannerPtr planner_;
  std::unique_ptr<FclPeer> fcl_;  // fcl-rrt: the latest world for FCL
};

}  // namespace

std::unique_ptr<PlannerAgent> makeSplineAgent(const AnnotationContext& ctx, const AgentOptions& options);
std::unique_ptr<PlannerAgent> makeDirectAgent(const AnnotationContext& ctx);

std::unique_ptr<PlannerAgent> makeAgent(const std::string& name, const AnnotationContext& ctx, const AgentOptions& options) {
  if (name == "prm" || name == "rrt" || name == "fcl-rrt") return std::make_unique<OmplAgent>(name, ctx, options);
  if (name == "spline") return makeSplineAgent(ctx, options);
  if (name == "direct") return makeDirectAgent(ctx);
  throw InputError("unknown planner '" + name + "' (prm, rrt, spline, or the baselines' direct and fcl-rrt)");
}

}  // namespace hg
