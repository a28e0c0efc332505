// The static occlusion octree against ray casting, and its file format.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "host/occlusion/static_occlusion.h"
#include "host/synth/scene.h"
#include "test_support.h"

namespace hg {
namespace {

std::vector<PolygonMesh> obstacles(const Scene& s) {
  std::vector<PolygonMesh> out;
  for (const auto& o : s.statics) out.push_back(o.mesh);
  return out;
}

class StaticOcclusionTest : public testing::Test {
 protected:
  static void SetUpTestSuite() {
    scene_ = new Scene(defaultScene());
    scene_->setImageSize(240, 135);
    so_ = new StaticOcclusion(StaticOcclusion::build(scene_->cameras, obstacles(*scene_), scene_->cell, 6, 2));
  }
  static void TearDownTestSuite() {
    delete so_;
    delete scene_;
  }
  static Scene* scene_;
  static StaticOcclusion* so_;
};
Scene* StaticOcclusionTest::scene_ = nullptr;
StaticOcclusion* StaticOcclusionTest::so_ = nullptr;

TEST_F(StaticOcclusionTest, NeverClearWhereAnObstacleHidesThePoint) {
  const StaticOcclusionCheck r = checkStaticOcclusion(*so_, scene_->cameras, obstacles(*scene_), 20000, 7);
  EXPECT_GT(r.checks, 50000u);
  EXPECT_GT(r.hidden, 1000u);  // the table, shelf and crate hide real space from every camera
  EXPECT_EQ(r.hiddenUnmarked, 0u);
  EXPECT_GT(r.hiddenFull, r.hidden / 2);          // most hidden space is known to be hidden entirely
  EXPECT_LT(r.visiblePartial, r.checks / 10);     // and the safety margin costs little
  EXPECT_LT(r.visibleFull, r.checks / 100);
}

TEST_F(StaticOcclusionTest, OctreeIsConsistent) {
  const auto& nodes = so_->nodes();
  ASSERT_GT(nodes.size(), 9u);
  for (const auto& n : nodes) {
    EXPECT_EQ(n.full & ~n.partial, 0u);
    if (n.firstChild) {
      // A split node had some camera partly occluded; children never gain occlusion the parent lacks.
      EXPECT_NE(n.partial & ~n.full, 0u);
      for (uint32_t k = 0; k < 8; ++k) {
        const auto& c = nodes[n.firstChild + k];
        EXPECT_EQ(c.partial & ~n.partial, 0u);
        EXPECT_EQ(n.full & ~c.full, 0u);
      }
    }
  }
  uint32_t depth = 0;
  so_->leafAt(Eigen::Vector3d(0.4, -0.9, 0.3), &depth);  // under the table: a fine boundary region
  EXPECT_GT(depth, 2u);
}

TEST_F(StaticOcclusionTest, RoundTripsThroughItsFile) {
  test::TempDir dir;
  const std::string path = (dir.path() / "static.hgso").string();
  so_->save(path);
  const StaticOcclusion back = StaticOcclusion::load(path);
  ASSERT_EQ(back.nodes().size(), so_->nodes().size());
  for (size_t i = 0; i < back.nodes().size(); ++i) {
    ASSERT_EQ(back.nodes()[i].firstChild, so_->nodes()[i].firstChild);
    ASSERT_EQ(back.nodes()[i].partial, so_->nodes()[i].partial);
    ASSERT_EQ(back.nodes()[i].full, so_->nodes()[i].full);
  }
  EXPECT_EQ(back.sourceHash(), StaticOcclusion::hashSources(scene_->cameras, obstacles(*scene_)));
  EXPECT_EQ(back.maxDepth(), 6u);
  EXPECT_EQ(back.cell().hi, scene_->cell.hi);

  std::filesystem::resize_file(path, std::filesystem::file_size(path) - 5);
  EXPECT_THROW(StaticOcclusion::load(path), InputError);
  std::ofstream(path) << "not an octree";
  EXPECT_THROW(StaticOcclusion::load(path), InputError);
  EXPECT_THROW(StaticOcclusion::load((dir.path() / "missing").string()), InputError);
}

// A rod half a pixel thin whose image falls between two rows of pixel centres, in front of a
// wall: no centre ray hits it, yet it hides the space right behind it.
TEST(StaticOcclusion, ThinObstacleBetweenPixelCentresStillOccludes) {
  const Camera cam = Camera::lookAt({0, 0, 0}, {0, 0, 1}, {0, -1, 0}, 64, 48, 60);
  const double halfPixelAt2m = 0.5 * 2.0 / cam.fy;  // the rod is half a pixel tall at 2 m
  const std::vector<PolygonMesh> obstacles = {
      makeBox("rod", {-1.5, -0.5 * halfPixelAt2m, 1.99}, {1.5, 0.5 * halfPixelAt2m, 2.01}),
      makeBox("wall", {-3, -3, 4.0}, {3, 3, 4.1})};
  const Box3 cell{{-2, -2, 0.5}, {2, 2, 4.5}};
  const StaticOcclusion so = StaticOcclusion::build({cam}, obstacles, cell, 8, 2);
  for (double z : {2.5, 3.0, 3.5}) EXPECT_TRUE(so.leafAt({0.3, 0.0, z}).partial & 1) << "z " << z;
  const StaticOcclusionCheck r = checkStaticOcclusion(so, {cam}, obstacles, 20000, 3);
  EXPECT_EQ(r.hiddenUnmarked, 0u);
}

TEST(StaticOcclusion, NoObstaclesNoOcclusion) {
  Scene s = defaultScene();
  s.setImageSize(64, 36);
  const StaticOcclusion so = StaticOcclusion::build(s.cameras, {}, s.cell, 9, 2);
  ASSERT_EQ(so.nodes().size(), 1u);
  EXPECT_EQ(so.nodes()[0].partial, 0u);
}

}  // namespace
}  // namespace hg
