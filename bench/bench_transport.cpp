// The camera-to-server transport (issue 19) at the rig's real size: eight 1920x1080 cameras of
// the default cell while the worker reaches over the table (frames 79..), ground-truth
// silhouettes grown by a pixel. What a camera node spends encoding its message (each codec),
// what the server spends decoding it and making its change flags, and a whole pull of eight
// nodes over loopback TCP (the nodes are endpoints in this process, serving precomputed
// messages: the transport alone), beside a memory copy of the same bytes.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <memory>
#include <thread>
#include <vector>

#include "host/common/mask_ops.h"
#include "host/net/camera_endpoint.h"
#include "host/net/camera_puller.h"
#include "host/net/camera_wire.h"
#include "host/synth/renderer.h"
#include "host/synth/scene.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

constexpr int kFrames = 4;

struct TransportRig {
  Scene scene = defaultScene();
  std::vector<CameraMessage> messages[kFrames];  // [frame][camera]
  TransportRig() {
    WorkcellRenderer r(scene);
    std::vector<QuadtreePyramid> last(scene.cameras.size());
    for (int f = 0; f < kFrames; ++f) {
      r.setFrame(79 + uint32_t(f));
      for (uint32_t c = 0; c < scene.cameras.size(); ++c) {
        const CameraImage img = r.render(c);
        const std::vector<uint8_t> sil = growMask(img.person, img.rgb.width, img.rgb.height);
        const QuadtreeLayout layout(img.rgb.width, img.rgb.height);
        CameraMessage m;
        m.camera = uint16_t(c);
        m.calibration = calibrationId(scene.cameras[c]);
        m.sequence = uint64_t(f);
        m.captureTime = scene.time(79 + uint32_t(f));
        m.q = scene.jointsAt(79 + uint32_t(f));
        m.silhouette = QuadtreePyramid(layout, quadtreeReference(layout, sil.data(), f ? last[c].words().data() : nullptr));
        last[c] = m.silhouette;
        messages[f].push_back(std::move(m));
      }
    }
  }
};

const TransportRig& rig() {
  static const TransportRig r;
  return r;
}

const WireCodec kCodecs[] = {WireCodec::None, WireCodec::Zstd, WireCodec::Lz4};

// One camera node's work per frame: clear the change flags, the compact encoding, the codec.
void BM_Encode(benchmark::State& state) {
  const TransportRig& r = rig();
  const WireCodec codec = kCodecs[state.range(0)];
  size_t bytes = 0, n = 0, i = 0;
  for (auto _ : state) {
    const CameraMessage& m = r.messages[(i / 8) % kFrames][i % 8];
    const std::vector<uint8_t> out = encodeCameraMessage(m, codec);
    benchmark::DoNotOptimize(out.data());
    bytes += out.size();
    ++n;
    ++i;
  }
  state.counters["bytes_per_camera"] = double(bytes) / double(n);
  state.SetLabel(wireCodecName(codec));
}
BENCHMARK(BM_Encode)->Name("transport/encode_camera/1920x1080")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// The server's work per camera and frame: decode, decompress, rebase the change flags.
void BM_Decode(benchmark::State& state) {
  const TransportRig& r = rig();
  const WireCodec codec = kCodecs[state.range(0)];
  std::vector<std::vector<uint8_t>> wire[kFrames];
  for (int f = 0; f < kFrames; ++f)
    for (const CameraMessage& m : r.messages[f]) wire[f].push_back(encodeCameraMessage(m, codec));
  std::vector<QuadtreePyramid> last(8);
  size_t i = 0;
  for (auto _ : state) {
    const size_t f = (i / 8) % kFrames, c = i % 8;
    CameraMessage m = decodeCameraMessage(wire[f][c]);
    m.silhouette.rebaseChanges(last[c].words().empty() ? nullptr : &last[c]);
    last[c] = std::move(m.silhouette);
    ++i;
  }
  state.SetLabel(wireCodecName(codec));
}
BENCHMARK(BM_Decode)->Name("transport/decode_camera/1920x1080")->DenseRange(0, 2)->Unit(benchmark::kMicrosecond);

