#pragma once
// Where the false negatives of a reconstruction come from: for every ground-truth occupied voxel
// that came out free, the camera whose vote freed it and what that camera's pixels under the
// voxel were. A diagnostic of the synthetic sequences (it needs ground truth), kept beside the
// scoring.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "engine/camera.h"
#include "host/reconstruct/octree_view.h"
#include "host/synth/capsule.h"

namespace hg {

// Why the freeing camera saw background where the person is, judged at the person's pixels
// under the voxel that the silhouette calls background (the most frequent cause among them).
enum class MissCause : uint8_t {
  DarkBackground,   // the per-pixel network matched a dark background pattern (max channel < 48)
  SimilarColour,    // ... matched a brighter background pattern: clothes close to the background
  WeakModel,        // ... matched, but the background's weights are low (recently learned or changed)
  SpatialNetwork,   // the per-pixel network said foreground; the spatial network removed it
  RobotMask,        // inside the camera's robot mask, judged the robot by its hue
  OffMask,          // no person pixel under the voxel in that camera (the mask's edge)
  Unattributed,     // no camera's free vote is kept on the leaf
  Count
};
const char* missCauseName(MissCause c);

// One camera's images of the frame, as the camera node saw them.
struct MissCameraView {
  const Camera* camera = nullptr;
  const uint8_t* rgb = nullptr;          // packed RGB
  const uint8_t* person = nullptr;       // ground-truth person mask (non-zero = person)
  const uint8_t* silhouette = nullptr;   // the camera node's silhouette (0 / 255)
  const uint8_t* bnnProbability = nullptr;
  const uint8_t* robotMask = nullptr;    // may be null
  const uint8_t* model = nullptr;        // segment_params.h layout, `patterns` patterns
  uint32_t patterns = 0;
};

struct MissTally {
  // voxels[camera][cause]; the last row counts voxels no camera is named for.
  std::vector<std::array<uint64_t, size_t(MissCause::Count)>> voxels;
  // The camouflaged pixels' colour distance to the background pattern they matched (levels,
  // Euclidean RGB, last bin 63+) and that pattern's brightness (max channel / 8).
  std::array<uint64_t, 64> distance{};
  std::array<uint64_t, 32> brightness{};
  uint64_t frames = 0;  // frames with a false negative
  double voxelVolume = 0;
  void add(const MissTally& o);
  uint64_t total() const;
};

// Tallies the false negatives of one frame. `cameras` in the rig's order (the octree's camera
// indices).
MissTally analyseMisses(const OctreeView& octree, const OccupancyGrid& truth, const std::vector<MissCameraView>& cameras);

// A printable table: causes in rows (litres and share), then the cameras that freed most.
std::string formatMissTable(const MissTally& t, const std::vector<Camera>& cameras);

}  // namespace hg
