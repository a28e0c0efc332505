#pragma once
// The `run` subcommand: the whole system in a closed loop (host/loop/closed_loop.h) on a scene,
// with a per-frame table, plots, and a JSON report.
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"

namespace hg {

struct RunArgs {
  std::string scene, backend = "cpu", out, report, silhouettes = "gt", planners = "prm,rrt,spline", baseline;
  uint32_t frames = 0, width = 320, height = 180, depth = 8, iterations = 200;
  double lambda = 0.5, latency = 0.05, agentMs = 15, margin = 0.02, fps = 15, humanSpeed = 1.6;
  bool wallClock = false, quiet = false;
  uint64_t seed = 1;
};

CLI::App* addRunCommand(CLI::App& app, RunArgs& args);
int runClosedLoop(const RunArgs& args, const BackendOptions& backend, int threads);

}  // namespace hg
