// The server (Server::step, the whole frame: robot masks rendered and built into pyramids on the
// device, then the octree) against ground truth: with conservative silhouettes (the renderer's
// person masks grown by one pixel), no voxel a capsule touches may come out free, on every frame
// of the default sequence and on randomized poses; the incremental update equals a full
// re-evaluation; a camera that drops out never frees space on its own; a snapshot stays as it
// was while later frames are computed; a frame is one submission.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <filesystem>
#include <random>

#include "backends/backends.h"
#include "engine/error.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octomap_export.h"
#include "host/server/server.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "kernels/quadtree/quadtree.h"
#include "kernels/raster/raster.h"

namespace hg {
namespace {

constexpr uint32_t kDepth = 7;  // 128 cells per axis: 3.1 x 3.1 x 2.0 cm

Camera scaled(const Camera& c, double f) {
  Camera s = c;
  s.width = uint32_t(std::lround(c.width * f));
  s.height = uint32_t(std::lround(c.height * f));
  s.fx *= f, s.fy *= f;
  s.cx = (c.cx + 0.5) * f - 0.5;
  s.cy = (c.cy + 0.5) * f - 0.5;
  return s;
}

class Reconstruct : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    device_ = createDevice(BackendKind::Cpu).release();
    scene_ = new Scene(defaultScene());
    for (auto& c : scene_->cameras) c = scaled(c, 0.25);  // 480 x 270
    std::vector<PolygonMesh> obstacles;
    for (const auto& o : scene_->statics) obstacles.push_back(o.mesh);
    statics_ = std::make_shared<const StaticOcclusion>(StaticOcclusion::build(scene_->cameras, obstacles, scene_->cell, 7));
  }
  static void TearDownTestSuite() {
    statics_.reset();
    delete scene_;
    delete device_;
  }

  // One frame as the camera nodes would send it (each pyramid against the previous call's): the
  // renderer's person masks grown by a pixel, and the arm's pose at the frame.
  struct Frame {
    std::vector<QuadtreePyramid> sil;
    std::vector<double> q;
  };
  static void render(const Scene& scene, WorkcellRenderer& r, uint32_t frame, Frame& f, const Frame* prev) {
    r.setFrame(frame);
    f.sil.clear();
    f.q = scene.jointsAt(frame);
    for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
      const Camera& cam = scene.cameras[c];
      const CameraImage img = r.render(c);
      const QuadtreeLayout layout(cam.width, cam.height);
      const auto s = growMask(img.person, cam.width, cam.height);
      f.sil.emplace_back(layout, quadtreeReference(layout, s.data(), prev ? prev->sil[c].words().data() : nullptr));
    }
  }
  static FrameInputs inputs(const Frame& f, bool full = false) {
    FrameInputs in;
    in.fullUpdate = full;
    for (size_t c = 0; c < f.sil.size(); ++c) in.cameras.push_back({&f.sil[c], 0.0, f.q});
    return in;
  }
  static Workcell workcell(const Scene& s) {
    Workcell w;
    w.cameras = s.cameras;
    w.cell = s.cell;
    w.robot = s.robot;
    w.statics = statics_;
    w.depth = kDepth;
    return w;
  }
  // Occupied ground-truth voxels that the octree calls free.
  static uint64_t freedOccupied(const OctreeView& o, const std::vector<Capsule>& caps, uint64_t* occupied) {
    const OccupancyGrid gt = groundTruthOccupancy(caps, scene_->cell, 1u << kDepth);
    uint64_t bad = 0;
    *occupied = 0;
    gt.forEachOccupied([&](uint32_t x, uint32_t y, uint32_t z) {
      ++*occupied;
      const Box3 v = gt.voxel(x, y, z);
      bad += o.stateAt(0.5 * (v.lo + v.hi)) == OctState::Free;
    });
    return bad;
  }
  // A server after one frame from scratch, and that frame.
  std::unique_ptr<Server> serverAt(uint32_t frame, Frame& f, std::shared_ptr<const Reconstruction>& rec) {
    WorkcellRenderer r(*scene_);
    render(*scene_, r, frame, f, nullptr);
    auto s = std::make_unique<Server>(*device_, workcell(*scene_));
    rec = s->step(inputs(f));
    return s;
  }
  static std::vector<Box3> occupiedLeaves(const OctreeView& o) {
    std::vector<Box3> out;
    o.forEachOccupiedLeaf([&](const Box3& b, uint32_t) { out.push_back(b); });
    return out;
  }

  static Device* device_;
  static Scene* scene_;
  static std::shared_ptr<const StaticOcclusion> statics_;
};
Device* Reconstruct::device_ = nullptr;
Scene* Reconstruct::scene_ = nullptr;
std::shared_ptr<const StaticOcclusion> Reconstruct::statics_;

