#include "bench/bench_devices.h"

#include <optional>
#include <memory>
#include <string>

namespace hg::bench {

Device* deviceOrSkip(BackendKind kind, benchmark::State& state) {
  static std::unique_ptr<Device> dev;
  static std::optional<BackendKind> current;
  static std::string why;
  if (current != kind) {
    dev.reset();
    why.clear();
    current = kind;
    try {
      dev = createDevice(kind);
    } catch (const std::exception& e) {
      why = e.what();
    }
  }
  if (!dev) state.SkipWithError(("backend unavailable: " + why).c_str());
  return dev.get();
}

}  // namespace hg::bench

// Benchmarks grouped by backend, so each backend's device is created once and alone.
int main(int argc, char** argv) {
  for (hg::BackendKind k : hg::kAllBackends) {
    hg::registerQuadtreeBenchmarks(k);
    hg::registerDispatchBenchmarks(k);
  }
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
