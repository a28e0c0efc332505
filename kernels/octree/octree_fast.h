#pragma once
// The CPU backend's faster octree.check (AVX2 projection), or nullptr where the CPU lacks AVX2.
#include "engine/kernel_registry.h"

namespace hg {
CpuKernelFn octreeCheckFast();
}  // namespace hg
