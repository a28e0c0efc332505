#pragma once
// The `occlusion` subcommand (robot occlusion masks of a dataset on a backend and with Embree,
// against the dataset's ground truth) and `static-occlusion` (the static occlusion octree).
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"

namespace hg {

struct OcclusionArgs {
  std::string dataset, out, backend = "cpu", coverage = "conservative", report, staticFile;
  uint32_t dilation = 0, frames = 0;
  int previewFrame = -1;
};

struct StaticOcclusionArgs {
  std::string dataset, out, report, staticBreps;
  uint32_t depth = 9, samples = 100000;
};

CLI::App* addOcclusionCommand(CLI::App& app, OcclusionArgs& args);
int runOcclusion(const OcclusionArgs& args, const BackendOptions& backend, int threads);
// `static-occlusion`: builds, saves and checks the static occlusion octree of a dataset's rig.
CLI::App* addStaticOcclusionCommand(CLI::App& app, StaticOcclusionArgs& args);
int runStaticOcclusion(const StaticOcclusionArgs& args, int threads);

}  // namespace hg
