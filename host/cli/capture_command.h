#pragma once
// The `capture` subcommand: planar B-Reps of the static obstacles from a depth sweep (paper 000
// §2.1), written as OBJ and as the scene JSON that reconstruct and static-occlusion accept
// through --static-breps.
#include <CLI/CLI.hpp>

#include <string>

namespace hg {

struct CaptureArgs {
  std::string sweep, tum, intrinsics, out, scene, report, preview, transform;
  uint32_t every = 1, frames = 0, previewEvery = 0;
  int refine = 3;
  double errorBound = 0.05;
  bool noAlign = false, noRegister = false, noScore = false;
};

CLI::App* addCaptureCommand(CLI::App& app, CaptureArgs& args);
int runCapture(const CaptureArgs& args, int threads);

}  // namespace hg
