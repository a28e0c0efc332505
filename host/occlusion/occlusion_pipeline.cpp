#include "host/occlusion/occlusion_pipeline.h"

#include <chrono>

#include "engine/error.h"
#include "host/common/parallel_tiles.h"
#include "host/occlusion/embree_occlusion.h"

namespace hg {

OcclusionPipeline::OcclusionPipeline(Device& device, std::vector<Camera> cameras, const RobotModel& robot,
                                     RasterOptions options, const StaticOcclusion* statics, bool keepMasks,
                                     MaskSource source, bool pyramids)
    : device_(device), cameras_(std::move(cameras)), robot_(robot), options_(options), keepMasks_(keepMasks),
      source_(source), buildPyramids_(pyramids) {
  if (!pyramids && !keepMasks) throw InputError("occlusion pipeline: neither pyramids nor masks wanted");
  if (source_ == MaskSource::Embree) embree_ = std::make_unique<EmbreeOcclusion>(robot_);
  if (cameras_.empty()) throw InputError("occlusion pipeline: no cameras");
  if (statics) {
    if (statics->cameraCount() != cameras_.size())
      throw InputError("static occlusion was built for " + std::to_string(statics->cameraCount()) + " cameras, the rig has " +
                       std::to_string(cameras_.size()));
    const size_t bytes = statics->bytes();
    staticBuffer_ = device_.createBuffer({bytes, BufferUsage::DeviceLocal, "static occlusion"});
    device_.upload(*staticBuffer_, 0, statics->nodes().data(), bytes);
  }
  setups_.resize(cameras_.size());
  capacity_.resize(cameras_.size());
  masks_.resize(cameras_.size());
  for (const auto& c : cameras_) {
    layouts_.emplace_back(c.width, c.height);
    pyramids_.emplace_back(layouts_.back(), std::vector<uint32_t>(layouts_.back().words(), 0));
  }
  for (size_t c = 0; c < cameras_.size(); ++c)
    if (keepMasks_ || embree_) masks_[c].resize(size_t(cameras_[c].width) * cameras_[c].height);
}

OcclusionPipeline::~OcclusionPipeline() = default;

void OcclusionPipeline::rebuild() {
  // Built aside and swapped in only once compiled: a failure leaves no half graph behind.
  graph_.reset();
  auto graph = std::make_unique<FrameGraph>(device_);
  FrameGraph& g = *graph;
  if (staticBuffer_) g.import("static occlusion", staticBuffer_);
  for (size_t c = 0; c < cameras_.size(); ++c) {
    const std::string name = cameras_[c].name.empty() ? "cam_" + std::to_string(c) : cameras_[c].name;
    const uint32_t w = cameras_[c].width, h = cameras_[c].height;
    RasterResources r;
    if (embree_) {
      r.mask = g.createTransient(name + " mask", (size_t(w) * h + 3) / 4 * 4);
      g.addPass(
          name + ".robot.upload", [&](PassBuilder& b) { r.mask = b.write(r.mask, AccessTransferWrite); },
          [this, c, mask = r.mask](PassContext& ctx) { ctx.upload(mask, masks_[c].data(), masks_[c].size()); });
    } else {
      r = addRasterPasses(g, name + ".robot", w, h, capacity_[c].recordWords, capacity_[c].tileWords, false,
                          [this, c]() -> const RasterSetup& { return setups_[c]; });
    }
    ResourceHandle built;
    if (buildPyramids_) {
      const ResourceHandle history = g.createHistory(name + " occlusion pyramid", layouts_[c].bytes());
      built = addQuadtreePasses(g, name + ".quadtree", layouts_[c], r.mask, history);
    }
    g.addPass(
        name + ".download",
        [&](PassBuilder& b) {
          if (built.valid()) b.read(built, AccessTransferRead);
          if (keepMasks_ && !embree_) b.read(r.mask, AccessTransferRead);
          b.sideEffect();
        },
        [this, c, built, mask = r.mask](PassContext& ctx) {
          if (built.valid()) ctx.download(built, pyramids_[c].words().data(), layouts_[c].bytes());
          if (keepMasks_ && !embree_) ctx.download(mask, masks_[c].data(), masks_[c].size());
        });
  }
  g.compile();
  graph_ = std::move(graph);
}

void OcclusionPipeline::run(const std::vector<double>& q) {
  const auto t0 = std::chrono::steady_clock::now();
  if (embree_) {
    embree_->setPose(q);
    for (size_t c = 0; c < cameras_.size(); ++c) embree_->render(cameras_[c], masks_[c]);
    setupMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    if (!graph_) rebuild();
    graph_->execute();
    return;
  }
  const TriangleMesh arm = robot_.worldMesh(q);
  // Triangle setup is host work per camera; the cameras are independent.
  parallelFor(cameras_.size(), std::min<int>(defaultThreads(0), int(cameras_.size())),
              [&](size_t c) { setups_[c] = setupRaster(cameras_[c], arm.vertices, arm.triangles, options_); });
  bool fits = true;
  for (size_t c = 0; c < cameras_.size(); ++c) fits &= capacity_[c].fits(setups_[c]);
  setupMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!fits || !graph_) rebuild();
  graph_->execute();
}

}  // namespace hg
