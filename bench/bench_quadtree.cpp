// Quadtree construction at 1920x1080 on every backend, against a memory-copy baseline over the
// same mask bytes.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstring>
#include <vector>

#include "bench/bench_devices.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {

constexpr uint32_t kW = 1920, kH = 1080;

// Two frames of moving ellipses, alternated so every frame has changes to flag.
std::vector<std::vector<uint8_t>> masks() {
  std::vector<std::vector<uint8_t>> out(2, std::vector<uint8_t>(size_t(kW) * kH, 0));
  for (int f = 0; f < 2; ++f)
    for (uint32_t y = 0; y < kH; ++y)
      for (uint32_t x = 0; x < kW; ++x) {
        const double dx = (x - 900.0 - 40 * f) / 120.0, dy = (y - 560.0) / 380.0;
        if (dx * dx + dy * dy < 1 || ((x / 200 + y / 150 + f) % 7 == 0)) out[f][size_t(y) * kW + x] = 255;
      }
  return out;
}

void BM_MemcpyMask(benchmark::State& state) {
  const auto m = masks();
  bench::copyBaseline(state, m[0].data(), m[0].size());
}
BENCHMARK(BM_MemcpyMask)->Name("memcpy_mask/1920x1080");  // registered first: runs first

// Device time of the build passes only (base + every level), from the per-pass timestamps.
void BM_QuadtreeBuild(benchmark::State& state, BackendKind kind, unsigned threads) {
  Device* dev = bench::deviceOrSkip(kind, state, threads);
  if (!dev) return;
  QuadtreeBuilder b(*dev, kW, kH, /*download=*/false);
  const auto m = masks();
  b.build(m[0].data());  // pipelines and caches warm
  size_t i = 0;
  for (auto _ : state) {
    b.build(m[++i % 2].data());
    double ns = 0;
    for (const auto& t : b.graph().passTimings())
      if (t.name.rfind("quadtree.", 0) == 0) ns += t.gpuNs;
    state.SetIterationTime(ns * 1e-9);
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(kW) * kH);
}

// Wall time of a whole frame as a camera node runs it: upload, build, download.
void BM_QuadtreeFrame(benchmark::State& state, BackendKind kind, unsigned threads) {
  Device* dev = bench::deviceOrSkip(kind, state, threads);
  if (!dev) return;
  QuadtreeBuilder b(*dev, kW, kH, /*download=*/true);
  const auto m = masks();
  b.build(m[0].data());
  size_t i = 0;
  for (auto _ : state) benchmark::DoNotOptimize(b.build(m[++i % 2].data()).words().data());
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(kW) * kH);
}

}  // namespace

void registerQuadtreeBenchmarks(BackendKind k, unsigned threads) {
  std::string n(backendName(k));
  if (threads) {
    n += '-';
    n += std::to_string(threads);
    n += "thread";
  }
  benchmark::RegisterBenchmark(("quadtree_build/" + n + "/1920x1080").c_str(), BM_QuadtreeBuild, k,
                               threads)
      ->UseManualTime()
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(("quadtree_frame/" + n + "/1920x1080").c_str(), BM_QuadtreeFrame, k,
                               threads)
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace hg
