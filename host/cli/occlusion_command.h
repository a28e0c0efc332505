#pragma once
// The `occlusion` subcommand: robot occlusion masks of a dataset on a backend and with Embree,
// against the dataset's ground truth.
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"

namespace hg {

struct OcclusionArgs {
  std::string dataset, out, backend = "cpu", coverage = "conservative", report;
  uint32_t dilation = 0, frames = 0;
  int previewFrame = -1;
};

CLI::App* addOcclusionCommand(CLI::App& app, OcclusionArgs& args);
int runOcclusion(const OcclusionArgs& args, const BackendOptions& backend, int threads);

}  // namespace hg