// A whole pull: eight nodes on loopback TCP, every camera asked at once, each answer decoded and
// checked. Percentiles over the iterations.
void BM_Pull(benchmark::State& state) {
  const TransportRig& r = rig();
  const WireCodec codec = kCodecs[state.range(0)];
  std::vector<std::unique_ptr<CameraEndpoint>> nodes;
  std::vector<std::string> endpoints;
  std::vector<uint64_t> ids;
  std::vector<std::pair<uint32_t, uint32_t>> sizes;
  for (size_t c = 0; c < r.scene.cameras.size(); ++c) {
    nodes.push_back(std::make_unique<CameraEndpoint>("tcp://127.0.0.1:*"));
    endpoints.push_back(nodes.back()->endpoint());
    ids.push_back(calibrationId(r.scene.cameras[c]));
    sizes.push_back({r.scene.cameras[c].width, r.scene.cameras[c].height});
  }
  std::vector<std::shared_ptr<const std::vector<uint8_t>>> wire[kFrames];
  for (int f = 0; f < kFrames; ++f)
    for (const CameraMessage& m : r.messages[f])
      wire[f].push_back(std::make_shared<const std::vector<uint8_t>>(encodeCameraMessage(m, codec)));
  CameraPuller puller(endpoints, ids, sizes);
  std::vector<PullRequest> latest(nodes.size());
  for (size_t c = 0; c < nodes.size(); ++c) nodes[c]->publish(0, wire[0][c]);
  puller.pull(latest, std::chrono::seconds(5), std::chrono::seconds(5));  // connections made
  std::vector<double> ms, unpack;
  std::vector<CameraMessage> messages;
  uint64_t seq = 1, bytes = 0, failed = 0;
  for (auto _ : state) {
    state.PauseTiming();
    for (size_t c = 0; c < nodes.size(); ++c) nodes[c]->publish(seq, wire[seq % kFrames][c]);
    ++seq;
    state.ResumeTiming();
    const auto t = std::chrono::steady_clock::now();
    std::vector<CameraPull> got = puller.pull(latest, std::chrono::milliseconds(100));
    const auto u = std::chrono::steady_clock::now();
    ms.push_back(std::chrono::duration<double, std::milli>(u - t).count());
    if (state.range(1)) puller.decode(got, messages, std::thread::hardware_concurrency());
    unpack.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - u).count());
    for (const CameraPull& p : got) {
      bytes += p.bytes.size();
      failed += p.outcome != PullOutcome::Frame;
    }
  }
  std::sort(ms.begin(), ms.end());
  auto rank = [&](double q) { return ms[std::min(ms.size() - 1, size_t(q * double(ms.size())))]; };
  state.counters["p50_ms"] = rank(0.5);
  state.counters["p99_ms"] = rank(0.99);
  std::sort(unpack.begin(), unpack.end());
  state.counters["decode_p50_ms"] = unpack[unpack.size() / 2];
  state.counters["bytes_per_pull"] = double(bytes) / double(ms.size());
  state.counters["failed_cameras"] = double(failed);
  state.SetLabel(wireCodecName(codec));
}
// Args: codec; 1: the pulled messages decoded too (on every core), as the server does.
BENCHMARK(BM_Pull)->Name("transport/pull_8_cameras/1920x1080/codec_decode")->ArgsProduct({{0, 1, 2}, {0, 1}})->Unit(benchmark::kMicrosecond)->UseRealTime();

// The baseline: copying the eight cameras' pyramids (their whole words) once.
void BM_PullCopyBaseline(benchmark::State& state) {
  const TransportRig& r = rig();
  std::vector<std::vector<uint32_t>> dst(8);
  size_t bytes = 0;
  for (auto _ : state) {
    bytes = 0;
    for (size_t c = 0; c < 8; ++c) {
      const std::vector<uint32_t>& w = r.messages[0][c].silhouette.words();
      dst[c].resize(w.size());
      std::memcpy(dst[c].data(), w.data(), w.size() * 4);
      bytes += w.size() * 4;
    }
    benchmark::DoNotOptimize(dst[7].data());
  }
  state.counters["bytes"] = double(bytes);
}
BENCHMARK(BM_PullCopyBaseline)->Name("transport/copy_8_pyramids_baseline/1920x1080")->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace hg