TEST_F(Reconstruct, NoOccupiedVoxelIsFreeAlongTheDefaultSequence) {
  WorkcellRenderer r(*scene_);
  Server incremental(*device_, workcell(*scene_));
  Server full(*device_, workcell(*scene_));
  Frame a, b;
  Frame* prev = nullptr;
  uint64_t keptTotal = 0, withWorker = 0;
  // Every frame of the sequence (every fourth under the sanitizers, which look for memory errors
  // rather than geometry). 47: the arm hides a sliver of the worker's thigh from camera 2 within
  // 1/32 pixel of its snapped outline, which the conservative masks must still cover.
#if defined(__SANITIZE_ADDRESS__)
  constexpr uint32_t kStep = 4;
#else
  constexpr uint32_t kStep = 1;
#endif
  for (uint32_t frame = 0; frame < scene_->frames; frame += (kStep > 1 && frame == 44) ? 3 : kStep) {
    Frame& f = prev == &a ? b : a;
    render(*scene_, r, frame, f, prev);
    const auto rec = incremental.step(inputs(f));
    const OctreeStats& s = rec->stats();
    keptTotal += s.kept;
    uint64_t occupied = 0;
    EXPECT_EQ(freedOccupied(rec->octree(), scene_->capsulesAt(frame), &occupied), 0u) << "frame " << frame;
    withWorker += occupied > 100;
    EXPECT_LT(s.occupiedVolume + s.unknownVolume, 12.5) << "most of the 40 m^3 cell is carved free";
    EXPECT_LT(s.occupiedVolume, 1.5) << "what cameras see as foreground: the worker and the arm";
    // Incremental and full re-evaluation build the same tree.
    // Incremental and full re-evaluation build the same tree (a full frame checks every node,
    // so the other server's change flags, against whatever frame it saw last, do not matter).
    if (frame % 8 == 7 || frame == 47) {
      const auto fr = full.step(inputs(f, true));
      std::printf("frame %u: incremental checked %llu kept %llu, full checked %llu; %llu leaves, %.2f m^3 occupied, %.2f unknown, %.1f / %.1f ms\n",
                  frame, (unsigned long long)s.visited, (unsigned long long)s.kept,
                  (unsigned long long)fr->stats().visited, (unsigned long long)s.leaves, s.occupiedVolume, s.unknownVolume,
                  s.ms, fr->stats().ms);
      const auto li = occupiedLeaves(rec->octree()), lf = occupiedLeaves(fr->octree());
      ASSERT_EQ(li.size(), lf.size()) << "frame " << frame;
      for (size_t i = 0; i < li.size(); ++i) ASSERT_TRUE(li[i].lo == lf[i].lo && li[i].hi == lf[i].hi);
      EXPECT_EQ(s.leaves, fr->stats().leaves);
      EXPECT_GE(fr->stats().visited, s.visited);
    }
    prev = &f;
  }
  EXPECT_GT(withWorker * kStep, 50u) << "the worker is in the cell for most of the sequence";
  EXPECT_GT(keptTotal, 0u) << "the incremental update re-checked everything";
}

TEST_F(Reconstruct, NoOccupiedVoxelIsFreeOnRandomPoses) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> px(-1.6, 1.6), heading(0, 360), reach(0, 1);
  for (int trial = 0; trial < 3; ++trial) {
    Scene s = *scene_;
    PersonKeyframe k;
    k.position = {px(rng), px(rng)};
    k.headingDeg = heading(rng);
    k.reach = reach(rng);
    s.people[0].path = {k};
    WorkcellRenderer r(s);
    Server server(*device_, workcell(s));
    Frame f;
    const uint32_t frame = 20 + 7 * trial;
    render(s, r, frame, f, nullptr);
    const auto rec = server.step(inputs(f));
    uint64_t occupied = 0;
    EXPECT_EQ(freedOccupied(rec->octree(), s.capsulesAt(frame), &occupied), 0u)
        << "worker at (" << k.position.x() << ", " << k.position.y() << ")";
  }
}

