// Segmentation of full-HD workcell frames, hullgraph's camera node on every backend beside the
// background subtractors a user would pick instead (OpenCV's MOG2 and KNN with one and two
// threads, opencv_contrib's CNT and GSOC), on the same frames in the same run, and a memory copy
// of the bytes the camera node must touch per frame (model, frame) as the floor.
#include <benchmark/benchmark.h>

#include <opencv2/bgsegm.hpp>
#include <opencv2/core.hpp>
#include <opencv2/video/background_segm.hpp>

#include <cstdio>
#include <string>
#include <vector>

#include "bench/bench_devices.h"
#include "host/segment/camera_node.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"

namespace hg {
namespace {

constexpr uint32_t kW = 1920, kH = 1080;

struct Frames {
  std::vector<cv::Mat> bgr;  // what OpenCV's subtractors take
  std::vector<std::vector<uint8_t>> rgb, robot;
};

// Consecutive full-HD frames of one camera while the worker walks in and the arm moves.
const Frames& frames() {
  static const Frames f = [] {
    Scene scene = defaultScene();
    WorkcellRenderer r(scene);
    Frames out;
    for (uint32_t frame = 40; frame < 48; ++frame) {
      r.setFrame(frame);
      const CameraImage img = r.render(0);
      cv::Mat rgb(int(img.rgb.height), int(img.rgb.width), CV_8UC3, const_cast<uint8_t*>(img.rgb.rgb.data()));
      cv::Mat bgr;
      cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
      out.bgr.push_back(bgr);
      out.rgb.push_back(img.rgb.rgb);
      out.robot.push_back(img.robot);
    }
    return out;
  }();
  return f;
}

template <class Make>
void runSubtractor(benchmark::State& state, Make make) {
  const auto& f = frames().bgr;
  const int threadsBefore = cv::getNumThreads();
  cv::setNumThreads(int(state.range(0)));
  cv::Ptr<cv::BackgroundSubtractor> s = make();
  cv::Mat fg;
  for (const auto& m : f) s->apply(m, fg);  // past the start-up frames
  size_t i = 0;
  for (auto _ : state) {
    s->apply(f[i++ % f.size()], fg);
    benchmark::DoNotOptimize(fg.data);
  }
  cv::setNumThreads(threadsBefore);
  state.SetItemsProcessed(int64_t(state.iterations()));
}

void BM_Mog2(benchmark::State& state) {
  runSubtractor(state, [] { return cv::createBackgroundSubtractorMOG2(); });
}
void BM_Knn(benchmark::State& state) {
  runSubtractor(state, [] { return cv::createBackgroundSubtractorKNN(); });
}
void BM_Cnt(benchmark::State& state) {
  runSubtractor(state, [] { return cv::bgsegm::createBackgroundSubtractorCNT(); });
}
void BM_Gsoc(benchmark::State& state) {
  runSubtractor(state, [] { return cv::bgsegm::createBackgroundSubtractorGSOC(); });
}

BENCHMARK(BM_Mog2)->Name("peer_mog2/1920x1080/threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Knn)->Name("peer_knn/1920x1080/threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Cnt)->Name("peer_cnt/1920x1080/threads")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_Gsoc)->Name("peer_gsoc/1920x1080/threads")->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_MemcpySegment(benchmark::State& state) {
  // The model (15 bytes per pixel) and the frame (3): what a pass over the camera's state moves.
  bench::copyBaseline(state, nullptr, size_t(kW) * kH * 18);
}
BENCHMARK(BM_MemcpySegment)->Name("memcpy_segment/1920x1080")->Unit(benchmark::kMillisecond);

// The whole camera node per frame: upload of the frame and robot mask, BNN, two spatial
// iterations, binarization, the silhouette's quadtree, download of the pyramid; with `abstain`
// also the abstention mask and its pyramid (what reconstruct's camera nodes send by default);
// with `textures` also the moving-texture options (four patterns, blends, the own-output gate).
void BM_CameraNode(benchmark::State& state, BackendKind kind, unsigned threads, bool abstain, bool textures) {
  Device* dev = bench::deviceOrSkip(kind, state, threads);
  if (!dev) return;
  const Frames& f = frames();
  SegmentOptions opt;
  opt.robotHue = true;
  opt.setFrameRate(8);
  if (textures) opt.patterns = 4, opt.blendWeight = 1.0 / 8, opt.weightGateOwn = true;
  CameraNodeOutputs out;
  out.silhouette = false;
  out.abstention = abstain;
  CameraNode node(*dev, kW, kH, opt, true, out);
  for (uint32_t i = 0; i < opt.trainingFrames + 4; ++i) node.step(f.rgb[i % 8].data(), f.robot[i % 8].data());
  size_t i = 0;
  double deviceMs = 0, bnnMs = 0, spatialMs = 0, abstainMs = 0;
  for (auto _ : state) {
    node.step(f.rgb[i % 8].data(), f.robot[i % 8].data());
    ++i;
    for (const auto& t : node.graph().passTimings()) {
      deviceMs += t.gpuNs * 1e-6;
      if (t.name == "segment.bnn") bnnMs += t.gpuNs * 1e-6;
      if (t.name.rfind("segment.spatial", 0) == 0) spatialMs += t.gpuNs * 1e-6;
      if (t.name == "segment.abstain" || t.name.rfind("abstention.", 0) == 0) abstainMs += t.gpuNs * 1e-6;
    }
  }
  const double n = double(std::max<size_t>(i, 1));
  state.counters["device_ms"] = deviceMs / n;
  state.counters["bnn_ms"] = bnnMs / n;
  state.counters["spatial_ms"] = spatialMs / n;
  if (abstain) state.counters["abstain_ms"] = abstainMs / n;
  state.counters["fps"] = benchmark::Counter(double(i), benchmark::Counter::kIsRate);
  state.SetItemsProcessed(int64_t(state.iterations()));
}

}  // namespace

void registerSegmentBenchmarks(BackendKind k, unsigned cpuThreads) {
  for (int variant = 0; variant < 3; ++variant) {
    const bool abstain = variant > 0, textures = variant == 2;
    char name[96];
    std::snprintf(name, sizeof name, "segment_camera_node%s/%s%s/1920x1080",
                  textures ? "_textures" : abstain ? "_abstain" : "", std::string(backendName(k)).c_str(),
                  cpuThreads == 1 ? "-1thread" : "");
    benchmark::RegisterBenchmark(name, BM_CameraNode, k, cpuThreads, abstain, textures)
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

}  // namespace hg
