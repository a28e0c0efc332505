#pragma once
// The `distance` subcommand: reconstructs a sequence up to one frame, then queries the robot's
// distance to that snapshot's octree and to the static B-Reps for random and trajectory poses,
// hierarchically (exact, with a cut-off, as a collision test) against brute force and against the
// people's true geometry, with the speed heuristic and the trajectory's certified segments.
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"

namespace hg {

struct DistanceArgs {
  std::string dataset, backend = "cpu", report, preview, silhouettes = "segment";
  int frame = -1;
  uint32_t poses = 200, brute = 20, fcl = 3, depth = 9;
  double lambda = 0.5, margin = -1, shadowReach = 0.2;
  bool noShadow = false;
  uint64_t seed = 1;
};

CLI::App* addDistanceCommand(CLI::App& app, DistanceArgs& args);
int runDistance(const DistanceArgs& args, const BackendOptions& backend, int threads);

}  // namespace hg
