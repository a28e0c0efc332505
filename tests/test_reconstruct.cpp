// The server's octree update against ground truth: with conservative silhouettes (the renderer's
// person masks grown by one pixel) and robot masks, no voxel a capsule touches may come out free,
// on every frame of the default sequence and on randomized poses; the incremental update
// equals a full re-evaluation; a camera that drops out never frees space on its own.
#include <gtest/gtest.h>

#include <octomap/OcTree.h>

#include <filesystem>
#include <random>

#include "backends/backends.h"
#include "engine/error.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/static_occlusion.h"
#include "host/reconstruct/octomap_export.h"
#include "host/reconstruct/octree_update.h"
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
    statics_ = new StaticOcclusion(StaticOcclusion::build(scene_->cameras, obstacles, scene_->cell, 7));
  }
  static void TearDownTestSuite() {
    delete statics_;
    delete scene_;
    delete device_;
  }

  // Pyramids of one frame (each against the previous call's): the renderer's person masks grown
  // by a pixel, and the arm's conservative raster masks, as the server makes them.
  struct Frame {
    std::vector<QuadtreePyramid> sil, robot;
  };
  void render(WorkcellRenderer& r, uint32_t frame, Frame& f, Frame* prev) {
    r.setFrame(frame);
    f.sil.clear();
    f.robot.clear();
    const TriangleMesh arm = scene_->robot.worldMesh(scene_->jointsAt(frame));
    for (uint32_t c = 0; c < scene_->cameras.size(); ++c) {
      const Camera& cam = scene_->cameras[c];
      const CameraImage img = r.render(c);
      const QuadtreeLayout layout(cam.width, cam.height);
      const auto s = growMask(img.person, cam.width, cam.height);
      const std::vector<uint8_t> rb = robotMask(cam, arm);
      f.sil.emplace_back(layout, quadtreeReference(layout, s.data(), prev ? prev->sil[c].words().data() : nullptr));
      f.robot.emplace_back(layout, quadtreeReference(layout, rb.data(), prev ? prev->robot[c].words().data() : nullptr));
    }
  }
  static std::vector<uint8_t> robotMask(const Camera& cam, const TriangleMesh& arm) {
    std::vector<uint8_t> mask;
    std::vector<uint32_t> depth;
    rasterReference(setupRaster(cam, arm.vertices, arm.triangles, octreeRobotMaskOptions()), mask, depth);
    return mask;
  }
  static std::vector<OctreeCameraInput> inputs(const Frame& f) {
    std::vector<OctreeCameraInput> in;
    for (size_t c = 0; c < f.sil.size(); ++c) in.push_back({&f.sil[c], &f.robot[c]});
    return in;
  }
  // Occupied ground-truth voxels that the octree calls free.
  static uint64_t freedOccupied(const OctreeUpdate& o, const std::vector<Capsule>& caps, uint64_t* occupied) {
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
  // The octree after one frame from scratch.
  std::unique_ptr<OctreeUpdate> octreeAt(uint32_t frame, Frame& f) {
    WorkcellRenderer r(*scene_);
    render(r, frame, f, nullptr);
    auto o = std::make_unique<OctreeUpdate>(*device_, scene_->cameras, scene_->cell, kDepth, statics_);
    o->update(inputs(f));
    return o;
  }
  static std::vector<Box3> occupiedLeaves(const OctreeUpdate& o) {
    std::vector<Box3> out;
    o.forEachOccupiedLeaf([&](const Box3& b, uint32_t) { out.push_back(b); });
    return out;
  }

  static Device* device_;
  static Scene* scene_;
  static StaticOcclusion* statics_;
};
Device* Reconstruct::device_ = nullptr;
Scene* Reconstruct::scene_ = nullptr;
StaticOcclusion* Reconstruct::statics_ = nullptr;

