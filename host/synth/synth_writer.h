#pragma once
// Writes a synthetic sequence in the dataset layout (host/dataset/dataset.h), a contact-sheet
// preview, and depth sweeps of a hand-held sensor for the offline B-Rep capture.
#include <nlohmann/json.hpp>

#include <functional>
#include <string>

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

// A hand-held depth sensor's path: `count` poses on a loop around the cell centre, looking at
// the static obstacles (320x240, 58 degrees, like consumer depth cameras).
std::vector<Camera> depthSweepPath(const Scene& scene, uint32_t count);
// Writes sweep/cameras/NNNNNN.yml and sweep/depth/NNNNNN.png (16-bit millimetres) under outDir.
void writeDepthSweep(WorkcellRenderer& renderer, const std::vector<Camera>& path,
                     const std::string& outDir, const SynthOptions& opt);

}  // namespace hg
