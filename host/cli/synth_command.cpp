#include "host/cli/synth_command.h"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "engine/error.h"
#include "host/cli/progress.h"
#include "host/cli/cli_common.h"
#include "host/synth/dataset_scene.h"
#include "host/synth/synth_writer.h"

namespace hg {

using json = nlohmann::json;

namespace {

void parseImageSize(const std::string& text, const char* option, uint32_t& w, uint32_t& h) {
  unsigned long pw = 0, ph = 0;
  char x = 0, rest = 0;
  if (std::sscanf(text.c_str(), "%lu%c%lu%c", &pw, &x, &ph, &rest) != 3 || (x != 'x' && x != 'X') ||
      text.find_first_of("+- ") != std::string::npos || pw < 1 || ph < 1 || pw > kMaxImageSide || ph > kMaxImageSide)
    throw InputError(std::string(option) + " " + text + ": expected WxH, each side 1 to " +
                     std::to_string(kMaxImageSide) + " (e.g. 640x480)");
  w = uint32_t(pw);
  h = uint32_t(ph);
}

}  // namespace

CLI::App* addSynthCommand(CLI::App& app, SynthArgs& a) {
  auto* c = app.add_subcommand(
      "synth", "Render a synthetic workcell (cameras, robot, people) with exact ground truth");
  c->add_option("--scene", a.scene, "Scene JSON (default: the embedded default workcell)");
  c->add_option("--out", a.out, "Write the dataset to this folder");
  c->add_option("--frames", a.frames, "Frames to render (default: the scene's)")
      ->check(CLI::Range(1, 1000000));
  c->add_option("--width", a.width, "Image width (default: the scene's cameras)")
      ->check(CLI::Range(1u, kMaxImageSide));
  c->add_option("--height", a.height, "Image height")->check(CLI::Range(1u, kMaxImageSide));
  c->add_option("--preview", a.preview,
                "Write a PNG contact sheet of all cameras with ground-truth overlays");
  c->add_option("--preview-frame", a.previewFrame, "Frame shown in the preview (default 0)");
  c->add_option("--sweep", a.sweep,
                "Also write N depth images of a hand-held sensor's loop under OUT/sweep, with depth noise "
                "and tracking error")
      ->check(CLI::Range(0, 100000));
  c->add_option("--sweep-size", a.sweepSize, "The sweep's image size WxH (default 640x480; 58 degrees wide)");
  c->add_flag("--sweep-perfect", a.sweepPerfect, "Sweep without depth noise and tracking error (the reference run)");
  c->add_flag("--sweep-world-frame", a.sweepWorldFrame,
              "Write the sweep's tracked poses in the world frame, not the tracker's gravity-aligned frame");
  c->add_option("--png-level", a.pngLevel, "zlib level of the PNGs (0-9)")->check(CLI::Range(0, 9));
  c->add_flag("--no-gt", a.noGroundTruth, "Skip the ground-truth masks and depth");
  c->add_flag("--print-scene", a.printScene, "Print the default scene JSON and exit");
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

CLI::App* addDatasetCommand(CLI::App& app, DatasetArgs& a) {
  auto* c = app.add_subcommand("dataset", "Validate a dataset folder and summarize it");
  c->add_option("dir", a.dir, "Dataset folder")->required();
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  c->add_flag("--quick", a.quick,
              "Check the layout and image headers only; do not decode every frame and ground-truth image");
  return c;
}

int runSynth(const SynthArgs& a, int threads) {
  if (a.printScene) {
    std::fputs(defaultSceneJson(), stdout);
    return 0;
  }
  if (a.out.empty() && a.preview.empty()) throw InputError("synth needs --out DIR, --preview FILE, or both");
  if ((a.width == 0) != (a.height == 0)) throw InputError("give --width and --height together");
  uint32_t sweepWidth = 0, sweepHeight = 0;
  parseImageSize(a.sweepSize, "--sweep-size", sweepWidth, sweepHeight);
  if (a.sweep && a.out.empty()) throw InputError("--sweep needs --out DIR");
  json sceneJson;
  Scene scene;
  if (a.scene.empty()) {
    sceneJson = json::parse(defaultSceneJson());
    scene = defaultScene();
  } else {
    scene = loadScene(a.scene);
    std::ifstream in(a.scene);
    sceneJson = json::parse(in);
  }
  if (a.frames) scene.frames = a.frames;
  if (a.width) scene.setImageSize(a.width, a.height);
  if (a.previewFrame >= scene.frames)
    throw InputError("--preview-frame " + std::to_string(a.previewFrame) + " is past the last frame (" +
                     std::to_string(scene.frames - 1) + ")");
  std::printf("scene: %s\n  %zu cameras %ux%u, %u frames at %.1f fps, %zu static faces, %zu people, %zu-axis robot\n",
              scene.name.c_str(), scene.cameras.size(), scene.cameras[0].width, scene.cameras[0].height,
              scene.frames, scene.fps, scene.staticFaceCount(), scene.people.size(), scene.robot.dof());
  json report = {{"command", "synth"}, {"scene", scene.name}, {"cameras", scene.cameras.size()},
                 {"width", scene.cameras[0].width}, {"height", scene.cameras[0].height}};
  SynthOptions opt;
  opt.outDir = a.out;
  opt.groundTruth = !a.noGroundTruth;
  opt.pngLevel = a.pngLevel;
  opt.threads = threads;
  if (!a.out.empty()) {
    ProgressBar bar("rendering", size_t(scene.frames) * scene.cameras.size());
    opt.progress = [&](uint32_t done, uint32_t) { bar.update(done); };
    const SynthStats st = writeDataset(scene, sceneJson, opt);
    bar.finish();
    std::printf("  wrote %s: %.1f s (render %.1f s = %.3f s per frame of %u cameras, %.2f Mrays/s; PNG %.1f s)\n",
                a.out.c_str(), st.totalSeconds, st.renderSeconds, st.renderSeconds / st.frames, st.cameras,
                st.megaraysPerSecond(), st.writeSeconds);
    report["dataset"] = st.toJson();
    report["out"] = a.out;
  }
  if (!a.preview.empty() || a.sweep) {
    WorkcellRenderer renderer(scene, threads);
    if (!a.preview.empty()) {
      writePng(a.preview, contactSheet(scene, renderer, a.previewFrame, 480));
      std::printf("  preview of frame %u: %s\n", a.previewFrame, a.preview.c_str());
      report["preview"] = a.preview;
    }
    if (a.sweep) {
      renderer.setFrame(0);
      SweepOptions sweep = a.sweepPerfect ? SweepOptions::perfect() : SweepOptions{};
      sweep.worldFrame = a.sweepWorldFrame;
      sweep.seed = scene.seed;
      ProgressBar bar("depth sweep", a.sweep);
      opt.progress = [&](uint32_t done, uint32_t) { bar.update(done); };
      const SweepStats ss =
          writeDepthSweep(renderer, depthSweepPath(scene, a.sweep, sweepWidth, sweepHeight), a.out, opt, sweep);
      bar.finish();
      std::printf("  depth sweep: %u images %ux%u in %s/sweep (%s, poses in the %s frame, %.1f %% of pixels missing)\n",
                  a.sweep, ss.width, ss.height, a.out.c_str(),
                  a.sweepPerfect ? "perfect" : "depth noise and tracking error", a.sweepWorldFrame ? "world" : "tracker",
                  100 * ss.missingFraction);
      report["sweep_frames"] = a.sweep;
      report["sweep"] = {{"frames", ss.frames},
                         {"width", ss.width},
                         {"height", ss.height},
                         {"perfect", a.sweepPerfect},
                         {"frame", a.sweepWorldFrame ? "world" : "tracker"},
                         {"missing_fraction", ss.missingFraction}};
    }
  }
  writeReport(a.report, report);
  return 0;
}

int runDataset(const DatasetArgs& a) {
  // The layout, the scene and how the two fit together.
  const DatasetScene opened = openDatasetScene(a.dir);
  const Dataset& ds = opened.dataset;
  const Scene& scene = opened.scene;
  if (scene.cameras.size() != ds.cameras.size())
    throw InputError(a.dir + "/scene.json: names " + std::to_string(scene.cameras.size()) + " cameras, the dataset has " +
                     std::to_string(ds.cameras.size()));
  const auto t0 = std::chrono::steady_clock::now();
  if (!a.quick) {
    ProgressBar bar("decoding frames", uint32_t(ds.cameras.size()));
    verifyDatasetContents(ds, [&](uint32_t done, uint32_t) { bar.update(done); });
    bar.finish();
  }
  const double contentSeconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("dataset %s: valid\n  %zu cameras, %u frames, %zu joints per frame, ground truth: %s\n",
              a.dir.c_str(), ds.cameras.size(), ds.frameCount,
              ds.joints.empty() ? size_t(0) : ds.joints[0].q.size(), ds.hasGroundTruth ? "yes" : "no");
  json cams = json::array();
  for (const auto& c : ds.cameras) {
    std::printf("  %-8s %ux%u  fx %.1f  centre (%.2f, %.2f, %.2f)  %s\n", c.camera.name.c_str(),
                c.camera.width, c.camera.height, c.camera.fx, c.camera.center().x(), c.camera.center().y(),
                c.camera.center().z(), c.videoPath.empty() ? "png frames" : "video");
    cams.push_back({{"name", c.camera.name}, {"width", c.camera.width}, {"height", c.camera.height},
                    {"video", !c.videoPath.empty()}});
  }
  if (!a.quick)
    std::printf("  every frame%s decoded and checked in %.2f s\n", ds.hasGroundTruth ? " and ground-truth image" : "",
                contentSeconds);
  writeReport(a.report, {{"command", "dataset"}, {"dir", a.dir}, {"valid", true}, {"cameras", cams},
                         {"frames", ds.frameCount}, {"ground_truth", ds.hasGroundTruth},
                         {"contents_checked", !a.quick}, {"contents_seconds", contentSeconds}});
  return 0;
}

}  // namespace hg
