#pragma once
// The `synth` (render a synthetic workcell dataset) and `dataset` (validate one) subcommands.
#include <CLI/CLI.hpp>

#include <string>

namespace hg {

struct SynthArgs {
  std::string scene, out, preview, report;
  uint32_t frames = 0, width = 0, height = 0, sweep = 0, previewFrame = 0;
  std::string sweepSize = "640x480";  // WxH of the depth sweep
  int pngLevel = 1;
  bool noGroundTruth = false, printScene = false;
  bool sweepPerfect = false;     // no depth noise, no tracking error
  bool sweepWorldFrame = false;  // tracked poses in the world frame instead of the tracker's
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
