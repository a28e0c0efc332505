#include "host/cli/run_command.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/error.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/io/png.h"
#include "host/io/time_plot.h"
#include "host/cli/run_media.h"
#include "host/loop/closed_loop.h"
#include "host/reconstruct/octree_export.h"

namespace hg {

using json = nlohmann::json;

CLI::App* addRunCommand(CLI::App& app, RunArgs& a) {
  auto* c = app.add_subcommand("run",
                               "The whole system in a closed loop: cameras, segmentation, octree, distances, the "
                               "blackboard's planners and the robot they drive, judged against the true separation");
  c->add_option("--scene", a.scene, "Scene JSON (default: the embedded default workcell)");
  c->add_option("--frames", a.frames, "Frames to run (default: the scene's)")->check(CLI::Range(1u, 100000u));
  c->add_option("--width", a.width, "Camera image width")->check(CLI::Range(16u, 4096u));
  c->add_option("--height", a.height, "Camera image height")->check(CLI::Range(16u, 4096u));
  c->add_option("--backend", a.backend, "Backend of the camera nodes and the server: cpu, vulkan or opencl");
  c->add_option("--silhouettes", a.silhouettes, "gt (the renderer's person masks) or segment (the camera nodes)")
      ->check(CLI::IsMember({"gt", "segment"}));
  c->add_option("--planners", a.planners, "Agents on the blackboard, comma-separated: prm, rrt, spline");
  c->add_option("--baseline", a.baseline,
                 "Instead of the blackboard: ssm (the straight move to each goal, slowed by v(q), waiting while "
                 "blocked) or moveit (RRT-Connect with FCL, replanning only when its path is invalid)")
      ->check(CLI::IsMember({"ssm", "moveit"}));
  c->add_option("--lambda", a.lambda, "The speed heuristic's distance (metres)")->check(CLI::Range(0.01, 10.0));
  c->add_option("--margin", a.margin, "Certified segments keep more than this from every obstacle (metres)")
      ->check(CLI::Range(0.0, 1.0));
  c->add_option("--depth", a.depth, "Octree depth")->check(CLI::Range(4u, 10u));
  c->add_option("--iterations", a.iterations, "Deterministic mode: planner iterations per agent and frame")
      ->check(CLI::Range(1u, 1000000u));
  c->add_option("--latency", a.latency, "Deterministic mode: seconds charged from capture to the robot acting")
      ->check(CLI::Range(0.0, 10.0));
  c->add_flag("--wall-clock", a.wallClock, "Agents get a time slice each (--agent-ms); the measured compute is charged as latency");
  c->add_option("--agent-ms", a.agentMs, "Wall-clock mode: milliseconds per agent and frame")->check(CLI::Range(0.1, 10000.0));
  c->add_option("--seed", a.seed, "Seed of the planners");
  c->add_option("--fps", a.fps, "Camera and reconstruction frame rate of the loop (0: the scene's); the scene's people keep their timing")
      ->check(CLI::Range(0.0, 120.0));
  c->add_option("--human-speed", a.humanSpeed, "The speed a person may approach at (m/s; ISO 13855: 1.6)")
      ->check(CLI::Range(0.0, 5.0));
  c->add_flag("--quiet", a.quiet, "No per-frame table");
  c->add_option("--out", a.out, "Folder for the plots (run.png) and camera 0's last frame");
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

namespace {

std::vector<std::string> splitList(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

double finiteOr(double v, double fallback) { return std::isfinite(v) ? v : fallback; }

json percentiles(std::vector<double> v) {
  if (v.empty()) return {{"count", 0}};
  std::sort(v.begin(), v.end());
  auto at = [&](double p) { return v[std::min(v.size() - 1, size_t(std::ceil(p * double(v.size()))) - (p > 0 ? 1 : 0))]; };
  return {{"count", v.size()}, {"median", at(0.5)}, {"p99", at(0.99)}, {"max", v.back()}};
}

}  // namespace

int runClosedLoop(const RunArgs& a, const BackendOptions& backendOptions, int threads) {
  auto dev = requireDevice(parseBackend(a.backend), backendOptions);
  Scene scene = a.scene.empty() ? defaultScene() : loadScene(a.scene);
  scene.setImageSize(a.width, a.height);
  if (a.fps > 0) {
    const double duration = scene.frames / scene.fps;
    scene.fps = a.fps;
    scene.frames = uint32_t(std::max(1.0, std::round(duration * a.fps)));
  }
  ClosedLoopOptions o;
  o.frames = a.frames;
  o.silhouettes = a.silhouettes;
  o.planners = a.baseline == "ssm" ? std::vector<std::string>{"direct"}
               : a.baseline == "moveit" ? std::vector<std::string>{"fcl-rrt"}
                                        : splitList(a.planners);
  o.separation.lambda = a.lambda;
  o.separation.humanSpeed = a.humanSpeed;
  o.margin = a.margin;
  o.depth = a.depth;
  o.deterministic = !a.wallClock;
  o.iterations = a.iterations;
  o.latency = a.latency;
  o.agentMs = a.agentMs;
  o.seed = a.seed;
  o.threads = threads;
  std::unique_ptr<OutputFolder> outDir;
  if (!a.out.empty()) outDir = std::make_unique<OutputFolder>(a.out);
  ClosedLoop loop(*dev, scene, o);
  std::string plannerList;
  for (const auto& p : o.planners) plannerList += (plannerList.empty() ? "" : ",") + p;
  std::printf("run: %s, %u frames at %.0f fps, %zu cameras %ux%u, %s silhouettes, depth %u, backend %s, planners %s, "
              "%s mode (%s)\n",
              scene.name.c_str(), loop.frames(), scene.fps, scene.cameras.size(), a.width, a.height, a.silhouettes.c_str(),
              a.depth, a.backend.c_str(), plannerList.c_str(), a.wallClock ? "wall-clock" : "deterministic",
              a.wallClock ? "measured latency" : ("latency " + std::to_string(a.latency) + " s, " +
                                                   std::to_string(a.iterations) + " iterations per agent").c_str());
  if (!a.quiet)
    std::printf("%5s %6s | %7s %6s %6s %6s | %6s %5s %5s %5s | %5s | %7s | %5s %s\n", "frame", "t", "percept", "world",
                "annot", "plan", "d(q)", "v(q)", "cap", "speed", "valid", "true_d", "goals", "path");
  std::vector<LoopFrame> frames;
  std::unique_ptr<RunMedia> media;
  if (!a.out.empty()) media = std::make_unique<RunMedia>(a.out, scene.cameras[0], scene.fps, loop.frames());
  std::vector<Eigen::Vector3d> flange;
  ProgressBar bar("run", loop.frames());
  while (loop.done() < loop.frames()) {
    frames.push_back(loop.step());
    const LoopFrame& f = frames.back();
    if (media) {
      flange.push_back(scene.robot.frames(f.q).back().translation());
      media->add(f.frame, loop.image(0).rgb, projectOccupied(loop.snapshot()->octree(), scene.cameras[0]), flange);
    }
    if (!a.quiet)
      std::printf("%5u %6.2f | %7.1f %6.1f %6.1f %6.1f | %6.3f %5.2f %5.2f %5.2f | %2u/%-2u | %7.3f | %5u %s\n", f.frame,
                  f.time, f.perceptionMs, f.worldMs, f.annotateMs, f.planMs, f.distance, f.heuristic, f.cap, f.jointSpeed,
                  f.validPaths, f.suggestions, finiteOr(f.trueSeparation, 99), f.goalsReached,
                  f.following.empty() ? (f.moving ? "-" : "(stopped)") : f.following.c_str());
    bar.update(loop.done());
  }
  bar.finish();
  const LoopTotals& T = loop.totals();
  std::printf("run: %u goals reached in %.1f s simulated; contacts while moving %llu, with a stopped arm %llu; "
              "true separation while moving min %.3f m, protective separation S_p undercut in %llu of %llu control "
              "periods (min margin %.3f m); speed above the cap %llu; mean joint speed %.2f of the limits, moving %.0f%% of "
              "the time\n",
              T.goalsReached, T.simulatedTime, (unsigned long long)T.contactsMoving, (unsigned long long)T.contactsStopped,
              finiteOr(T.minSeparationMoving, 99), (unsigned long long)T.protectiveViolations,
              (unsigned long long)T.controlSteps, finiteOr(T.minProtective, 99), (unsigned long long)T.capExceeded,
              T.meanSpeed, 100 * T.movingTime / std::max(1e-9, T.simulatedTime));
  json agents = json::array();
  for (const auto& ag : loop.agents()) {
    const AgentCounts& c = ag->counts();
    std::printf("  agent %-6s: %llu requests, %llu posted, %llu replaced, %llu failed, %llu distance queries, %.0f ms\n",
                ag->name().c_str(), (unsigned long long)c.requests, (unsigned long long)c.posted,
                (unsigned long long)c.replaced, (unsigned long long)c.failed, (unsigned long long)c.queries, c.busyMs);
    agents.push_back({{"name", ag->name()}, {"requests", c.requests}, {"posted", c.posted}, {"replaced", c.replaced},
                      {"failed", c.failed}, {"queries", c.queries}, {"busy_ms", c.busyMs}});
  }
  const ExecutionCounts& ec = loop.execution().counts();
  std::vector<double> annotate, plan, perception, pathLatency;
  uint32_t framesWithoutPath = 0;
  for (const LoopFrame& f : frames) {
    annotate.push_back(f.annotateMs);
    plan.push_back(f.planMs);
    perception.push_back(f.perceptionMs);
    if (f.pathLatencyMs >= 0) pathLatency.push_back(f.pathLatencyMs);
    else ++framesWithoutPath;
  }
  std::printf("  execution: %llu decisions, %llu switches, %llu without a valid path, %llu with valid paths but no speed on "
              "them, %llu faster paths refused at a corner; snapshot -> valid annotated path %s ms median (%u frames had none)\n",
              (unsigned long long)ec.decisions, (unsigned long long)ec.switches, (unsigned long long)ec.noPath,
              (unsigned long long)ec.noSpeed,
              (unsigned long long)ec.cornerRefused,
              pathLatency.empty() ? "-" : std::to_string(percentiles(pathLatency)["median"].get<double>()).c_str(),
              framesWithoutPath);
  if (!a.out.empty()) {
    std::vector<double> t, d, v, cap, speed, sep;
    for (const LoopFrame& f : frames) {
      t.push_back(f.time);
      d.push_back(f.distance);
      v.push_back(f.heuristic);
      cap.push_back(f.cap);
      speed.push_back(f.jointSpeed);
      sep.push_back(finiteOr(f.trueSeparation, 5));
    }
    std::vector<double> goals;
    for (const LoopFrame& f : frames) goals.push_back(f.goalsReached);
    const double maxGoals = std::max(1.0, goals.empty() ? 1.0 : goals.back());
    writeTimePlot(a.out + "/run.png", t,
                  {{"distance (m)", {{"d(q), reconstruction", d, {0.1f, 0.3f, 0.9f}}, {"true separation", sep, {0.9f, 0.2f, 0.1f}}}, 0, 2},
                   {"speed (fraction of the joint limits)", {{"v(q) = min(1, d/lambda)", v, {0.1f, 0.6f, 0.2f}}, {"cap", cap, {0.6f, 0.4f, 0.0f}}, {"executed", speed, {0.1f, 0.1f, 0.1f}}}, 0, 1},
                   {"goals reached", {{"goals", goals, {0.5f, 0.1f, 0.6f}}}, 0, maxGoals}});
    writePng(a.out + "/camera0-last.png", loop.image(0).rgb);
    for (const std::string& f : media->finish()) std::printf("  wrote %s\n", f.c_str());
    std::printf("  wrote %s/run.png, %s/camera0-last.png\n", a.out.c_str(), a.out.c_str());
  }
  json perFrame = json::array();
  for (const LoopFrame& f : frames)
    perFrame.push_back({{"frame", f.frame}, {"t", f.time}, {"perception_ms", f.perceptionMs}, {"world_ms", f.worldMs},
                        {"annotate_ms", f.annotateMs}, {"plan_ms", f.planMs}, {"path_latency_ms", f.pathLatencyMs},
                        {"latency_s", f.latency}, {"d", f.distance}, {"v", f.heuristic}, {"cap", f.cap},
                        {"joint_speed", f.jointSpeed}, {"true_separation", finiteOr(f.trueSeparation, -1)},
                        {"valid_paths", f.validPaths}, {"suggestions", f.suggestions}, {"goals", f.goalsReached},
                        {"following", f.following}, {"q", f.q}});
  const SeparationParams& sp = loop.context().separation;
  writeReport(a.report,
              {{"command", "run"},
               {"scene", scene.name},
               {"frames", T.frames},
               {"mode", a.wallClock ? "wall-clock" : "deterministic"},
               {"planners", o.planners},
               {"baseline", a.baseline},
               {"silhouettes", a.silhouettes},
               {"backend", a.backend},
               {"separation", {{"human_speed", sp.humanSpeed}, {"reaction_time", sp.reactionTime}, {"intrusion", sp.intrusion},
                               {"lambda", sp.lambda}, {"margin", a.margin},
                               {"S_p", "v_h (T_r + T_s) + v_r T_r + B + C, T_s and B of braking from the current speed"}}},
               {"goals_reached", T.goalsReached},
               {"contacts_moving", T.contactsMoving},
               {"contacts_stopped", T.contactsStopped},
               {"protective_violations", T.protectiveViolations},
               {"cap_exceeded", T.capExceeded},
               {"control_steps", T.controlSteps},
               {"min_separation", finiteOr(T.minSeparation, -1)},
               {"min_separation_moving", finiteOr(T.minSeparationMoving, -1)},
               {"min_protective_margin", finiteOr(T.minProtective, -1)},
               {"mean_joint_speed", T.meanSpeed},
               {"moving_fraction", T.movingTime / std::max(1e-9, T.simulatedTime)},
               {"annotate_ms", percentiles(annotate)},
               {"plan_ms", percentiles(plan)},
               {"perception_ms", percentiles(perception)},
               {"path_latency_ms", percentiles(pathLatency)},
               {"frames_without_path", framesWithoutPath},
               {"execution", {{"decisions", ec.decisions}, {"switches", ec.switches}, {"no_path", ec.noPath}, {"no_speed", ec.noSpeed},
                              {"corner_refused", ec.cornerRefused}}},
               {"agents", agents},
               {"per_frame", perFrame}});
  // The safety properties are the run's verdict: a contact while the arm moves, a person closer
  // than the protective separation, or a speed above the cap in force fails it.
  if (T.contactsMoving || T.protectiveViolations || T.capExceeded) {
    std::fprintf(stderr, "hullgraph: run: safety violated (%llu contacts while moving, %llu periods below S_p, %llu above the cap)\n",
                 (unsigned long long)T.contactsMoving, (unsigned long long)T.protectiveViolations,
                 (unsigned long long)T.capExceeded);
    return 1;
  }
  return 0;
}

}  // namespace hg
