#pragma once
// Registration of every kernel family into the global registry.
#include "engine/kernel_registry.h"

namespace hg {
void registerUtilKernels(KernelRegistry& registry);
void registerQuadtreeKernels(KernelRegistry& registry);
void registerRasterKernels(KernelRegistry& registry);
void registerSegmentKernels(KernelRegistry& registry);
void registerOctreeKernels(KernelRegistry& registry);
}  // namespace hg
