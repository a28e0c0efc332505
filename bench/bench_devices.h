#pragma once
// Devices shared by the benchmarks, created once per backend (no validation layers: timing).
#include <benchmark/benchmark.h>

#include "backends/backends.h"

namespace hg::bench {

// The backend's device, or nullptr after marking the benchmark skipped with the reason.
Device* deviceOrSkip(BackendKind kind, benchmark::State& state);

}  // namespace hg::bench
