#pragma once
// Scoring a reconstruction against the synthetic ground truth: kept beside the server, not in
// it, since a deployed cell has no ground truth.
#include "host/reconstruct/octree_view.h"
#include "host/synth/capsule.h"

namespace hg {

// Voxel counts at the octree's finest resolution against a ground-truth grid of the same size:
// what the reconstruction claims against what is there.
struct OctreeAccuracy {
  uint64_t truth = 0;          // ground-truth occupied voxels
  uint64_t truthFree = 0;      // of them, in a free leaf (false negatives: must be 0 with perfect silhouettes)
  uint64_t truthOccupied = 0;  // of them, in an occupied leaf
  uint64_t occupied = 0;       // voxels in occupied leaves
  double voxelVolume = 0;      // m^3
  double iou() const { return truth + occupied - truthOccupied ? double(truthOccupied) / double(truth + occupied - truthOccupied) : 1.0; }
  double falseNegativeVolume() const { return truthFree * voxelVolume; }
  double excessVolume() const { return (occupied - truthOccupied) * voxelVolume; }
};
OctreeAccuracy octreeAccuracy(const OctreeView& octree, const OccupancyGrid& truth);

}  // namespace hg
