#include "host/cli/segment_command.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>

#include "engine/error.h"
#include "engine/quiet_stderr.h"
#include "host/cli/cli_common.h"
#include "host/cli/progress.h"
#include "host/dataset/dataset.h"
#include "host/io/contact_sheet.h"
#include "host/occlusion/occlusion_pipeline.h"
#include "host/segment/camera_node.h"
#include "host/segment/segment_eval.h"
#include "host/synth/dataset_scene.h"

namespace hg {

namespace fs = std::filesystem;
using json = nlohmann::json;

CLI::App* addSegmentCommand(CLI::App& app, SegmentArgs& a) {
  auto* c = app.add_subcommand("segment",
                               "Foreground segmentation of camera frames (BNN + spatial network), scored against ground "
                               "truth beside OpenCV's background subtractors");
  auto* ds = c->add_option("--dataset", a.dataset, "Dataset folder (hullgraph synth writes one)");
  auto* vid = c->add_option("--video", a.video, "A video file without calibration (e.g. OpenCV's vtest.avi)");
  auto* img = c->add_option("--images", a.images, "A folder of .png/.jpg frames without calibration");
  ds->excludes(vid)->excludes(img);
  vid->excludes(img);
  c->add_option("--camera", a.camera, "Only this camera of the dataset (default: all)")->check(CLI::Range(0, 99));
  c->add_option("--backend", a.backend, "cpu, vulkan or opencl");
  c->add_option("--frames", a.frames, "Only the first N frames")->check(CLI::Range(1u, 10000000u));
  c->add_option("--peers", a.peers, "Comma-separated peers run on the same frames: mog2,knn,cnt,gsoc or all; mog2-vtN is MOG2 with variance threshold N (default 16)");
  c->add_option("--out", a.out, "Write silhouettes (cam_XX/NNNNNN.png) and strip.png here")->required();
  c->add_option("--report", a.report, "Write a JSON report to FILE");
  c->add_option("--strip-frames", a.stripFrames, "Frames (rows) in strip.png")->check(CLI::Range(1, 32));
  c->add_option("--sigma", a.sigma, "Kernel width in 8-bit levels")->check(CLI::Range(2.0, 36.0));
  addBackgroundOptions(c, a.background);
  c->add_option("--spatial", a.spatial, "Spatial network iterations (0: binarize the BNN output)")->check(CLI::Range(0, 4));
  c->add_option("--training", a.training, "Start-up frames learned as background (default: 1.5 s)")->check(CLI::Range(0, 100000));
  c->add_option("--fps", a.fps, "Frame rate the learning rates are set for (default: the input's)")->check(CLI::Range(0.1, 10000.0));
  c->add_flag("--no-robot-hue", a.noRobotHue, "Do not use the robot's hue model inside its occlusion mask");
  c->add_flag("--no-silhouettes", a.noSilhouettes, "Write only strip.png, not every silhouette");
  return c;
}

namespace {


RgbImage greyImage(const std::vector<uint8_t>& v, uint32_t w, uint32_t h) {
  RgbImage img(w, h);
  for (size_t i = 0; i < size_t(w) * h; ++i) img.rgb[3 * i] = img.rgb[3 * i + 1] = img.rgb[3 * i + 2] = v[i];
  return img;
}

// One camera's segmentation, its peers and their scores.
struct CameraRun {
  std::string name;
  uint32_t width = 0, height = 0;
  std::unique_ptr<CameraNode> node;
  std::vector<std::unique_ptr<PeerSubtractor>> peers;
  std::vector<std::vector<uint8_t>> peerMasks;
  SegmentScore all, outside;
  std::vector<SegmentScore> peerAll, peerOutside;
  double nodeMs = 0, deviceMs = 0;
  std::vector<double> peerMs;
  uint32_t frames = 0, scored = 0;
  double minRecall = 1.0;  // the lowest per-frame recall over frames with a person in view
  int minRecallFrame = -1;
  json frameRecall = json::array();  // [frame, recall] where a person is in view
  std::deque<RgbImage> stripImages;
  std::vector<SheetTile> strip;
};

struct Context {
  const SegmentArgs& a;
  std::vector<std::string> peerNames;
  std::vector<uint32_t> stripAt;  // frames shown in strip.png
  uint32_t training = 0;
};

void processFrame(Context& cx, CameraRun& r, uint32_t f, const uint8_t* rgb, const uint8_t* mask,
                  const std::vector<uint8_t>* gt) {
  const uint32_t w = r.width, h = r.height;
  const size_t n = size_t(w) * h;
  auto t = Clock::now();
  r.node->step(rgb, mask);
  r.nodeMs += msSince(t);
  for (const auto& pt : r.node->graph().passTimings()) r.deviceMs += pt.gpuNs * 1e-6;
  for (size_t p = 0; p < r.peers.size(); ++p) {
    t = Clock::now();
    r.peers[p]->apply(rgb, w, h, r.peerMasks[p]);
    r.peerMs[p] += msSince(t);
  }
  ++r.frames;
  const std::vector<uint8_t>& sil = r.node->silhouette();
  if (gt && f >= cx.training) {
    SegmentScore s;
    s.add(sil.data(), gt->data(), nullptr, n);
    r.all.add(s);
    r.outside.add(sil.data(), gt->data(), mask, n);
    for (size_t p = 0; p < r.peers.size(); ++p) {
      r.peerAll[p].add(r.peerMasks[p].data(), gt->data(), nullptr, n);
      r.peerOutside[p].add(r.peerMasks[p].data(), gt->data(), mask, n);
    }
    ++r.scored;
    // A person "vanishes" when the silhouette loses them; only frames where one is clearly in
    // view count (0.2 % of the image).
    if (s.tp + s.fn > n / 500) {
      r.frameRecall.push_back({f, s.recall()});
      if (s.recall() < r.minRecall) {
        r.minRecall = s.recall();
        r.minRecallFrame = int(f);
      }
    }
  }
  if (!cx.a.noSilhouettes) {
    const fs::path dir = fs::path(cx.a.out) / r.name;
    char file[32];
    std::snprintf(file, sizeof file, "%06u.png", f);
    writePngGray((dir / file).string(), w, h, sil, 1);
  }
  if (std::find(cx.stripAt.begin(), cx.stripAt.end(), f) != cx.stripAt.end()) {
    RgbImage in(w, h);
    std::copy(rgb, rgb + 3 * n, in.rgb.begin());
    r.stripImages.push_back(std::move(in));
    r.stripImages.push_back(greyImage(r.node->probability(), w, h));
    r.stripImages.push_back(greyImage(sil, w, h));
    if (gt) r.stripImages.push_back(greyImage(*gt, w, h));
    for (const auto& m : r.peerMasks) r.stripImages.push_back(greyImage(m, w, h));
  }
}

std::vector<std::string> parsePeers(const std::string& s) {
  if (s.empty()) return {};
  if (s == "all") return peerNames();
  std::vector<std::string> out;
  size_t start = 0;
  while (start <= s.size()) {
    const size_t comma = s.find(',', start);
    const std::string name = s.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    makePeer(name);  // rejects an unknown name up front
    out.push_back(name);
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

std::vector<uint32_t> stripFrames(uint32_t first, uint32_t frames, uint32_t count) {
  std::vector<uint32_t> out;
  if (frames == 0) return out;
  first = std::min(first, frames - 1);
  count = std::min(count, frames - first);
  for (uint32_t i = 0; i < count; ++i) out.push_back(first + (frames - 1 - first) * (i + 1) / (count + 1));
  return out;
}

CameraRun makeRun(Context& cx, Device& dev, std::string name, uint32_t w, uint32_t h, const SegmentOptions& opt,
                  bool mask) {
  CameraRun r;
  r.name = std::move(name);
  r.width = w;
  r.height = h;
  CameraNodeOutputs outputs;
  outputs.probability = true;
  r.node = std::make_unique<CameraNode>(dev, w, h, opt, mask, outputs);
  for (const auto& p : cx.peerNames) r.peers.push_back(makePeer(p));
  r.peerMasks.resize(r.peers.size());
  r.peerAll.resize(r.peers.size());
  r.peerOutside.resize(r.peers.size());
  r.peerMs.resize(r.peers.size());
  if (!cx.a.noSilhouettes) {
    std::error_code ec;
    fs::create_directories(fs::path(cx.a.out) / r.name, ec);
    if (ec) throw InputError(cx.a.out + ": cannot create the output folder (" + ec.message() + ")");
  }
  return r;
}

// Frames of a video file or image folder, in order, as RGB.
class PlainSource {
 public:
  explicit PlainSource(const SegmentArgs& a) {
    if (!a.video.empty()) {
      if (!fs::is_regular_file(a.video)) throw InputError(a.video + ": no such video file");
      // FFmpeg decodes nearly anything (even text, as ANSI art), so the name must say video.
      std::string ext = fs::path(a.video).extension().string();
      std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
      static const char* kVideo[] = {".avi", ".mp4", ".mkv", ".mov", ".webm", ".mpg", ".mpeg", ".m4v", ".wmv", ".ogv"};
      if (std::none_of(std::begin(kVideo), std::end(kVideo), [&](const char* e) { return ext == e; }))
        throw InputError(a.video + ": not a video file name (.avi, .mp4, .mkv, .mov, .webm, .mpg, .m4v, .wmv, .ogv)");
      {
        const QuietStderr quiet;  // GStreamer's and OpenCV's lines about each backend it tried
        cap_.open(a.video);
      }
      if (!cap_.isOpened()) throw InputError(a.video + ": OpenCV cannot open this video");
      label_ = a.video;
    } else {
      if (!fs::is_directory(a.images)) throw InputError(a.images + ": no such folder");
      for (const auto& e : fs::directory_iterator(a.images)) {
        std::string ext = e.path().extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(), ::tolower);
        if (e.is_regular_file() && (ext == ".png" || ext == ".jpg" || ext == ".jpeg" || ext == ".bmp"))
          files_.push_back(e.path().string());
      }
      std::sort(files_.begin(), files_.end());
      if (files_.empty()) throw InputError(a.images + ": no .png/.jpg/.bmp frames in this folder");
      label_ = a.images;
    }
  }
  // The next frame; false at the end.
  bool next(cv::Mat& rgb) {
    cv::Mat bgr;
    if (cap_.isOpened()) {
      if (!cap_.read(bgr) || bgr.empty()) return false;
    } else {
      if (index_ >= files_.size()) return false;
      {
        const QuietStderr quiet;  // libpng's own "libpng error: ..." line
        bgr = cv::imread(files_[index_], cv::IMREAD_COLOR);
      }
      if (bgr.empty()) throw InputError(files_[index_] + ": cannot decode this image");
      ++index_;
    }
    if (!size_.empty() && bgr.size() != size_)
      throw InputError(label_ + ": frame " + std::to_string(count_) + " is " + std::to_string(bgr.cols) + "x" +
                       std::to_string(bgr.rows) + ", the first was " + std::to_string(size_.width) + "x" +
                       std::to_string(size_.height));
    size_ = bgr.size();
    cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
    ++count_;
    return true;
  }
  // The video's frame rate; image folders (and videos that do not say) are taken as 25 fps.
  double fps() {
    const double f = cap_.isOpened() ? cap_.get(cv::CAP_PROP_FPS) : 0.0;
    return f > 0 && f < 10000 ? f : 25.0;
  }
  uint32_t frameCountHint() const {
    if (cap_.isOpened()) return uint32_t(std::max(0.0, cap_.get(cv::CAP_PROP_FRAME_COUNT)));
    return uint32_t(files_.size());
  }

 private:
  cv::VideoCapture cap_;
  std::vector<std::string> files_;
  size_t index_ = 0;
  uint32_t count_ = 0;
  cv::Size size_;
  std::string label_;
};

void printScores(const char* title, const std::vector<CameraRun>& runs, const std::vector<std::string>& peers,
                 bool outside) {
  std::printf("%s\n  %-10s %9s %7s %7s %7s %10s\n", title, "method", "precision", "recall", "F", "PWC %", "ms/frame");
  SegmentScore total;
  double ms = 0;
  uint32_t frames = 0;
  for (const auto& r : runs) {
    total.add(outside ? r.outside : r.all);
    ms += r.nodeMs;
    frames += r.frames;
  }
  std::printf("  %-10s %9.4f %7.4f %7.4f %7.3f %10.2f\n", "hullgraph", total.precision(), total.recall(), total.fMeasure(),
              total.pwc(), frames ? ms / frames : 0.0);
  for (size_t p = 0; p < peers.size(); ++p) {
    SegmentScore s;
    double pms = 0;
    for (const auto& r : runs) {
      s.add(outside ? r.peerOutside[p] : r.peerAll[p]);
      pms += r.peerMs[p];
    }
    std::printf("  %-10s %9.4f %7.4f %7.4f %7.3f %10.2f\n", peers[p].c_str(), s.precision(), s.recall(), s.fMeasure(),
                s.pwc(), frames ? pms / frames : 0.0);
  }
}

}  // namespace

int runSegment(const SegmentArgs& a, const BackendOptions& backendOptions) {
  if (a.dataset.empty() && a.video.empty() && a.images.empty())
    throw InputError("segment needs --dataset, --video or --images");
  if (a.camera >= 0 && a.dataset.empty()) throw InputError("--camera needs --dataset");
  Context cx{a, parsePeers(a.peers), {}, 0};
  SegmentOptions opt;
  opt.sigma = a.sigma;
  opt.spatialIterations = a.spatial;
  a.background.apply(opt);
  double fps = 0;
  // Learning rates follow the input's frame rate (or --fps); --training overrides the start-up.
  auto configure = [&](double inputFps, double startupSeconds) {
    fps = a.fps > 0 ? a.fps : inputFps;
    opt.setFrameRate(fps);
    opt.trainingFrames = uint32_t(std::lround(startupSeconds * fps));
    if (a.training >= 0) opt.trainingFrames = uint32_t(a.training);
    cx.training = opt.trainingFrames;
  };
  auto dev = requireDevice(parseBackend(a.backend), backendOptions);
  const OutputFolder outputFolder(a.out);
  std::vector<CameraRun> runs;
  bool hasGt = false;
  std::string inputLabel;
  const auto wall = Clock::now();
  if (!a.dataset.empty()) {
    const DatasetScene d = openDatasetScene(a.dataset);
    const Dataset& ds = d.dataset;
    const Scene& scene = d.scene;
    if (a.camera >= int(ds.cameras.size()))
      throw InputError("--camera " + std::to_string(a.camera) + ": the dataset has " + std::to_string(ds.cameras.size()) +
                       " cameras");
    opt.robotHue = !a.noRobotHue;
    for (int k = 0; k < 3; ++k)
      opt.robotColour[k] = uint8_t(std::clamp(std::lround(scene.robot.color[k] * 255.0), 0L, 255L));
    std::vector<uint32_t> camIds;
    for (uint32_t c = 0; c < ds.cameras.size(); ++c)
      if (a.camera < 0 || int(c) == a.camera) camIds.push_back(c);
    std::vector<Camera> cams;
    for (uint32_t c : camIds) cams.push_back(ds.cameras[c].camera);
    // The robot's occlusion masks, rendered on the same device (conservative: never under-covers).
    OcclusionPipeline masks(*dev, cams, scene.robot, RasterOptions{}, nullptr, /*keepMasks=*/true, MaskSource::Raster,
                            /*pyramids=*/false);
    const uint32_t frames = a.frames ? std::min(a.frames, ds.frameCount) : ds.frameCount;
    // A synthetic dataset states its obstacle-free start-up; recorded ones get 1.5 s.
    configure(scene.fps, scene.startup);
    cx.stripAt = stripFrames(cx.training, frames, a.stripFrames);
    hasGt = ds.hasGroundTruth;
    for (uint32_t c : camIds) {
      const Camera& cam = ds.cameras[c].camera;
      char name[16];
      std::snprintf(name, sizeof name, "cam_%02u", c);
      runs.push_back(makeRun(cx, *dev, name, cam.width, cam.height, opt, true));
    }
    inputLabel = a.dataset;
    ProgressBar bar("segment " + a.backend, size_t(frames) * camIds.size());
    std::vector<uint8_t> gt;
    for (uint32_t f = 0; f < frames; ++f) {
      masks.run(ds.joints[f].q);
      for (size_t i = 0; i < camIds.size(); ++i) {
        const RgbImage img = readDatasetFrame(ds, camIds[i], f);
        if (hasGt) gt = readGtMask(ds, camIds[i], f, "person");
        processFrame(cx, runs[i], f, img.rgb.data(), masks.mask(i).data(), hasGt ? &gt : nullptr);
        bar.update(size_t(f) * camIds.size() + i + 1);
      }
    }
    bar.finish();
  } else {
    PlainSource src(a);
    inputLabel = a.video.empty() ? a.images : a.video;
    const uint32_t hint = a.frames ? std::min(a.frames, src.frameCountHint()) : src.frameCountHint();
    configure(src.fps(), 1.5);
    cx.stripAt = stripFrames(cx.training, std::max(1u, hint), a.stripFrames);
    ProgressBar bar("segment " + a.backend, hint);
    cv::Mat rgb;
    for (uint32_t f = 0; (!a.frames || f < a.frames) && src.next(rgb); ++f) {
      if (runs.empty()) runs.push_back(makeRun(cx, *dev, "video", uint32_t(rgb.cols), uint32_t(rgb.rows), opt, false));
      processFrame(cx, runs[0], f, rgb.ptr<uint8_t>(), nullptr, nullptr);
      bar.update(f + 1);
    }
    bar.finish();
    if (runs.empty()) throw InputError(inputLabel + ": no frames");
  }

  // strip.png: one row per strip frame of the first camera; columns input | probability |
  // silhouette | ground truth (if any) | each peer's mask.
  CameraRun& first = runs[0];
  for (const auto& img : first.stripImages) first.strip.push_back({&img, {}});
  const uint32_t columns = 3 + (hasGt ? 1 : 0) + uint32_t(cx.peerNames.size());
  if (!first.strip.empty()) writePng((fs::path(a.out) / "strip.png").string(), contactSheet(first.strip, 320, columns));

  const DeviceInfo info = dev->info();
  uint32_t totalFrames = 0;
  for (const auto& r : runs) totalFrames += r.frames;
  std::printf("segment: %s, %zu camera(s) x %u frames, %ux%u at %.1f fps, backend %s (%s); K=%u, %.0f bytes/pixel "
              "of model, %u start-up frames\n",
              inputLabel.c_str(), runs.size(), runs[0].frames, runs[0].width, runs[0].height, fps, a.backend.c_str(),
              info.deviceName.c_str(), opt.patterns, segmentModelBytesPerPixel(opt), opt.trainingFrames);
  json report = {{"input", inputLabel},
                 {"backend", a.backend},
                 {"device", deviceJson(info)},
                 {"options",
                  {{"patterns", opt.patterns},
                   {"sigma", opt.sigma},
                   {"spatial_iterations", opt.spatialIterations},
                   {"training_frames", opt.trainingFrames},
                   {"fps", fps},
                   {"beta_fast", opt.betaFast},
                   {"beta_slow", opt.betaSlow},
                   {"robot_hue", opt.robotHue},
                   {"gain_tile", opt.gainTile},
                   {"gain_compensation", opt.gainCompensation},
                   {"light_events", opt.lightEvents},
                   {"blend_weight", opt.blendWeight},
                   {"weight_gate_own", opt.weightGateOwn}}},
                 {"model_bytes_per_pixel", segmentModelBytesPerPixel(opt)},
                 {"wall_s", msSince(wall) / 1000},
                 {"peers", cx.peerNames}};
  json cams = json::array();
  for (const auto& r : runs) {
    json c = {{"camera", r.name},
              {"frames", r.frames},
              {"node_ms_per_frame", r.frames ? r.nodeMs / r.frames : 0.0},
              {"device_ms_per_frame", r.frames ? r.deviceMs / r.frames : 0.0}};
    if (hasGt) {
      c["scored_frames"] = r.scored;
      c["hullgraph"] = r.all.toJson();
      c["hullgraph_outside_robot"] = r.outside.toJson();
      c["min_frame_recall"] = r.minRecall;
      c["min_frame_recall_at"] = r.minRecallFrame;
      c["frame_recall"] = r.frameRecall;
      for (size_t p = 0; p < cx.peerNames.size(); ++p) {
        c[cx.peerNames[p]] = r.peerAll[p].toJson();
        c[cx.peerNames[p] + "_outside_robot"] = r.peerOutside[p].toJson();
      }
    }
    for (size_t p = 0; p < cx.peerNames.size(); ++p) c[cx.peerNames[p] + "_ms_per_frame"] = r.frames ? r.peerMs[p] / r.frames : 0.0;
    cams.push_back(c);
  }
  report["cameras"] = cams;
  if (hasGt) {
    SegmentScore all, outside;
    double minRecall = 1;
    for (const auto& r : runs) {
      all.add(r.all);
      outside.add(r.outside);
      minRecall = std::min(minRecall, r.minRecall);
    }
    json overall = {{"hullgraph", all.toJson()}, {"hullgraph_outside_robot", outside.toJson()}, {"min_frame_recall", minRecall}};
    for (size_t p = 0; p < cx.peerNames.size(); ++p) {
      SegmentScore s, so;
      for (const auto& r : runs) {
        s.add(r.peerAll[p]);
        so.add(r.peerOutside[p]);
      }
      overall[cx.peerNames[p]] = s.toJson();
      overall[cx.peerNames[p] + "_outside_robot"] = so.toJson();
    }
    report["overall"] = overall;
    printScores("all pixels, frames after start-up:", runs, cx.peerNames, false);
    printScores("outside the robot's occlusion mask:", runs, cx.peerNames, true);
    std::printf("lowest per-frame recall with a person in view: %.4f\n", minRecall);
  } else {
    double ms = 0;
    for (const auto& r : runs) ms += r.nodeMs;
    std::printf("no ground truth; %.2f ms per frame (hullgraph)", totalFrames ? ms / totalFrames : 0.0);
    for (size_t p = 0; p < cx.peerNames.size(); ++p)
      std::printf(", %.2f ms (%s)", runs[0].frames ? runs[0].peerMs[p] / runs[0].frames : 0.0, cx.peerNames[p].c_str());
    std::printf("\n");
  }
  std::printf("wrote %s (strip.png: rows = frames; columns = input, probability, silhouette%s%s)\n", a.out.c_str(),
              hasGt ? ", ground truth" : "", cx.peerNames.empty() ? "" : ", peers in --peers order");
  writeReport(a.report, report);
  return 0;
}

}  // namespace hg
