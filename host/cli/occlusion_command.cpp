#include "host/cli/occlusion_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/capture/brep_export.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/dataset/dataset.h"
#include "host/io/contact_sheet.h"
#include "host/occlusion/embree_occlusion.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/occlusion/static_occlusion.h"
#include "host/synth/dataset_scene.h"
#include "kernels/raster/raster.h"

namespace hg {

namespace fs = std::filesystem;
using json = nlohmann::json;

CLI::App* addOcclusionCommand(CLI::App& app, OcclusionArgs& a) {
  auto* c = app.add_subcommand("occlusion",
                               "Robot occlusion masks of a dataset (raster kernels and Embree) against its ground truth");
  c->add_option("--dataset", a.dataset, "Dataset folder (hullgraph synth writes one)")->required();
  c->add_option("--out", a.out, "Write masks (masks/cam_XX/NNNNNN.png) and overlay.png here")->required();
  c->add_option("--backend", a.backend, "cpu, vulkan, opencl, or embree (ray-cast masks, CPU backend for the rest)");
  c->add_option("--coverage", a.coverage, "conservative (never under-covers) or centre (pixel centres)")
      ->check(CLI::IsMember({"conservative", "centre"}));
  c->add_option("--dilation", a.dilation, "Grow conservative masks by this many pixels")->check(CLI::Range(0, 64));
  c->add_option("--frames", a.frames, "Only the first N frames")->check(CLI::Range(1u, 10000000u));
  c->add_option("--preview-frame", a.previewFrame, "Frame of overlay.png (default: the middle one)")->check(CLI::Range(0, 10000000));
  c->add_option("--static", a.staticFile, "Static occlusion octree (hullgraph static-occlusion) the graph holds");
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

namespace {


struct Tally {
  uint64_t truth = 0, masked = 0, missed = 0, extra = 0, inter = 0, uni = 0;
  uint64_t embreeDiff = 0, embreeDiffEdge = 0;
  json toJson() const {
    return {{"gt_pixels", truth},  {"mask_pixels", masked}, {"missed", missed}, {"extra", extra},
            {"iou", uni ? double(inter) / uni : 1.0}, {"embree_differing", embreeDiff},
            {"embree_differing_on_edges", embreeDiffEdge}};
  }
  void add(const Tally& o) {
    truth += o.truth; masked += o.masked; missed += o.missed; extra += o.extra;
    inter += o.inter; uni += o.uni; embreeDiff += o.embreeDiff; embreeDiffEdge += o.embreeDiffEdge;
  }
};

// A pixel on the border of the Embree mask: some 8-neighbour has the other value.
bool onEdge(const std::vector<uint8_t>& m, uint32_t w, uint32_t h, uint32_t x, uint32_t y) {
  const bool v = m[size_t(y) * w + x] != 0;
  for (int dy = -1; dy <= 1; ++dy)
    for (int dx = -1; dx <= 1; ++dx) {
      const int64_t xx = int64_t(x) + dx, yy = int64_t(y) + dy;
      if (xx < 0 || yy < 0 || xx >= w || yy >= h) continue;
      if ((m[size_t(yy) * w + xx] != 0) != v) return true;
    }
  return false;
}

}  // namespace

int runOcclusion(const OcclusionArgs& a, const BackendOptions& backendOptions, int threads) {
  const DatasetScene opened = openDatasetScene(a.dataset);
  const Dataset& ds = opened.dataset;
  const Scene& scene = opened.scene;
  const RobotModel& robot = scene.robot;
  const OutputFolder outputFolder(a.out);
  const uint32_t frames = a.frames ? std::min(a.frames, ds.frameCount) : ds.frameCount;
  const uint32_t previewFrame = a.previewFrame >= 0 ? uint32_t(a.previewFrame) : frames / 2;
  if (previewFrame >= frames) throw InputError("--preview-frame " + std::to_string(previewFrame) + " is past the last frame");
  RasterOptions opt;
  opt.coverage = a.coverage == "centre" ? RasterCoverage::PixelCentre : RasterCoverage::Conservative;
  opt.dilation = a.dilation;
  if (opt.dilation && opt.coverage != RasterCoverage::Conservative) throw InputError("--dilation needs --coverage conservative");
  // "embree": masks by ray casting on the host, the rest of the graph on the CPU backend.
  const bool useEmbree = a.backend == "embree";
  auto dev = requireDevice(useEmbree ? BackendKind::Cpu : parseBackend(a.backend), backendOptions);

  const size_t nc = ds.cameras.size();
  std::vector<Camera> cams;
  for (const auto& c : ds.cameras) cams.push_back(c.camera);
  std::unique_ptr<StaticOcclusion> statics;
  if (!a.staticFile.empty()) {
    statics = std::make_unique<StaticOcclusion>(StaticOcclusion::load(a.staticFile));
    std::vector<PolygonMesh> obstacles;
    for (const auto& o : scene.statics) obstacles.push_back(o.mesh);
    if (statics->sourceHash() != StaticOcclusion::hashSources(cams, obstacles))
      throw InputError(a.staticFile + ": built for other cameras or obstacles than " + a.dataset + "'s");
  }
  // The server's frame graph: robot masks -> occlusion quadtrees for every camera.
  OcclusionPipeline pipeline(*dev, cams, robot, opt, statics.get(), /*keepMasks=*/true,
                             useEmbree ? MaskSource::Embree : MaskSource::Raster);
  EmbreeOcclusion embree(robot, true, threads);
  std::vector<Tally> tallies(nc);
  double setupMs = 0, rasterMs = 0, rasterDeviceMs = 0, quadtreeDeviceMs = 0, embreeMs = 0;
  std::vector<std::vector<uint8_t>> gts(nc), embreeMasks(nc);
  std::vector<RgbImage> previewImages(nc);
  std::vector<std::vector<uint8_t>> previewMasks(nc), previewMissed(nc), previewExtra(nc);
  ProgressBar bar("occlusion " + a.backend, size_t(frames) * nc);
  for (uint32_t f = 0; f < frames; ++f) {
    const std::vector<double>& q = ds.joints[f].q;
    embree.setPose(q);
    auto t = Clock::now();
    pipeline.run(q);
    rasterMs += msSince(t) - pipeline.lastSetupMs();
    setupMs += pipeline.lastSetupMs();
    for (const auto& pt : pipeline.graph().passTimings()) {
      if (pt.name.size() > 13 && pt.name.compare(pt.name.size() - 13, 13, ".robot.raster") == 0) rasterDeviceMs += pt.gpuNs * 1e-6;
      if (pt.name.find(".quadtree.") != std::string::npos) quadtreeDeviceMs += pt.gpuNs * 1e-6;
    }
    for (size_t c = 0; c < nc; ++c) {
      const Camera& cam = ds.cameras[c].camera;
      const uint32_t w = cam.width, h = cam.height;
      const std::vector<uint8_t>& mask = pipeline.mask(c);
      t = Clock::now();
      embree.render(cam, embreeMasks[c]);
      embreeMs += msSince(t);
      Tally& tl = tallies[c];
      if (ds.hasGroundTruth) gts[c] = readGtMask(ds, uint32_t(c), f, "robot");
      for (size_t i = 0; i < mask.size(); ++i) {
        const bool m = mask[i] != 0, e = embreeMasks[c][i] != 0;
        tl.masked += m;
        if (m != e) {
          ++tl.embreeDiff;
          tl.embreeDiffEdge += onEdge(embreeMasks[c], w, h, uint32_t(i % w), uint32_t(i / w));
        }
        if (!ds.hasGroundTruth) continue;
        const bool g = gts[c][i] != 0;
        tl.truth += g;
        tl.missed += g && !m;
        tl.extra += m && !g;
        tl.inter += g && m;
        tl.uni += g || m;
      }
      const fs::path dir = fs::path(a.out) / "masks" / ds.cameras[c].camera.name;
      if (f == 0) {
        std::error_code ec;
        fs::create_directories(dir, ec);
        if (ec) throw InputError(dir.string() + ": cannot create folder: " + ec.message());
      }
      char name[32];
      std::snprintf(name, sizeof name, "%06u.png", f);
      writePngGray((dir / name).string(), w, h, mask, 1);
      if (f == previewFrame) {
        previewImages[c] = readDatasetFrame(ds, uint32_t(c), f);
        previewMasks[c] = mask;
        previewMissed[c].assign(mask.size(), 0);
        previewExtra[c].assign(mask.size(), 0);
        if (ds.hasGroundTruth)
          for (size_t i = 0; i < mask.size(); ++i) {
            previewMissed[c][i] = gts[c][i] && !mask[i] ? 255 : 0;
            previewExtra[c][i] = mask[i] && !gts[c][i] ? 255 : 0;
          }
      }
      bar.update(size_t(f) * nc + c + 1);
    }
  }
  bar.finish();

  std::vector<SheetTile> tiles;
  for (size_t c = 0; c < nc; ++c)
    tiles.push_back({&previewImages[c],
                     {{&previewMasks[c], {40, 90, 255}, 0.5f, false},
                      {&previewExtra[c], {255, 220, 0}, 0.8f, false},
                      {&previewMissed[c], {255, 0, 0}, 1.0f, false}}});
  const std::string overlay = (fs::path(a.out) / "overlay.png").string();
  writePng(overlay, contactSheet(tiles, 480));

  std::printf("occlusion masks: %zu cameras, %u frames, %s coverage (dilation %u) on %s (%s)\n", nc, frames,
              useEmbree ? "Embree pixel-centre" : a.coverage.c_str(), a.dilation, a.backend.c_str(),
              dev->info().deviceName.c_str());
  std::printf("  %-8s %10s %10s %8s %8s %7s %10s %8s\n", "camera", "gt px", "mask px", "missed", "extra", "IoU",
              "!=embree", "on edge");
  Tally total;
  json camReports = json::array();
  for (size_t c = 0; c < nc; ++c) {
    const Tally& t = tallies[c];
    total.add(t);
    std::printf("  %-8s %10llu %10llu %8llu %8llu %7.4f %10llu %8llu\n", ds.cameras[c].camera.name.c_str(),
                (unsigned long long)t.truth, (unsigned long long)t.masked, (unsigned long long)t.missed,
                (unsigned long long)t.extra, t.uni ? double(t.inter) / t.uni : 1.0, (unsigned long long)t.embreeDiff,
                (unsigned long long)t.embreeDiffEdge);
    json j = t.toJson();
    j["camera"] = ds.cameras[c].camera.name;
    camReports.push_back(j);
  }
  std::printf("  %-8s %10llu %10llu %8llu %8llu %7.4f %10llu %8llu\n", "all", (unsigned long long)total.truth,
              (unsigned long long)total.masked, (unsigned long long)total.missed, (unsigned long long)total.extra,
              total.uni ? double(total.inter) / total.uni : 1.0, (unsigned long long)total.embreeDiff,
              (unsigned long long)total.embreeDiffEdge);
  std::printf("  per frame of %zu cameras: setup %.2f ms (host); frame graph %.2f ms wall: raster %.2f ms + quadtrees %.2f ms "
              "device; Embree %.2f ms\n",
              nc, setupMs / frames, rasterMs / frames, rasterDeviceMs / frames, quadtreeDeviceMs / frames, embreeMs / frames);
  if (statics)
    std::printf("  static occlusion: %zu nodes (%.1f MB) held by the graph\n", statics->nodes().size(), statics->bytes() / 1e6);
  std::printf("  overlay of frame %u (blue: mask, yellow: extra, red: missed): %s\n", previewFrame, overlay.c_str());
  const bool conservativeMissed =
      ds.hasGroundTruth && !useEmbree && opt.coverage == RasterCoverage::Conservative && total.missed > 0;
  if (conservativeMissed) std::printf("  FAILED: conservative masks missed %llu robot pixels\n", (unsigned long long)total.missed);
  writeReport(a.report, {{"command", "occlusion"},
                         {"device", deviceJson(dev->info())},
                         {"coverage", a.coverage},
                         {"dilation", a.dilation},
                         {"frames", frames},
                         {"ground_truth", ds.hasGroundTruth},
                         {"cameras", camReports},
                         {"total", total.toJson()},
                         {"ms_per_frame", {{"setup", setupMs / frames}, {"graph_wall", rasterMs / frames},
                                           {"raster_device", rasterDeviceMs / frames},
                                           {"quadtree_device", quadtreeDeviceMs / frames}, {"embree", embreeMs / frames}}},
                         {"overlay", overlay}});
  return conservativeMissed ? 1 : 0;
}

CLI::App* addStaticOcclusionCommand(CLI::App& app, StaticOcclusionArgs& a) {
  auto* c = app.add_subcommand("static-occlusion",
                               "Build the static occlusion octree of a dataset's rig and B-Reps, save it, check it by ray casting");
  c->add_option("--dataset", a.dataset, "Dataset folder (cameras and scene.json with the static obstacles)")->required();
  c->add_option("--out", a.out, "Write the octree to FILE")->required();
  c->add_option("--static-breps", a.staticBreps,
                "Build from these static obstacles instead of the scene's (hullgraph capture's .json, or an OBJ); the "
                "ray-cast check still holds the octree to the scene's own obstacles");
  c->add_option("--depth", a.depth, "Maximum octree depth (9: 512^3)")->check(CLI::Range(0, 12));
  c->add_option("--samples", a.samples, "Random points checked against ray casting")->check(CLI::Range(0, 100000000));
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

int runStaticOcclusion(const StaticOcclusionArgs& a, int threads) {
  DatasetScene opened = openDatasetScene(a.dataset);
  const Scene& scene = opened.scene;
  const std::vector<Camera>& cams = opened.cameras;
  // The scene's own obstacles are the truth the ray-cast check holds the octree to, also when
  // the octree is built from other B-Reps (a capture): then a hidden-but-clear pair is a place
  // where the capture would let a camera vote free behind a real obstacle.
  std::vector<PolygonMesh> truth;
  for (const auto& o : scene.statics) truth.push_back(o.mesh);
  if (!a.staticBreps.empty()) opened.staticOverride = readStaticBreps(a.staticBreps);
  const std::vector<PolygonMesh> obstacles = opened.obstacles();
  size_t faces = 0;
  for (const auto& o : obstacles) faces += o.faces.size();
  {  // fail on an unwritable output before the build, not after it
    const OutputFile probe(a.out);  // a temporary beside it, removed again; the old file stays
  }
  auto t = Clock::now();
  const StaticOcclusion so = StaticOcclusion::build(cams, obstacles, scene.cell, a.depth, threads);
  const double buildMs = msSince(t);
  so.save(a.out);
  t = Clock::now();
  const StaticOcclusion back = StaticOcclusion::load(a.out);
  const double loadMs = msSince(t);
  if (back.nodes().size() != so.nodes().size() || back.sourceHash() != so.sourceHash())
    throw DeviceError(a.out + ": did not read back what was written");
  uint64_t leaves = 0;
  for (const auto& n : so.nodes()) leaves += n.firstChild == 0;
  const StaticOcclusionCheck chk = checkStaticOcclusion(so, cams, truth, a.samples, 1);
  std::printf("static occlusion octree: %zu cameras %ux%u, %zu obstacle faces, depth %u (%u^3)\n", cams.size(),
              cams[0].width, cams[0].height, faces, a.depth, 1u << a.depth);
  std::printf("  build %.0f ms, %zu nodes (%llu leaves), %.2f MB; saved to %s, loaded in %.1f ms\n", buildMs,
              so.nodes().size(), (unsigned long long)leaves, so.bytes() / 1e6, a.out.c_str(), loadMs);
  std::printf("  ray-cast check at %u points: %llu (point, camera) pairs in view, %llu hidden; hidden but clear: %llu;\n"
              "  visible but marked partial: %llu (%.2f%%), visible but marked full: %llu, hidden and marked full: %llu (%.1f%%)\n",
              a.samples, (unsigned long long)chk.checks, (unsigned long long)chk.hidden, (unsigned long long)chk.hiddenUnmarked,
              (unsigned long long)chk.visiblePartial, chk.checks ? 100.0 * chk.visiblePartial / chk.checks : 0.0,
              (unsigned long long)chk.visibleFull, (unsigned long long)chk.hiddenFull,
              chk.hidden ? 100.0 * chk.hiddenFull / chk.hidden : 0.0);
  writeReport(a.report, {{"command", "static-occlusion"}, {"depth", a.depth}, {"cameras", cams.size()},
                         {"faces", faces}, {"build_ms", buildMs}, {"load_ms", loadMs}, {"nodes", so.nodes().size()},
                         {"leaves", leaves}, {"bytes", so.bytes()},
                         {"check", {{"samples", a.samples}, {"pairs", chk.checks}, {"hidden", chk.hidden},
                                    {"hidden_unmarked", chk.hiddenUnmarked}, {"visible_partial", chk.visiblePartial},
                                    {"visible_full", chk.visibleFull}, {"hidden_full", chk.hiddenFull}}}});
  if (chk.hiddenUnmarked) {
    std::printf("  FAILED: %llu hidden points were not marked\n", (unsigned long long)chk.hiddenUnmarked);
    return 1;
  }
  return 0;
}

}  // namespace hg
