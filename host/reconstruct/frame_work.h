#pragma once
// Where a frame's octree work goes (issue 16): the nodes octree.check visited, by level and by
// cause, as octree.scan counted them into the tree header; and the changed pixels behind them,
// by camera and by source (the silhouette, the robot mask, isolated speckles of segmentation).
// `reconstruct --report` writes both per frame and summed over the run.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "kernels/octree/octree.h"

namespace hg {

// One level's counts (OctreeLevelStats' per-frame fields).
struct LevelWork {
  uint64_t checked = 0, kept = 0, changed = 0, fresh = 0, splitMixed = 0, splitVisibility = 0, pruned = 0, early = 0;
  std::array<uint64_t, HG_OCT_STAT_CAMERAS> cameraChanged{};
  LevelWork& operator+=(const LevelWork& o);
};

// A frame's (or a run's) counts, level by level.
struct FrameWork {
  std::vector<LevelWork> levels;

  static FrameWork fromHeader(const OctreeTreeHeader& h, uint32_t maxDepth);
  LevelWork total() const;
  FrameWork& operator+=(const FrameWork& o);
  // {checked, rechecked (for a change), new (children of this frame's splits), kept, changed,
  //  split_mixed, split_visibility, pruned, early, camera_changed {name: n}}; with `perLevel`,
  //  "levels": the same per level. `frames` divides every count (1: a frame's own).
  nlohmann::json toJson(const std::vector<std::string>& cameraNames, bool perLevel, double frames = 1) const;
};

// One camera's changed pixels since its previous frame: of the silhouette, of the robot mask,
// and those of the silhouette's that lie in changed regions of at most `speckleArea` pixels
// (8-connected): segmentation noise rather than something moving.
struct PixelChanges {
  uint64_t silhouette = 0, robot = 0, speckle = 0;
  PixelChanges& operator+=(const PixelChanges& o);
  nlohmann::json toJson(double frames = 1) const;
};

constexpr uint32_t kSpeckleArea = 4;

// prev and cur are 0/non-zero masks of width x height; an empty prev counts nothing.
PixelChanges pixelChanges(const std::vector<uint8_t>& prevSil, const std::vector<uint8_t>& sil,
                          const std::vector<uint8_t>& prevRobot, const std::vector<uint8_t>& robot, uint32_t width,
                          uint32_t height, uint32_t speckleArea = kSpeckleArea);

}  // namespace hg
