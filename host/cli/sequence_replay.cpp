#include "host/cli/sequence_replay.h"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "engine/disk_cache.h"
#include "engine/error.h"
#include "host/cli/progress.h"
#include "host/common/mask_ops.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/segment/camera_node.h"
#include "host/synth/synth_writer.h"

namespace hg {

namespace fs = std::filesystem;

std::string defaultDataset(int threads) {
  const fs::path dir = cacheDir("datasets") / ("default-960x540-" + hex64(fnv1a64(defaultSceneJson())));
  if (fs::exists(dir / "robot" / "joints.csv")) return dir.string();
  Scene scene = defaultScene();
  scene.setImageSize(960, 540);
  std::printf("hullgraph: generating the default workcell (8 cameras, 960x540, %u frames) into %s, once\n",
              scene.frames, dir.string().c_str());
  ProgressBar bar("synth", scene.frames);
  SynthOptions opt;
  opt.outDir = dir.string();  // written into a staging folder and moved into place whole
  opt.threads = threads;
  opt.progress = [&](uint32_t done, uint32_t) { bar.update(done); };
  writeDataset(scene, nlohmann::json::parse(defaultSceneJson()), opt);
  bar.finish();
  return dir.string();
}

Workcell reconstructWorkcell(const DatasetScene& d, const ReconstructArgs& a, int threads) {
  const uint32_t staticDepth = a.staticDepth ? a.staticDepth : std::min(a.depth, 8u);
  Workcell wc;
  wc.cameras = d.cameras;
  wc.cell = d.scene.cell;
  wc.robot = d.scene.robot;
  wc.statics = std::make_shared<const StaticOcclusion>(
      StaticOcclusion::build(d.cameras, d.obstacles(), d.scene.cell, staticDepth, threads));
  wc.depth = a.depth;
  wc.unknownDepth = a.unknownDepth;
  wc.freeVotes = a.freeVotes;
  wc.freeMajority = a.freeMajority;
  wc.nodeBudget = a.nodeBudget;
  wc.frameBudgetMs = a.frameBudgetMs;
  return wc;
}

SegmentOptions reconstructSegmentOptions(const Scene& scene, const ReconstructArgs& a) {
  SegmentOptions o;
  o.setFrameRate(scene.fps);
  o.trainingFrames = uint32_t(std::lround(scene.startup * scene.fps));
  o.robotHue = true;
  o.abstainProbability = a.abstainProbability;
  o.darkLevel = a.darkLevel;
  o.clipLevel = a.clipLevel;
  o.abstainDistance = a.abstainDistance;
  a.background.apply(o);
  for (int k = 0; k < 3; ++k) o.robotColour[k] = uint8_t(std::clamp(std::lround(scene.robot.color[k] * 255.0), 0L, 255L));
  return o;
}

void rebuildPyramid(QuadtreePyramid& p, const uint8_t* mask, const Camera& cam, bool first) {
  const QuadtreeLayout layout(cam.width, cam.height);
  p = QuadtreePyramid(layout, quadtreeReference(layout, mask, first ? nullptr : p.words().data()));
}

std::shared_ptr<const Reconstruction> replayTo(Device& device, const DatasetScene& d, Server& server,
                                               const ReconstructArgs& a, uint32_t last,
                                               const std::function<void(uint32_t)>& progress) {
  const Dataset& ds = d.dataset;
  const auto& cams = d.cameras;
  const size_t nc = cams.size();
  if (last >= ds.frameCount)
    throw InputError("frame " + std::to_string(last) + " is past the dataset's last (" + std::to_string(ds.frameCount - 1) + ")");
  auto inputsFor = [&](uint32_t f) {
    FrameInputs in;
    in.cameras.resize(nc);
    for (size_t c = 0; c < nc; ++c) {
      in.cameras[c].captureTime = ds.joints[f].time;
      in.cameras[c].q = ds.joints[f].q;
    }
    return in;
  };
  if (a.silhouettes == "gt") {
    if (!ds.hasGroundTruth) throw InputError("--silhouettes gt needs a dataset with ground truth (gt/)");
    std::vector<QuadtreePyramid> pyramids(nc);
    FrameInputs in = inputsFor(last);
    in.fullUpdate = true;
    for (size_t c = 0; c < nc; ++c) {
      const std::vector<uint8_t> grown = growMask(readGtMask(ds, uint32_t(c), last, "person"), cams[c].width, cams[c].height);
      rebuildPyramid(pyramids[c], grown.data(), cams[c], true);
      in.cameras[c].silhouette = &pyramids[c];
    }
    auto rec = server.step(in);
    if (progress) progress(last + 1);
    return rec;
  }
  if (a.silhouettes != "segment") throw InputError("--silhouettes must be segment or gt, not '" + a.silhouettes + "'");
  const SegmentOptions segOpt = reconstructSegmentOptions(d.scene, a);
  const bool abstain = !a.noAbstain;
  OcclusionPipeline masks(device, cams, d.scene.robot, server.workcell().robotMasks, nullptr, /*keepMasks=*/true,
                          MaskSource::Raster, /*pyramids=*/false);
  CameraNodeOutputs out;
  out.silhouette = true;
  out.abstention = abstain;
  std::vector<std::unique_ptr<CameraNode>> nodes;
  for (const auto& c : cams) nodes.push_back(std::make_unique<CameraNode>(device, c.width, c.height, segOpt, true, out));
  std::shared_ptr<const Reconstruction> rec;
  std::vector<QuadtreePyramid> coarse(nc);  // the abstention as the nodes send it (--abstain-block)
  for (uint32_t f = 0; f <= last; ++f) {
    masks.run(ds.joints[f].q);
    FrameInputs in = inputsFor(f);
    for (size_t c = 0; c < nc; ++c) {
      const RgbImage img = readDatasetFrame(ds, uint32_t(c), f);
      nodes[c]->step(img.rgb.data(), masks.mask(c).data());
      in.cameras[c].silhouette = &nodes[c]->pyramid();
      if (abstain && a.abstainBlock > 1) {
        coarse[c] = nodes[c]->abstentionPyramid().coarsened(abstainBlockLevel(a), f ? &coarse[c] : nullptr);
        in.cameras[c].abstain = &coarse[c];
      } else if (abstain) {
        in.cameras[c].abstain = &nodes[c]->abstentionPyramid();
      }
    }
    rec = server.step(in);
    if (progress) progress(f + 1);
  }
  return rec;
}

}  // namespace hg
