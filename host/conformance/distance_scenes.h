#pragma once
// Scenes for the distance queries' tests and conformance cases: octrees in the kernels' layout
// built by hand or at random (mostly free, like a workcell), random poses within the joint
// limits, and a few static B-Reps with a zero-area face.
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "host/io/mesh_io.h"
#include "host/reconstruct/octree_view.h"
#include "host/robot/robot.h"

namespace hg {

// The cell every scene's octree spans.
Box3 distanceSceneCell();

// An octree built by hand: decide(d, x, y, z) gives a node's state, or -1 to split it (nodes at
// maxDepth are leaves whatever it says).
struct HandTree {
  std::vector<uint32_t> words;
  uint32_t depth = 0;

  using Decide = std::function<int(uint32_t d, uint32_t x, uint32_t y, uint32_t z)>;
  HandTree(uint32_t maxDepth, const Decide& decide);
  OctreeView view() const;

 private:
  uint32_t allocate(uint32_t n);
  void set(uint32_t n, uint32_t child, uint32_t state);
  void fill(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z, const Decide& decide);
};

// Splits likelier near the top; leaves 93 % free, 4 % occupied, 3 % unknown.
HandTree randomTree(std::mt19937& rng, uint32_t depth);
std::vector<double> randomPose(std::mt19937& rng, const RobotModel& robot);
// A table, a shelf and a post (boxes), and a sliver obstacle: one zero-area face and one face of
// two vertices (skipped).
std::vector<PolygonMesh> someBreps();

}  // namespace hg
