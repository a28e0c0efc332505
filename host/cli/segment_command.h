#pragma once
// The `segment` subcommand: the camera nodes' segmentation of a dataset (scored against its
// ground truth, beside OpenCV's background subtractors on the same frames), or of a plain video
// file or image folder without calibration.
#include <CLI/CLI.hpp>

#include <string>

#include "backends/backends.h"
#include "host/cli/cli_common.h"

namespace hg {

struct SegmentArgs {
  std::string dataset, video, images, out, backend = "cpu", report, peers;
  int camera = -1;
  uint32_t frames = 0, stripFrames = 4, spatial = 2;
  int training = -1;  // -1: 1.5 s of the input's frame rate
  double sigma = 10, fps = 0;
  bool noRobotHue = false, noSilhouettes = false;
  BackgroundArgs background;
};

CLI::App* addSegmentCommand(CLI::App& app, SegmentArgs& args);
int runSegment(const SegmentArgs& args, const BackendOptions& backend);

}  // namespace hg
