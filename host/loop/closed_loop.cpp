#include "host/loop/closed_loop.h"

#include <chrono>
#include <cmath>
#include <mutex>
#include <thread>

#include "engine/error.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/occlusion/static_occlusion.h"
#include "host/segment/camera_node.h"
#include "host/server/server.h"

namespace hg {

namespace {
using Clock = std::chrono::steady_clock;
double msSince(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

std::vector<PolygonMesh> staticMeshes(const Scene& s) {
  std::vector<PolygonMesh> m;
  for (const StaticObstacle& o : s.statics) m.push_back(o.mesh);
  return m;
}

struct Pending {
  double at;
  std::shared_ptr<const PlanningWorld> world;
  std::vector<PathSuggestion> board;
};
}  // namespace

struct ClosedLoop::Impl {
  Impl(Device& dev, const Scene& s, const ClosedLoopOptions& o)
      : device(dev), renderer(s, o.threads), truth(s), breps(staticMeshes(s).empty() ? nullptr
                                                                                    : std::make_shared<const BrepHierarchy>(staticMeshes(s))) {}
  Device& device;
  WorkcellRenderer renderer;
  GroundTruthSeparation truth;
  std::shared_ptr<const BrepHierarchy> breps;
  std::unique_ptr<Server> server;
  std::unique_ptr<OcclusionPipeline> masks;
  std::vector<std::unique_ptr<CameraNode>> nodes;
  std::vector<QuadtreePyramid> pyramids;
  std::vector<CameraImage> images;
  std::unique_ptr<PathAnnotator> annotator;
  std::unique_ptr<WorldDistance> here;
  std::deque<Pending> pending;
  std::shared_ptr<const Reconstruction> snapshot;
  bool inContact = false;
  double speedSum = 0;
};

ClosedLoop::ClosedLoop(Device& device, const Scene& scene, const ClosedLoopOptions& options)
    : scene_(scene), options_(options) {
  if (scene.robot.dof() == 0) throw InputError("the scene has no robot for the planners to drive");
  if (scene.task.goals.empty()) throw InputError("the scene's robot has no task (robot.task.goals_deg) nor trajectory");
  if (options.silhouettes != "gt" && options.silhouettes != "segment")
    throw InputError("silhouettes must be gt or segment, not '" + options.silhouettes + "'");
  if (options.planners.empty()) throw InputError("no planners");
  if (!(options.controlPeriod > 0) || options.controlPeriod > 1.0 / scene.fps)
    throw InputError("the control period must be positive and at most a frame period");
  frames_ = options.frames ? options.frames : scene.frames;
  ctx_ = AnnotationContext::of(scene_.robot);
  ctx_.separation = options.separation;
  ctx_.margin = options.margin;
  ctx_.period = options.controlPeriod;
  ctx_.framePeriod = 1.0 / scene.fps;
  impl_ = std::make_unique<Impl>(device, scene, options);
  Workcell wc;
  wc.cameras = scene.cameras;
  wc.cell = scene.cell;
  wc.robot = scene.robot;
  const std::vector<PolygonMesh> statics = staticMeshes(scene);
  wc.statics = std::make_shared<const StaticOcclusion>(
      StaticOcclusion::build(scene.cameras, statics, scene.cell, std::min(options.depth, 8u), options.threads));
  wc.depth = options.depth;
  wc.unknownDepth = options.unknownDepth < 0 ? int(options.depth) - 1 : options.unknownDepth;
  impl_->server = std::make_unique<Server>(device, std::move(wc));
  impl_->masks = std::make_unique<OcclusionPipeline>(device, scene.cameras, scene.robot, impl_->server->workcell().robotMasks,
                                                     nullptr, /*keepMasks=*/true, MaskSource::Raster, /*pyramids=*/false);
  if (options.silhouettes == "segment") {
    SegmentOptions so;
    so.setFrameRate(scene.fps);
    so.trainingFrames = uint32_t(std::lround(scene.startup * scene.fps));
    so.robotHue = true;
    for (int k = 0; k < 3; ++k) so.robotColour[k] = uint8_t(std::clamp(std::lround(scene.robot.color[k] * 255.0), 0L, 255L));
    CameraNodeOutputs out;
    out.silhouette = true;
    out.abstention = true;
    for (const Camera& c : scene.cameras) impl_->nodes.push_back(std::make_unique<CameraNode>(device, c.width, c.height, so, true, out));
  }
  impl_->pyramids.resize(scene.cameras.size());
  impl_->images.resize(scene.cameras.size());
  const unsigned threads = options.threads > 0 ? unsigned(options.threads) : std::max(1u, std::thread::hardware_concurrency());
  impl_->annotator = std::make_unique<PathAnnotator>(ctx_, threads);
  impl_->here = std::make_unique<WorldDistance>(scene_.robot, ctx_.cutoff());
  for (size_t i = 0; i < options.planners.size(); ++i) {
    AgentOptions ao;
    ao.seed = options.seed * 1000 + i;
    agents_.push_back(makeAgent(options.planners[i], ctx_, ao));
  }
  controller_ = std::make_unique<RobotController>(ctx_.limits, scene.jointsAt(0), options.controlPeriod);
  exec_ = std::make_unique<ExecutionAgent>(ctx_, *controller_, scene_.task);
}

ClosedLoop::~ClosedLoop() = default;

const CameraImage& ClosedLoop::image(size_t c) const { return impl_->images.at(c); }
const std::shared_ptr<const Reconstruction>& ClosedLoop::snapshot() const { return impl_->snapshot; }

LoopFrame ClosedLoop::step() {
  Impl& m = *impl_;
  LoopFrame out;
  out.frame = frame_;
  out.time = scene_.time(frame_);
  const double t0 = out.time, period = 1.0 / scene_.fps;
  const Config q = controller_->q();
  const size_t nc = scene_.cameras.size();

  // What the cameras see, with the robot where it is: the world, not the camera PCs' work.
  m.renderer.setState(t0, q);
  for (size_t c = 0; c < nc; ++c) m.images[c] = m.renderer.render(uint32_t(c));

  // Perception: the camera nodes (or ground-truth silhouettes) and the server.
  auto t = Clock::now();
  m.masks->run(q);
  FrameInputs in;
  in.cameras.resize(nc);
  for (size_t c = 0; c < nc; ++c) {
    const Camera& cam = scene_.cameras[c];
    in.cameras[c].captureTime = t0;
    in.cameras[c].q = q;
    if (options_.silhouettes == "gt") {
      const QuadtreeLayout layout(cam.width, cam.height);
      const std::vector<uint8_t> grown = growMask(m.images[c].person, cam.width, cam.height);
      m.pyramids[c] = QuadtreePyramid(layout, quadtreeReference(layout, grown.data(),
                                                                frame_ ? m.pyramids[c].words().data() : nullptr));
      in.cameras[c].silhouette = &m.pyramids[c];
    } else {
      m.nodes[c]->step(m.images[c].rgb.rgb.data(), m.masks->mask(c).data());
      in.cameras[c].silhouette = &m.nodes[c]->pyramid();
      in.cameras[c].abstain = &m.nodes[c]->abstentionPyramid();
    }
  }
  const std::shared_ptr<const Reconstruction> snap = m.server->step(in);
  m.snapshot = snap;
  out.perceptionMs = msSince(t);

  // The planning world: the octree without the arm (its margin and shadow at q) and the B-Reps.
  t = Clock::now();
  SelfFilter filter;
  filter.robot = &scene_.robot;
  filter.q = q;
  filter.margin = options_.selfMargin;
  filter.cameras = scene_.cameras;
  for (size_t c = 0; c < nc; ++c) filter.masks.push_back(m.masks->mask(c));
  filter.statics = m.server->workcell().statics.get();
  auto world = std::make_shared<PlanningWorld>();
  world->frame = frame_;
  world->captureTime = t0;
  world->octree = std::make_shared<const OctreeObstacles>(snap->octree(), filter);
  world->breps = m.breps;
  out.worldMs = msSince(t);
  // Annotation, then the agents, from where the robot is to the goal it heads for.
  t = Clock::now();
  const uint32_t goal = exec_->planningGoal();
  auto hasValid = [&] {
    for (const PathSuggestion& s : board_.forGoal(goal))
      if (s.valid && s.checkedFrame == frame_) return true;
    return false;
  };
  // The latency the annotation assumes must be known before it runs: deterministic mode charges
  // the fixed figure, wall-clock mode last frame's measured one (then this frame's is charged).
  world->availableAt = t0 + (options_.deterministic ? options_.latency : std::max(lastLatency_, 0.0));
  std::shared_ptr<const PlanningWorld> published = world;
  m.annotator->annotate(board_, published);
  out.annotateMs = msSince(t);
  if (hasValid()) out.pathLatencyMs = out.annotateMs;
  t = Clock::now();
  PlanningRequest req{goal, q, scene_.task.goals[goal], published};
  if (options_.deterministic) {
    // One after the other, a budget of iterations each: the same run for the same seed.
    for (auto& a : agents_) {
      AgentBudget b;
      b.iterations = options_.iterations;
      a->work(req, board_, b);
      if (out.pathLatencyMs < 0 && hasValid()) out.pathLatencyMs = out.annotateMs + msSince(t);
    }
  } else {
    // Concurrently, each on its own thread with its own distance query against the same
    // world, until the time slice ends; the first valid path on the board stops the clock.
    AgentBudget b;
    b.deadline = Clock::now() + std::chrono::microseconds(int64_t(options_.agentMs * 1000));
    std::mutex first;
    std::vector<std::thread> pool;
    for (auto& a : agents_)
      pool.emplace_back([&, agent = a.get()] {
        agent->work(req, board_, b);
        std::lock_guard<std::mutex> lock(first);
        if (out.pathLatencyMs < 0 && hasValid()) out.pathLatencyMs = out.annotateMs + msSince(t);
      });
    for (auto& th : pool) th.join();
  }
  m.annotator->annotate(board_, published);
  board_.prune(options_.keepPerGoal);
  out.planMs = msSince(t);
  const double compute = (out.perceptionMs + out.worldMs + out.annotateMs + out.planMs) / 1000;
  out.latency = options_.deterministic ? options_.latency : compute;
  lastLatency_ = std::max(compute, 0.9 * lastLatency_);  // a decaying maximum: the age bound must not trail a slow frame
  for (const PathSuggestion& s : board_.all()) {
    ++out.suggestions;
    if (s.valid && s.checkedFrame == frame_ && s.goal == goal) ++out.validPaths;
  }
  m.pending.push_back({t0 + out.latency, published, board_.all()});

  m.here->use(published);
  out.distance = (*m.here)(q);
  out.heuristic = speedFactor(out.distance, ctx_.separation.lambda);

  // The next frame period under control.
  const uint32_t steps = uint32_t(std::lround(period / options_.controlPeriod));
  const double dt = period / steps;
  out.trueSeparation = std::numeric_limits<double>::infinity();
  out.protective = std::numeric_limits<double>::infinity();
  const SeparationParams& sp = ctx_.separation;
  for (uint32_t k = 0; k < steps; ++k) {
    const double tk = t0 + k * dt;
    while (!m.pending.empty() && m.pending.front().at <= tk + 1e-12) {
      exec_->decide(m.pending.front().world, m.pending.front().board);
      m.pending.pop_front();
    }
    const uint32_t before = exec_->goal();
    exec_->step(tk + dt);
    if (exec_->goal() != before) board_.retireGoal(before);
    const RobotController& ctl = *controller_;
    const double frac = ctl.jointSpeedFraction();
    out.jointSpeed = std::max(out.jointSpeed, frac);
    if (frac > ctl.cap() + 1e-6 && !ctl.braking()) ++totals_.capExceeded;
    const TrueSeparation sep = m.truth.at(ctl.q(), tk + dt);
    const double d = sep.min();
    out.trueSeparation = std::min(out.trueSeparation, d);
    totals_.minSeparation = std::min(totals_.minSeparation, d);
    const bool moving = ctl.moving();
    if (d <= 0 && !m.inContact) ++(moving ? totals_.contactsMoving : totals_.contactsStopped);
    m.inContact = d <= 0;
    if (moving) {
      // S_p = v_h (T_r + T_s) + v_r T_r + B + C with T_s and B of braking from the current speed.
      double ts = 0;
      for (size_t j = 0; j < ctl.velocity().size(); ++j)
        ts = std::max(ts, std::abs(ctl.velocity()[j]) / ctx_.limits.acceleration[j]);
      const double vr = pointSpeedBound(ctl.velocity(), ctx_.radii);
      const double Sp = sp.humanSpeed * (sp.reactionTime + ts) + vr * sp.reactionTime + 0.5 * vr * ts + sp.intrusion;
      out.protective = std::min(out.protective, d - Sp);
      totals_.minProtective = std::min(totals_.minProtective, d - Sp);
      totals_.minSeparationMoving = std::min(totals_.minSeparationMoving, d);
      if (d < Sp) ++totals_.protectiveViolations;
      totals_.movingTime += dt;
    }
    m.speedSum += frac;
    ++totals_.controlSteps;
  }
  out.cap = controller_->cap();
  out.moving = controller_->moving();
  out.following = exec_->followingAgent();
  out.goalsReached = exec_->counts().goalsReached;
  out.q = controller_->q();
  ++frame_;
  totals_.frames = frame_;
  totals_.goalsReached = out.goalsReached;
  totals_.simulatedTime = frame_ * period;
  totals_.meanSpeed = totals_.controlSteps ? m.speedSum / double(totals_.controlSteps) : 0;
  return out;
}

}  // namespace hg
