#include "host/cli/capture_command.h"

#include <cstdio>
#include <filesystem>
#include <sstream>

#include "engine/error.h"
#include "engine/file_io.h"
#include "host/capture/brep_capture.h"
#include "host/capture/brep_export.h"
#include "host/capture/brep_preview.h"
#include "host/capture/brep_score.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/io/camera_yaml.h"
#include "host/synth/renderer.h"

namespace hg {

namespace fs = std::filesystem;

namespace {

// "tx ty tz yaw_deg" or 16 numbers (a row-major 4x4): the tracker -> world transform.
Eigen::Isometry3d parseTransform(const std::string& text) {
  std::istringstream is(text);
  std::vector<double> v;
  double x;
  while (is >> x) v.push_back(x);
  if (!is.eof() || (v.size() != 4 && v.size() != 16))
    throw InputError("--transform \"" + text + "\": expected \"tx ty tz yaw_deg\" or 16 numbers of a 4x4 matrix");
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  if (v.size() == 4) {
    T.linear() = Eigen::AngleAxisd(v[3] * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
    T.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
    return T;
  }
  Eigen::Matrix4d M;
  for (int i = 0; i < 16; ++i) M(i / 4, i % 4) = v[i];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-6 || R.determinant() < 0 ||
      M.row(3).head<3>().norm() > 1e-12 || std::abs(M(3, 3) - 1) > 1e-12)
    throw InputError("--transform: the 4x4 matrix is not a rigid transform");
  T.linear() = R;
  T.translation() = M.topRightCorner<3, 1>();
  return T;
}

std::string previewName(const std::string& path, uint32_t frame) {
  const fs::path p(path);
  char buf[32];
  std::snprintf(buf, sizeof buf, "_%06u", frame);
  return (p.parent_path() / (p.stem().string() + buf + p.extension().string())).string();
}

}  // namespace

CLI::App* addCaptureCommand(CLI::App& app, CaptureArgs& a) {
  auto* c = app.add_subcommand("capture",
                               "Planar B-Reps of the static obstacles from a hand-held depth sweep (fused, aligned to "
                               "the cell, scored against the scene when it is known)");
  c->add_option("--sweep", a.sweep, "Sweep folder (hullgraph synth --sweep: DIR/sweep or the dataset folder)");
  c->add_option("--tum", a.tum, "TUM RGB-D sequence folder (depth/, groundtruth.txt, associations.txt)");
  c->add_option("--intrinsics", a.intrinsics, "With --tum: the depth camera's calibration YAML (default: TUM's 525/319.5/239.5)");
  c->add_option("--out", a.out, "Write the B-Rep to FILE.obj (faces as captured) and FILE.json (the conservative copy "
                                "for --static-breps)")
      ->required();
  c->add_option("--scene", a.scene,
                "Scene JSON of the cell (cell bounds, robot and its pose, ground truth); default: the sweep's dataset "
                "scene.json, else the embedded default");
  c->add_option("--every", a.every, "Use every k-th frame")->check(CLI::Range(1u, 100000u));
  c->add_option("--frames", a.frames, "Use at most N frames")->check(CLI::Range(1u, 10000000u));
  c->add_option("--refine", a.refine, "Rounds of joint refinement of poses and planes")->check(CLI::Range(0, 100));
  c->add_option("--transform", a.transform, "Tracker to world: \"tx ty tz yaw_deg\" or a row-major 4x4, applied first");
  c->add_flag("--no-align", a.noAlign, "No automatic alignment to the floor, walls and robot (only --transform)");
  c->add_flag("--no-register", a.noRegister, "Trust the tracked poses (no frame-to-model registration)");
  c->add_option("--error-bound", a.errorBound, "Metres the conservative closure is grown by (default 0.05: what the default sweep at 320x240 needs for no hidden point to go unmarked; 0.04 suffices at 640x480)")
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("--no-score", a.noScore, "Skip the score against the scene's ground truth");
  c->add_option("--preview", a.preview, "Write a PNG of the model (top and front views)");
  c->add_option("--preview-every", a.previewEvery, "Also write FILE_NNNNNN.png of the growing model every N frames")
      ->check(CLI::Range(1u, 1000000u));
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  return c;
}

int runCapture(const CaptureArgs& a, int /*threads*/) {
  if (a.sweep.empty() == a.tum.empty()) throw InputError("capture needs exactly one of --sweep DIR and --tum DIR");
  if (!a.intrinsics.empty() && a.tum.empty()) throw InputError("--intrinsics goes with --tum");
  if (a.previewEvery && a.preview.empty()) throw InputError("--preview-every needs --preview FILE.png");
  const auto wall = Clock::now();
  const std::string obj = fs::path(a.out).replace_extension(".obj").string();
  const std::string json = fs::path(a.out).replace_extension(".json").string();
  // --out FILE.obj also writes FILE.json: a report or preview of that name would overwrite it.
  for (const std::string& f : {a.report, a.preview})
    if (!f.empty() && (fs::weakly_canonical(f) == fs::weakly_canonical(json) || fs::weakly_canonical(f) == fs::weakly_canonical(obj)))
      throw InputError(f + ": is where --out " + a.out + " writes the B-Rep; give the report or preview another name");
  std::optional<Camera> intr;
  if (!a.intrinsics.empty()) intr = readCameraYaml(a.intrinsics);
  const DepthSweep sweep = a.tum.empty() ? readSweepFolder(a.sweep) : readTumSequence(a.tum, intr ? &*intr : nullptr);
  for (const std::string& f : {obj, json, a.preview}) {
    if (f.empty()) continue;
    const fs::path parent = fs::path(f).parent_path();
    std::error_code ec;
    if (!parent.empty()) fs::create_directories(parent, ec);
    const OutputFile probe(f);  // fail on an unwritable output before the work, not after it
  }
  // The scene: given, else the synthetic dataset the sweep belongs to, else the default cell.
  Scene scene;
  std::string sceneOrigin = "the embedded default scene";
  std::string scenePath = a.scene;
  if (scenePath.empty() && !a.sweep.empty()) {
    for (const fs::path& p : {fs::path(a.sweep) / "scene.json", fs::path(a.sweep).parent_path() / "scene.json"})
      if (fs::is_regular_file(p)) {
        scenePath = p.string();
        break;
      }
  }
  if (!scenePath.empty()) {
    scene = loadScene(scenePath);
    sceneOrigin = scenePath;
  } else {
    scene = defaultScene();
  }
  const std::vector<double> q = scene.jointsAt(0);

  CaptureOptions opt;
  opt.every = a.every;
  opt.maxFrames = a.frames;
  opt.refineRounds = a.refine;
  opt.errorBound = a.errorBound;
  opt.fusion.registerFrames = !a.noRegister;
  opt.alignment.automatic = !a.noAlign;
  if (!a.transform.empty()) opt.alignment.initial = parseTransform(a.transform);
  else if (sweep.worldFrame) opt.alignment.initial = Eigen::Isometry3d::Identity();
  const uint32_t total = uint32_t((sweep.size() + a.every - 1) / a.every);
  ProgressBar bar("capture", a.frames ? std::min(a.frames, total) : total);
  opt.progress = [&](uint32_t done, uint32_t all, const BrepFusion& fusion) {
    bar.update(done);
    if (a.previewEvery && (done % a.previewEvery == 0) && done < all) {
      // Before alignment the model is in the tracker's frame: framed by its own extent.
      const CapturedBrep partial = fusion.model();
      Box3 box{Eigen::Vector3d::Constant(1e30), Eigen::Vector3d::Constant(-1e30)};
      for (const auto& f : partial.faces)
        for (const auto& v : f.outline) {
          box.lo = box.lo.cwiseMin(v);
          box.hi = box.hi.cwiseMax(v);
        }
      if (partial.faces.empty()) box = scene.cell;
      box.lo.array() -= 0.2;
      box.hi.array() += 0.2;
      writeBrepPreview(previewName(a.preview, done), partial, box);
    }
  };
  std::printf("capture: %zu depth frames %ux%u from %s (%s poses), cell and robot from %s\n", sweep.size(),
              sweep.cameras[0].width, sweep.cameras[0].height, a.tum.empty() ? a.sweep.c_str() : a.tum.c_str(),
              sweep.worldFrame ? "world" : "tracker", sceneOrigin.c_str());
  CaptureResult res = captureBrep(sweep, scene.cell, &scene.robot, q, opt);
  bar.finish();
  writeBrepObj(obj, res.brep);
  nlohmann::json report = {{"command", "capture"}, {"source", a.tum.empty() ? a.sweep : a.tum}, {"scene", sceneOrigin},
                           {"obj", obj}, {"json", json}, {"capture", res.toJson()}};
  const nlohmann::json cj = res.toJson();
  std::printf("  %u frames: plane extraction p50 %.2f ms (%.0f frames/s on one core), fusion %.0f ms, refinement %.0f ms, "
              "alignment %.0f ms\n",
              res.frames, cj["extract_ms"]["p50"].get<double>(), cj["extract_ms"]["fps_one_core"].get<double>(), res.fuseMs,
              res.refineMs, res.alignMs);
  std::printf("  alignment: %s\n", res.alignment.summary().c_str());
  if (res.poseErrorMeanMm >= 0)
    std::printf("  camera centres against the truth: tracked mean %.1f / max %.1f mm, registered mean %.1f / max %.1f mm\n",
                res.trackedErrorMeanMm, res.trackedErrorMaxMm, res.poseErrorMeanMm, res.poseErrorMaxMm);
  std::printf("  faces: %u obstacle, %u floor, %u wall, %u robot (%u outside the cell dropped)\n",
              cj["obstacle_faces"].get<uint32_t>(), res.alignment.floorFaces, res.alignment.wallFaces,
              res.alignment.robotFaces, res.alignment.outsideFaces);
  std::vector<GroundTruthFace> gt;
  const bool score = !a.noScore && !sweep.truth.empty() && !scene.statics.empty();
  if (score) {
    gt = groundTruthFaces(scene);
    WorkcellRenderer renderer(scene);
    renderer.setFrame(0);
    markVisibility(gt, renderer, sweep.truth);
    const BrepScore s = scoreBrep(res.brep, gt);
    std::printf("\n%s\n", s.table(gt).c_str());
    report["score"] = s.toJson(gt);
  } else if (!a.noScore) {
    std::printf("  (no score: the sweep has no true poses or the scene no static obstacles)\n");
  }
  writeBrepSceneJson(json, res.brep, {{"source", a.tum.empty() ? a.sweep : a.tum}, {"frames", res.frames}});
  if (!a.preview.empty()) writeBrepPreview(a.preview, res.brep, scene.cell, score ? &gt : nullptr);
  std::printf("  wrote %s and %s (grown by %.0f mm for --static-breps)%s%s in %.1f s\n", obj.c_str(), json.c_str(),
              1e3 * res.brep.errorBound, a.preview.empty() ? "" : ", ", a.preview.c_str(), msSince(wall) / 1e3);
  report["wall_s"] = msSince(wall) / 1e3;
  writeReport(a.report, report);
  return 0;
}

}  // namespace hg
