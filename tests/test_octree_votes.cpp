// The octree's voting rules on a cell two cameras see, with masks made by hand: one free vote
// frees a node (k = 1, the paper's rule); with k = 2 a node one camera sees as background and the
// other as foreground is not free, but a node only one camera judges follows that camera; a
// camera's abstention never votes free, and a region every camera abstains on stays unknown.
#include <gtest/gtest.h>

#include "backends/backends.h"
#include "host/reconstruct/octree_view.h"
#include "kernels/octree/octree.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

constexpr uint32_t kSide = 64;
constexpr uint32_t kDepth = 6;

// Two cameras looking down the x and the y axis at the cell [-1, 1]^2 x [0, 2].
std::vector<Camera> cameras() {
  return {Camera::lookAt({-6, 0, 1}, {0, 0, 1}, {0, 0, 1}, kSide, kSide, 30),
          Camera::lookAt({0, -6, 1}, {0, 0, 1}, {0, 0, 1}, kSide, kSide, 30)};
}

QuadtreePyramid pyramid(const std::vector<uint8_t>& mask) {
  const QuadtreeLayout layout(kSide, kSide);
  return QuadtreePyramid(layout, quadtreeReference(layout, mask.data(), nullptr));
}

// Pixels of camera `cam` where the point p projects, in a disc of radius r.
std::vector<uint8_t> disc(const Camera& cam, const Eigen::Vector3d& p, double r) {
  std::vector<uint8_t> m(size_t(kSide) * kSide, 0);
  Eigen::Vector2d c;
  EXPECT_TRUE(cam.project(p, c));
  for (uint32_t y = 0; y < kSide; ++y)
    for (uint32_t x = 0; x < kSide; ++x)
      if ((Eigen::Vector2d(x, y) - c).norm() <= r) m[size_t(y) * kSide + x] = 255;
  return m;
}

struct Votes {
  std::vector<uint8_t> sil[3], abstain[3];
};

// The tree after one frame with the given masks (an empty abstention mask: none sent).
std::vector<uint32_t> frameTree(const Votes& v, uint32_t freeVotes, bool majority, const std::vector<Camera>& cams) {
  static auto dev = createDevice(BackendKind::Cpu);
  OctreeGrid grid;
  grid.lo = {-1, -1, 0};
  grid.hi = {1, 1, 2};
  grid.maxDepth = kDepth;
  grid.unknownDepth = kDepth;
  grid.freeVotes = freeVotes;
  grid.freeMajority = majority;
  OctreeInputs in(cams, grid);
  QuadtreePyramid sil[3], abstain[3];
  for (int c = 0; c < int(cams.size()); ++c) {
    sil[c] = pyramid(v.sil[c]);
    if (!v.abstain[c].empty()) abstain[c] = pyramid(v.abstain[c]);
    in.set(uint32_t(c), &sil[c], nullptr, v.abstain[c].empty() ? nullptr : &abstain[c]);
  }
  OctreeKernels k(*dev, in, OctreeStaticNodes(3, 0));
  const std::span<const uint32_t> t = k.run(in, true);
  return {t.begin(), t.end()};
}

OctreeView viewOf(const std::vector<uint32_t>& tree) { return OctreeView(tree, Box3{{-1, -1, 0}, {1, 1, 2}}, kDepth, kDepth); }

// The state at p after one frame with the given masks.
OctState stateAt(const Votes& v, uint32_t freeVotes, const Eigen::Vector3d& p, bool majority = false,
                 const std::vector<Camera>& cams = cameras()) {
  const std::vector<uint32_t> tree = frameTree(v, freeVotes, majority, cams);
  return viewOf(tree).stateAt(p);
}

const Eigen::Vector3d kPerson{0, 0, 1};

TEST(OctreeVotes, OneFreeVoteFreesWithKOneButNotWithKTwo) {
  const auto cams = cameras();
  Votes v;
  v.sil[0] = std::vector<uint8_t>(size_t(kSide) * kSide, 0);  // camera 0 misses the person
  v.sil[1] = disc(cams[1], kPerson, 6);                        // camera 1 sees it
  EXPECT_EQ(stateAt(v, 1, kPerson), OctState::Free);
  EXPECT_EQ(stateAt(v, 2, kPerson), OctState::Occupied);
  // Where both see background, both vote free: free with either k.
  const Eigen::Vector3d away{0.7, 0.7, 0.3};
  EXPECT_EQ(stateAt(v, 1, away), OctState::Free);
  EXPECT_EQ(stateAt(v, 2, away), OctState::Free);
}