TEST_F(Reconstruct, NoOccupiedVoxelIsFreeAlongTheDefaultSequence) {
  WorkcellRenderer r(*scene_);
  OctreeUpdate incremental(*device_, scene_->cameras, scene_->cell, kDepth, statics_);
  OctreeUpdate full(*device_, scene_->cameras, scene_->cell, kDepth, statics_);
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
    render(r, frame, f, prev);
    const OctreeStats s = incremental.update(inputs(f));
    keptTotal += s.kept;
    uint64_t occupied = 0;
    EXPECT_EQ(freedOccupied(incremental, scene_->capsulesAt(frame), &occupied), 0u) << "frame " << frame;
    withWorker += occupied > 100;
    EXPECT_LT(s.occupiedVolume + s.unknownVolume, 12.5) << "most of the 40 m^3 cell is carved free";
    EXPECT_LT(s.occupiedVolume, 1.5) << "what cameras see as foreground: the worker and the arm";
    // Incremental and full re-evaluation build the same tree.
    if (frame % 8 == 7 || frame == 47) {
      full.rebuild(inputs(f));
      std::printf("frame %u: incremental checked %llu kept %llu, full checked %llu; %llu leaves, %.2f m^3 occupied, %.2f unknown, %.1f / %.1f ms\n",
                  frame, (unsigned long long)s.visited, (unsigned long long)s.kept,
                  (unsigned long long)full.stats().visited, (unsigned long long)s.leaves, s.occupiedVolume, s.unknownVolume,
                  s.ms, full.stats().ms);
      const auto li = occupiedLeaves(incremental), lf = occupiedLeaves(full);
      ASSERT_EQ(li.size(), lf.size()) << "frame " << frame;
      for (size_t i = 0; i < li.size(); ++i) ASSERT_TRUE(li[i].lo == lf[i].lo && li[i].hi == lf[i].hi);
      EXPECT_EQ(incremental.stats().leaves, full.stats().leaves);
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
    OctreeUpdate o(*device_, s.cameras, s.cell, kDepth, statics_);
    Frame f;
    const uint32_t frame = 20 + 7 * trial;
    r.setFrame(frame);
    f.sil.clear();
    for (uint32_t c = 0; c < s.cameras.size(); ++c) {
      const CameraImage img = r.render(c);
      const QuadtreeLayout layout(s.cameras[c].width, s.cameras[c].height);
      const auto m = growMask(img.person, layout.width(), layout.height());
      const auto rb = robotMask(s.cameras[c], s.robot.worldMesh(s.jointsAt(frame)));
      f.sil.emplace_back(layout, quadtreeReference(layout, m.data(), nullptr));
      f.robot.emplace_back(layout, quadtreeReference(layout, rb.data(), nullptr));
    }
    o.update(inputs(f));
    uint64_t occupied = 0;
    EXPECT_EQ(freedOccupied(o, s.capsulesAt(frame), &occupied), 0u)
        << "worker at (" << k.position.x() << ", " << k.position.y() << ")";
  }
}

TEST_F(Reconstruct, ACameraThatDropsOutNeverFreesSpaceOnItsOwn) {
  Frame f;
  const auto octree = octreeAt(80, f);
  OctreeUpdate& o = *octree;
  // All cameras but camera 3 drop out: only what camera 3 itself shows free may be free.
  std::vector<OctreeCameraInput> one(scene_->cameras.size());
  one[3] = {&f.sil[3], &f.robot[3]};
  o.update(one);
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
  o.update(std::vector<OctreeCameraInput>(scene_->cameras.size()));
  EXPECT_EQ(o.stats().leaves, 1u);
  EXPECT_EQ(o.node(0).state, OctState::Unknown);
}

TEST_F(Reconstruct, OctomapExportIsConservativeAndReadsBack) {
  Frame f;
  const auto octree = octreeAt(80, f);
  const OctreeUpdate& o = *octree;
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
  EXPECT_THROW(OctreeUpdate(*dev, s.cameras, s.cell, 0), InputError);
  EXPECT_THROW(OctreeUpdate(*dev, s.cameras, s.cell, 13), InputError);
  EXPECT_THROW(OctreeUpdate(*dev, {}, s.cell, 5), InputError);
  OctreeUpdate o(*dev, s.cameras, s.cell, 5);
  EXPECT_THROW(o.update(std::vector<OctreeCameraInput>(2)), InputError);
}

}  // namespace
}  // namespace hg
