#pragma once
// Writes a synthetic sequence in the dataset layout (host/dataset/dataset.h), a contact-sheet
// preview, and depth sweeps of a hand-held sensor for the offline B-Rep capture.
#include <nlohmann/json.hpp>

#include <functional>
#include <string>

#include "host/synth/depth_sensor_model.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"

namespace hg {

struct SynthOptions {
  std::string outDir;
  bool groundTruth = true;
  int pngLevel = 1;
  int threads = 0;
  std::function<void(uint32_t done, uint32_t total)> progress;
};

struct SynthStats {
  uint32_t frames = 0, cameras = 0, width = 0, height = 0;
  double renderSeconds = 0, writeSeconds = 0, totalSeconds = 0;
  uint64_t rays = 0;
  double megaraysPerSecond() const { return renderSeconds > 0 ? rays / renderSeconds * 1e-6 : 0; }
  nlohmann::json toJson() const;
};

// Renders scene.frames frames of every camera into outDir (created if missing): scene.json
// (self-contained), cameras/cam_XX.yml, frames/cam_XX/NNNNNN.png, robot/joints.csv and, with
// groundTruth, gt/cam_XX/NNNNNN_{person,robot,static,depth}.png and gt/capsules.csv.
SynthStats writeDataset(const Scene& scene, const nlohmann::json& sceneJson, const SynthOptions& opt);

// One image of every camera at `frame`, scaled to thumbWidth wide, tiled in a grid, with the
// ground truth drawn over it: people red, robot blue, static obstacles outlined green.
RgbImage contactSheet(const Scene& scene, WorkcellRenderer& renderer, uint32_t frame,
                      uint32_t thumbWidth);

// A hand-held depth sensor's path: `count` poses on a loop around the cell centre at chest
// height, looking at the static obstacles, width x height with a 58 degree horizontal field of
// view (like consumer depth cameras and phones' depth streams).
std::vector<Camera> depthSweepPath(const Scene& scene, uint32_t count, uint32_t width = 640, uint32_t height = 480);

struct SweepOptions {
  DepthNoiseModel noise;        // applied to every rendered frame
  TrackingErrorModel tracking;  // applied to the path: the poses written to cameras/
  bool worldFrame = false;      // write the tracked poses in the world frame, not the tracker's
  uint64_t seed = 1;            // the scene's; frame i's noise and the tracker's drift derive from it
  // Neither noise nor tracking error (the reference run).
  static SweepOptions perfect();
};

struct SweepStats {
  uint32_t frames = 0, width = 0, height = 0;
  double missingFraction = 0;  // of all pixels, after the noise model (0 = missing)
  Eigen::Isometry3d trackerToWorld = Eigen::Isometry3d::Identity();
};

// Renders the path's depth at the renderer's current frame and writes, under outDir/sweep
// (replacing an earlier sweep whole; anything else there is refused):
//   cameras/NNNNNN.yml  the tracked poses (what a capture sees), in the tracker's frame (see
//                       trackerFrame: gravity-aligned, origin and heading of the first true pose)
//                       or, with worldFrame, the world frame;
//   truth/NNNNNN.yml    the true world poses, for scoring;
//   depth/NNNNNN.png    the noisy depth, 16-bit millimetres, 0 = missing;
//   sweep.json          frames, width, height, depth_scale (0.001), frame ("tracker" | "world"),
//                       tracker_to_world (4x4 row-major, the identity with worldFrame), noise,
//                       tracking, seed.
// opt.pngLevel and opt.progress (per frame) are used. Throws InputError for an empty path or a
// folder it cannot write.
SweepStats writeDepthSweep(WorkcellRenderer& renderer, const std::vector<Camera>& path, const std::string& outDir,
                           const SynthOptions& opt, const SweepOptions& sweep = {});

}  // namespace hg
