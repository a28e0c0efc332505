#include "host/conformance/distance_scenes.h"

#include <algorithm>

#include "kernels/octree/octree_params.h"

namespace hg {

Box3 distanceSceneCell() { return {{-2, -2, 0}, {2, 2, 2.5}}; }

HandTree::HandTree(uint32_t maxDepth, const Decide& decide) : depth(maxDepth) {
  words.assign(HG_OCT_HEADER_WORDS, 0);
  allocate(1);
  fill(0, 0, 0, 0, 0, decide);
}

OctreeView HandTree::view() const { return OctreeView(words, distanceSceneCell(), depth, depth); }

uint32_t HandTree::allocate(uint32_t n) {
  const uint32_t first = uint32_t((words.size() - HG_OCT_HEADER_WORDS) / HG_OCT_NODE_WORDS);
  for (uint32_t i = 0; i < n; ++i) words.insert(words.end(), {0u, HG_OCT_UNKNOWN, HG_OCT_VOTES_NONE});
  return first;
}

void HandTree::set(uint32_t n, uint32_t child, uint32_t state) {
  words[HG_OCT_HEADER_WORDS + HG_OCT_NODE_WORDS * n + HG_OCT_N_CHILD] = child;
  words[HG_OCT_HEADER_WORDS + HG_OCT_NODE_WORDS * n + HG_OCT_N_RESULT] = state;
}

void HandTree::fill(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z, const Decide& decide) {
  const int s = d == depth ? std::max(decide(d, x, y, z), 0) : decide(d, x, y, z);
  if (s >= 0) {
    set(n, 0, uint32_t(s));
    return;
  }
  const uint32_t first = allocate(8);
  set(n, first, HG_OCT_MIXED);
  for (uint32_t i = 0; i < 8; ++i)
    fill(first + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2), decide);
}

HandTree randomTree(std::mt19937& rng, uint32_t depth) {
  return HandTree(depth, [&](uint32_t d, uint32_t, uint32_t, uint32_t) {
    std::uniform_real_distribution<double> u(0, 1);
    if (d < depth && u(rng) < (d < 2 ? 0.95 : 0.45)) return -1;
    const double r = u(rng);
    return r < 0.93 ? int(HG_OCT_FREE) : r < 0.97 ? int(HG_OCT_OCCUPIED) : int(HG_OCT_UNKNOWN);
  });
}

std::vector<double> randomPose(std::mt19937& rng, const RobotModel& robot) {
  std::vector<double> q;
  for (const DhJoint& j : robot.joints) q.push_back(std::uniform_real_distribution<double>(j.qMin, j.qMax)(rng));
  return q;
}

std::vector<PolygonMesh> someBreps() {
  std::vector<PolygonMesh> b = {makeBox("table", {0.6, -0.4, 0}, {1.4, 0.4, 0.75}),
                                makeBox("shelf", {-1.6, 1.2, 0}, {-0.8, 1.6, 1.8}),
                                makeBox("post", {-0.2, -1.5, 0}, {0.0, -1.3, 2.0})};
  PolygonMesh sliver;
  sliver.name = "sliver";
  sliver.vertices = {{0.5, 0.9, 1.0}, {0.7, 0.9, 1.0}, {0.9, 0.9, 1.0}};
  sliver.faces = {{0, 1, 2}, {0, 1}};
  b.push_back(sliver);
  return b;
}

}  // namespace hg