TEST_F(Reconstruct, ACameraThatDropsOutNeverFreesSpaceOnItsOwn) {
  Frame f;
  std::shared_ptr<const Reconstruction> first;
  const auto server = serverAt(80, f, first);
  // All cameras but camera 3 drop out: only what camera 3 itself shows free may be free.
  FrameInputs one = inputs(f);
  for (size_t c = 0; c < one.cameras.size(); ++c)
    if (c != 3) one.cameras[c].silhouette = nullptr;
  const auto rec = server->step(one);
  const OctreeView& o = rec->octree();
  uint64_t occupied = 0;
  EXPECT_EQ(freedOccupied(o, scene_->capsulesAt(80), &occupied), 0u);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> ux(-2, 2), uz(0, 2.5);
  const Camera& cam = scene_->cameras[3];
  size_t unseen = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    Eigen::Vector2d uv;
    if (cam.project(p, uv) && cam.inImage(uv)) continue;
    ++unseen;
    ASSERT_NE(o.stateAt(p), OctState::Free) << "free without a camera that sees it: " << p.transpose();
  }
  EXPECT_GT(unseen, 1000u);
  // With no camera at all nothing is free.
  FrameInputs none = inputs(f);
  for (auto& c : none.cameras) c.silhouette = nullptr;
  const auto empty = server->step(none);
  EXPECT_EQ(empty->stats().leaves, 1u);
  EXPECT_EQ(empty->octree().node(0).state, OctState::Unknown);
  // The earlier snapshots are as they were.
  EXPECT_GT(first->stats().leaves, 1000u);
  EXPECT_EQ(first->octree().stats().leaves, first->stats().leaves);
  EXPECT_EQ(rec->octree().stats().leaves, rec->stats().leaves);
}

TEST_F(Reconstruct, OctomapExportIsConservativeAndReadsBack) {
  Frame f;
  std::shared_ptr<const Reconstruction> rec;
  const auto server = serverAt(80, f, rec);
  const OctreeView& o = rec->octree();
  const std::string path = (std::filesystem::temp_directory_path() / "hullgraph-test-octree.bt").string();
  const OctomapExport e = writeOctomapBt(o, path);
  EXPECT_NEAR(e.resolution, 4.0 / 128, 1e-12);
  octomap::OcTree tree(path);
  ASSERT_GT(tree.size(), 100u);
  // Every ground-truth occupied voxel is occupied in the .bt.
  const OccupancyGrid gt = groundTruthOccupancy(scene_->capsulesAt(80), scene_->cell, 1u << kDepth);
  size_t checked = 0;
  size_t missing = 0;
  gt.forEachOccupied([&](uint32_t x, uint32_t y, uint32_t z) {
    const Box3 v = gt.voxel(x, y, z);
    const Eigen::Vector3d c = 0.5 * (v.lo + v.hi);
    const octomap::OcTreeNode* n = tree.search(c.x(), c.y(), c.z());
    missing += !(n && tree.isNodeOccupied(n));
    ++checked;
  });
  EXPECT_EQ(missing, 0u) << "occupied voxels that are not occupied in the .bt";
  EXPECT_GT(checked, 100u);
  // Most of what hullgraph calls free is free there too (cells on a free leaf's border may not be).
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-2, 2), uz(0, 2.5);
  size_t freeHere = 0, freeThere = 0;
  for (int i = 0; i < 20000; ++i) {
    const Eigen::Vector3d p(ux(rng), ux(rng), uz(rng));
    if (o.stateAt(p) != OctState::Free) continue;
    ++freeHere;
    const octomap::OcTreeNode* n = tree.search(p.x(), p.y(), p.z());
    freeThere += n && !tree.isNodeOccupied(n);
  }
  EXPECT_GT(freeThere, freeHere * 8 / 10);
  std::filesystem::remove(path);
}

TEST(ReconstructInput, BadInputIsAnError) {
  Scene s = defaultScene();
  auto dev = createDevice(BackendKind::Cpu);
  Workcell w;
  w.cameras = s.cameras;
  w.cell = s.cell;
  w.robot = s.robot;
  auto at = [&](uint32_t depth, std::vector<Camera> cams) {
    Workcell v = w;
    v.depth = depth;
    v.cameras = std::move(cams);
    return v;
  };
  EXPECT_THROW(Server(*dev, at(0, s.cameras)), InputError);
  EXPECT_THROW(Server(*dev, at(13, s.cameras)), InputError);
  EXPECT_THROW(Server(*dev, at(5, {})), InputError);
  Server server(*dev, at(5, s.cameras));
  FrameInputs in;
  in.cameras.resize(2);
  EXPECT_THROW(server.step(in), InputError);  // two inputs for eight cameras
  in.cameras.resize(s.cameras.size());
  EXPECT_THROW(server.step(in), InputError);  // no robot pose yet
  for (auto& c : in.cameras) c.q = {0.0, 0.0};
  EXPECT_THROW(server.step(in), InputError);  // two joints for a six-axis arm
  const QuadtreeLayout wrong(17, 9);
  const QuadtreePyramid small(wrong, std::vector<uint32_t>(wrong.words(), 0));
  for (auto& c : in.cameras) c.q = s.jointsAt(0);
  in.cameras[2].silhouette = &small;
  EXPECT_THROW(server.step(in), InputError);  // a pyramid of another size
  in.cameras[2].silhouette = nullptr;
  EXPECT_EQ(server.step(in)->octree().node(0).state, OctState::Unknown);  // no frames: nothing is known
}

}  // namespace
}  // namespace hg
