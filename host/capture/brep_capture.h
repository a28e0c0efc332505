#pragma once
// The offline capture end to end (what `hullgraph capture`, the tests and the benchmark run):
// every frame of a depth sweep through plane extraction (on a second thread, one frame ahead),
// fusion in sweep order, the joint refinement, alignment to the cell and the robot, and the
// error bound the conservative copy is grown by.
#include <functional>
#include <nlohmann/json.hpp>
#include <vector>

#include "host/capture/brep_alignment.h"
#include "host/capture/brep_fusion.h"
#include "host/capture/plane_extraction.h"
#include "host/capture/sweep_reader.h"

namespace hg {

struct CaptureOptions {
  PlaneExtractionOptions extraction;
  FusionOptions fusion;
  AlignmentOptions alignment;
  int refineRounds = 3;
  uint32_t every = 1;       // use every k-th frame
  uint32_t maxFrames = 0;   // 0: all
  // How far (metres) a true face may lie outside its captured polygon or off its plane: the
  // conservative copy is grown by it (brep_export.h). Checked against the ground truth's
  // boundary Hausdorff distances in bench/README.md.
  double errorBound = 0.05;
  // After each fused frame: frames done, frames in all, the fusion so far (for previews).
  std::function<void(uint32_t, uint32_t, const BrepFusion&)> progress;
};

struct CaptureResult {
  CapturedBrep brep;             // world frame, roles set
  AlignmentResult alignment;
  FusionStats fusion;
  uint32_t frames = 0;
  std::vector<double> extractMs;  // per frame, plane extraction alone
  double loadMs = 0, fuseMs = 0, refineMs = 0, alignMs = 0, totalMs = 0;
  // With the sweep's true poses: registered (and aligned) camera centres against the truth.
  double poseErrorMeanMm = -1, poseErrorMaxMm = -1, trackedErrorMeanMm = -1, trackedErrorMaxMm = -1;
  std::vector<double> poseErrorMm;  // per frame used, registered

  nlohmann::json toJson() const;
};

CaptureResult captureBrep(const DepthSweep& sweep, const Box3& cell, const RobotModel* robot,
                          const std::vector<double>& q, const CaptureOptions& o = {});

}  // namespace hg
