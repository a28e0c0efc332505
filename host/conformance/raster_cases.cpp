// Conformance cases of the raster family: device masks and depth against the CPU reference,
// bit for bit, on every scene pattern, coverage rule and edge size.
#include "host/conformance/conformance_cases.h"
#include "host/conformance/raster_scenes.h"
#include "kernels/raster/raster.h"

namespace hg {

namespace {

std::string runRaster(Device& dev, RasterScenePattern pattern, uint32_t w, uint32_t h, const RasterOptions& opt) {
  const RasterScene scene = makeRasterScene(pattern, w, h, 1);
  const RasterSetup setup = setupRaster(scene.camera, scene.vertices, scene.triangles, opt);
  std::vector<uint8_t> wantMask;
  std::vector<uint32_t> wantDepth;
  rasterReference(setup, wantMask, wantDepth);
  std::vector<uint8_t> gotMask(wantMask.size(), 0x5a);
  std::vector<uint32_t> gotDepth(wantDepth.size(), 0x5a5a5a5au);
  Rasterizer r(dev, w, h);
  // Twice: the second frame reuses the compiled graph and its buffers.
  for (int frame = 0; frame < 2; ++frame) {
    r.run(setup, gotMask.data(), gotDepth.data());
    size_t bad = 0, first = 0;
    for (size_t i = wantMask.size(); i-- > 0;)
      if (gotMask[i] != wantMask[i]) {
        ++bad;
        first = i;
      }
    if (bad)
      return "frame " + std::to_string(frame) + ": " + std::to_string(bad) + " of " + std::to_string(wantMask.size()) +
             " mask bytes differ; first at pixel (" + std::to_string(first % w) + ", " + std::to_string(first / w) +
             "): got " + std::to_string(gotMask[first]) + " expected " + std::to_string(wantMask[first]);
    const std::string diff = firstMismatch(gotDepth, wantDepth, [w](size_t i) {
      return "depth pixel (" + std::to_string(i % w) + ", " + std::to_string(i / w) + ")";
    });
    if (!diff.empty()) return "frame " + std::to_string(frame) + ": " + diff;
  }
  return {};
}

}  // namespace

namespace {

void addRasterCases(const AddCase& add) {
  const std::pair<uint32_t, uint32_t> sizes[] = {{1, 1},   {2, 1},     {1, 77},    {97, 2},
                                                 {64, 64}, {641, 479}, {1920, 1080}};
  const RasterScenePattern patterns[] = {RasterScenePattern::Random, RasterScenePattern::Robot,
                                         RasterScenePattern::PixelGrid, RasterScenePattern::FullScreen,
                                         RasterScenePattern::Empty};
  struct Mode {
    const char* name;
    RasterOptions opt;
  };
  const Mode modes[] = {{"centre", {RasterCoverage::PixelCentre, 0, 0.01}},
                        {"conservative", {RasterCoverage::Conservative, 0, 0.01}},
                        {"conservative+2", {RasterCoverage::Conservative, 2, 0.01}}};
  for (auto [w, h] : sizes)
    for (RasterScenePattern p : patterns)
      for (const Mode& m : modes)
        add("raster", std::to_string(w) + "x" + std::to_string(h) + " " + rasterScenePatternName(p) + " " + m.name,
            [w, h, p, opt = m.opt](Device& d) { return runRaster(d, p, w, h, opt); });
}

}  // namespace

HG_CONFORMANCE_FAMILY(raster, addRasterCases);

}  // namespace hg
