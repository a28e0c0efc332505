// The server's occlusion frame graph on every backend: robot masks and their pyramids with
// change flags, frame after frame, equal to the reference kernels run on the host.
#include <gtest/gtest.h>

#include "host/occlusion/occlusion_pipeline.h"
#include "host/synth/scene.h"
#include "test_support.h"

namespace hg {
namespace {

class OcclusionPipelineTest : public test::BackendTest {};

std::vector<PolygonMesh> obstacles(const Scene& s) {
  std::vector<PolygonMesh> out;
  for (const auto& o : s.statics) out.push_back(o.mesh);
  return out;
}

TEST_P(OcclusionPipelineTest, MatchesTheReferenceFrameAfterFrame) {
  Scene scene = defaultScene();
  scene.setImageSize(161, 91);  // odd sizes: padded words and pyramid borders
  const StaticOcclusion statics = StaticOcclusion::build(scene.cameras, obstacles(scene), scene.cell, 4, 2);
  OcclusionPipeline pipe(device(), scene.cameras, scene.robot, {}, &statics, true);
  std::vector<std::vector<uint32_t>> previous(scene.cameras.size());
  // Moving, then still (a repeated pose must flag no change), then moving again.
  for (uint32_t frame : {0u, 8u, 8u, 30u}) {
    const auto q = scene.jointsAt(frame);
    pipe.run(q);
    const TriangleMesh arm = scene.robot.worldMesh(q);
    for (size_t c = 0; c < scene.cameras.size(); ++c) {
      std::vector<uint8_t> mask;
      std::vector<uint32_t> depth;
      rasterReference(setupRaster(scene.cameras[c], arm.vertices, arm.triangles), mask, depth);
      ASSERT_EQ(pipe.mask(c), mask) << "camera " << c << " frame " << frame;
      const QuadtreeLayout layout(scene.cameras[c].width, scene.cameras[c].height);
      const auto want = quadtreeReference(layout, mask.data(), previous[c].empty() ? nullptr : previous[c].data());
      ASSERT_EQ(pipe.pyramid(c).words(), want) << "camera " << c << " frame " << frame;
      previous[c] = want;
    }
  }
  // The repeated pose changed nothing anywhere: the root's change flag is clear after it.
  pipe.run(scene.jointsAt(30));
  for (size_t c = 0; c < scene.cameras.size(); ++c) {
    const auto& p = pipe.pyramid(c);
    EXPECT_FALSE(p.changed(p.layout().levelCount() - 1, 0, 0)) << "camera " << c;
  }
  // The static occlusion nodes are on the device as uploaded.
  std::vector<StaticOcclusionNode> back(statics.nodes().size());
  device().download(*pipe.staticOcclusionBuffer(), 0, back.data(), statics.bytes());
  for (size_t i = 0; i < back.size(); ++i) ASSERT_EQ(back[i].partial, statics.nodes()[i].partial);
}

INSTANTIATE_TEST_SUITE_P(Backends, OcclusionPipelineTest, HG_ALL_BACKENDS);

}  // namespace
}  // namespace hg
