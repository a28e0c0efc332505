#pragma once
// The `synth` (render a synthetic workcell dataset) and `dataset` (validate one) subcommands.
#include <CLI/CLI.hpp>

#include <string>

namespace hg {

struct SynthArgs {
  std::string scene, out, preview, report;
  uint32_t frames = 0, width = 0, height = 0, sweep = 0, previewFrame = 0;
  int pngLevel = 1;
  bool noGroundTruth = false, printScene = false;
};

struct DatasetArgs {
  std::string dir, report;
  bool quick = false;
};

CLI::App* addSynthCommand(CLI::App& app, SynthArgs& args);
CLI::App* addDatasetCommand(CLI::App& app, DatasetArgs& args);
int runSynth(const SynthArgs& args, int threads);
int runDataset(const DatasetArgs& args);

}  // namespace hg
