#pragma once
// Devices shared by the benchmarks, created once per backend (no validation layers: timing).
#include <benchmark/benchmark.h>

#include "backends/backends.h"

namespace hg::bench {

// The backend's device, or nullptr after marking the benchmark skipped with the reason. Only
// one backend's device is alive at a time: lavapipe's and PoCL's worker threads would
// otherwise compete with whichever backend is being measured.
Device* deviceOrSkip(BackendKind kind, benchmark::State& state);

}  // namespace hg::bench

namespace hg {
void registerQuadtreeBenchmarks(BackendKind kind);
void registerDispatchBenchmarks(BackendKind kind);
}  // namespace hg
