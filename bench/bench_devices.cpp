#include "bench/bench_devices.h"

#include <cstring>
#include <vector>

#include <optional>
#include <memory>
#include <string>

namespace hg::bench {

Device* deviceOrSkip(BackendKind kind, benchmark::State& state, unsigned cpuThreads) {
  static std::unique_ptr<Device> dev;
  static std::optional<std::pair<BackendKind, unsigned>> current;
  static std::string why;
  if (current != std::make_pair(kind, cpuThreads)) {
    dev.reset();
    why.clear();
    current = {kind, cpuThreads};
    try {
      BackendOptions opt;
      opt.cpuThreads = cpuThreads;
      dev = createDevice(kind, opt);
    } catch (const std::exception& e) {
      why = e.what();
    }
  }
  if (!dev) state.SkipWithError(("backend unavailable: " + why).c_str());
  return dev.get();
}

void copyBaseline(benchmark::State& state, const uint8_t* src, size_t bytes) {
  std::vector<uint8_t> own, dst(bytes);
  if (!src) {
    own.assign(bytes, 1);
    src = own.data();
  }
  for (auto _ : state) {
    std::memcpy(dst.data(), src, bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetBytesProcessed(int64_t(state.iterations()) * int64_t(bytes));
}

}  // namespace hg::bench

// Benchmarks grouped by backend, so each backend's device is created once and alone.
int main(int argc, char** argv) {
  for (hg::BackendKind k : hg::kAllBackends) {
    hg::registerQuadtreeBenchmarks(k);
    hg::registerDispatchBenchmarks(k);
    hg::registerRasterBenchmarks(k);
    hg::registerDistanceBenchmarks(k);
    hg::registerSegmentBenchmarks(k);
    if (k == hg::BackendKind::Cpu) {
      hg::registerQuadtreeBenchmarks(k, 1);
      hg::registerSegmentBenchmarks(k, 1);
    }
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