TEST(OctreeVotes, AbstentionNeverVotesFree) {
  const auto cams = cameras();
  Votes v;
  // Camera 0 sees background where the person is, but abstains there; camera 1 sees the person.
  v.sil[0] = std::vector<uint8_t>(size_t(kSide) * kSide, 0);
  v.abstain[0] = disc(cams[0], kPerson, 6);
  v.sil[1] = disc(cams[1], kPerson, 6);
  EXPECT_EQ(stateAt(v, 1, kPerson), OctState::Occupied);
  // Both abstain over the person and see background elsewhere: unknown there, never free; with
  // k = 2 the one camera that judges a node alone decides it (camera 1 abstains everywhere
  // around the person's column, camera 0 only at the person).
  v.sil[1] = std::vector<uint8_t>(size_t(kSide) * kSide, 0);
  v.abstain[1] = disc(cams[1], kPerson, 6);
  EXPECT_EQ(stateAt(v, 1, kPerson), OctState::Unknown);
  EXPECT_EQ(stateAt(v, 2, kPerson), OctState::Unknown);
  // A point camera 0 abstains on (on its ray through the person) and camera 1 sees as
  // background: camera 1 alone judges it.
  const Eigen::Vector3d behind{0.6, 0, 1};
  EXPECT_EQ(stateAt(v, 1, behind), OctState::Free);
  EXPECT_EQ(stateAt(v, 2, behind), OctState::Free);
}

// Three cameras: two see the person's place as background (his clothes match the wall behind him
// in their views), the third sees him. k = 2 frees him; the majority rule needs the free votes to
// outnumber the cameras that see foreground there, so with three cameras k = 1 and the majority
// hold him when two of them see him, and free where all three see background.
TEST(OctreeVotes, MajorityHoldsWhatTheFewerCamerasFree) {
  std::vector<Camera> cams = cameras();
  cams.push_back(Camera::lookAt({6, 0.5, 1}, {0, 0, 1}, {0, 0, 1}, kSide, kSide, 30));
  const size_t n = size_t(kSide) * kSide;
  Votes v;
  v.sil[0] = std::vector<uint8_t>(n, 0);
  v.sil[1] = std::vector<uint8_t>(n, 0);
  v.sil[2] = disc(cams[2], kPerson, 6);
  EXPECT_EQ(stateAt(v, 2, kPerson, false, cams), OctState::Free);
  EXPECT_EQ(stateAt(v, 2, kPerson, true, cams), OctState::Free);  // 2 free against 1
  v.sil[1] = disc(cams[1], kPerson, 6);
  EXPECT_EQ(stateAt(v, 1, kPerson, false, cams), OctState::Free);
  EXPECT_EQ(stateAt(v, 1, kPerson, true, cams), OctState::Occupied);  // 1 free against 2
  const Eigen::Vector3d away{0.7, -0.7, 0.3};
  EXPECT_EQ(stateAt(v, 1, away, true, cams), OctState::Free);
}

// Where two of three cameras see foreground over a node, the third's free votes on its parts are
// one against two: the majority can free no part of it, so the node stays whole (occupied) rather
// than splitting to the deepest level along the third camera's silhouette edge. Where only one
// camera sees foreground, the split is made and frees what the two others see as background.
TEST(OctreeVotes, MajorityDoesNotSplitWhereNoPartCanBeFreed) {
  std::vector<Camera> cams = cameras();
  cams.push_back(Camera::lookAt({6, 0.5, 1}, {0, 0, 1}, {0, 0, 1}, kSide, kSide, 30));
  Votes v;
  v.sil[0] = disc(cams[0], kPerson, 14);
  v.sil[1] = disc(cams[1], kPerson, 14);
  v.sil[2] = disc(cams[2], kPerson, 3);
  const std::vector<uint32_t> tree = frameTree(v, 2, true, cams);
  const OctreeView view = viewOf(tree);
  // Inside the two wide discs, outside the third camera's narrow one.
  const Eigen::Vector3d side{0, 0, 1.25};
  Eigen::Vector2d px;
  ASSERT_TRUE(cams[2].project(side, px));
  ASSERT_GT((px - Eigen::Vector2d(kSide / 2.0, kSide / 2.0)).norm(), 5.0);
  EXPECT_EQ(view.stateAt(side), OctState::Occupied);
  uint32_t depth = 0;
  view.leafAt(side, nullptr, &depth);
  EXPECT_LT(depth, kDepth);  // a coarse leaf: no split where nothing could come out free
  uint64_t pruned = 0;
  const OctreeTreeHeader h = octreeHeader(tree);
  for (uint32_t d = 0; d <= kDepth; ++d) pruned += h.levels[d].pruned;
  EXPECT_GT(pruned, 0u);
  // With the third camera's view alone against one other, the same edge does split and frees.
  v.sil[1] = std::vector<uint8_t>(size_t(kSide) * kSide, 0);
  EXPECT_EQ(stateAt(v, 2, side, true, cams), OctState::Free);
}

}  // namespace
}  // namespace hg
