#pragma once
// Devices shared by the benchmarks, created once per backend (no validation layers: timing).
#include <benchmark/benchmark.h>

#include <cstddef>
#include <cstdint>

#include "backends/backends.h"

namespace hg::bench {

// The backend's device, or nullptr after marking the benchmark skipped with the reason. Only
// one backend's device is alive at a time: lavapipe's and PoCL's worker threads would
// otherwise compete with whichever backend is being measured.
// `cpuThreads` > 0 asks for a CPU device with that many threads (a separate device).
Device* deviceOrSkip(BackendKind kind, benchmark::State& state, unsigned cpuThreads = 0);

// The memory-copy baseline every figure is read against: memcpy of `bytes` from src per
// iteration (src null: a buffer of that size is made).
void copyBaseline(benchmark::State& state, const uint8_t* src, size_t bytes);

}  // namespace hg::bench

namespace hg {
void registerQuadtreeBenchmarks(BackendKind kind, unsigned cpuThreads = 0);
void registerDispatchBenchmarks(BackendKind kind);
void registerRasterBenchmarks(BackendKind kind);
void registerDistanceBenchmarks(BackendKind kind);
void registerSegmentBenchmarks(BackendKind kind, unsigned cpuThreads = 0);
}  // namespace hg
