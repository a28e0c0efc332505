#!/usr/bin/env bash
# The whole test suite: the release build with every backend required (lavapipe and PoCL here),
# then the unit tests again under AddressSanitizer + UndefinedBehaviorSanitizer on the CPU
# backend (the GPU drivers themselves are not built for sanitizers).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/build.sh build
export HULLGRAPH_REQUIRE_BACKENDS=${HULLGRAPH_REQUIRE_BACKENDS:-cpu,vulkan,opencl}
(cd build && ctest --output-on-failure --timeout 600 -j "$(nproc)")

./scripts/build.sh build-asan -DHG_SANITIZE=ON -DHG_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
(cd build-asan && ctest --output-on-failure --timeout 600 -j "$(nproc)" -L unit \
  -E "vulkan|opencl|Vulkan|OpenCL|cli\.devices")

# A short run of every fuzz target (issue 14), from the seed corpus and past findings.
./scripts/fuzz.sh "${HULLGRAPH_FUZZ_SECONDS:-6}"
