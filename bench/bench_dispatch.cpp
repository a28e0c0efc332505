// Dispatch overhead per backend: one empty kernel per submission (round trip), and many empty
// kernels in one submission (recording + launch cost per dispatch).
#include <benchmark/benchmark.h>

#include "bench/bench_devices.h"

namespace hg {
namespace {

void BM_EmptyRoundTrip(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  const Kernel& k = dev->kernel("util.empty");
  for (auto _ : state) {
    auto cl = dev->createCommandList();
    cl->dispatch(k, {1, 1, 1}, {}, nullptr, 0);
    dev->submitAndWait(*cl);
  }
}

void BM_EmptyBatched(benchmark::State& state, BackendKind kind) {
  Device* dev = bench::deviceOrSkip(kind, state);
  if (!dev) return;
  const Kernel& k = dev->kernel("util.empty");
  const int n = 256;
  for (auto _ : state) {
    auto cl = dev->createCommandList();
    for (int i = 0; i < n; ++i) cl->dispatch(k, {1, 1, 1}, {}, nullptr, 0);
    dev->submitAndWait(*cl);
  }
  state.SetItemsProcessed(int64_t(state.iterations()) * n);
}

}  // namespace

void registerDispatchBenchmarks(BackendKind k) {
  const std::string n(backendName(k));
  benchmark::RegisterBenchmark(("empty_dispatch_roundtrip/" + n).c_str(), BM_EmptyRoundTrip, k)
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark(("empty_dispatch_batched256/" + n).c_str(), BM_EmptyBatched, k)
      ->UseRealTime()
      ->Unit(benchmark::kMicrosecond);
}

}  // namespace hg
