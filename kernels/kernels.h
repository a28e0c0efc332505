#pragma once
// Registration of every kernel family into the global registry.
#include <span>
#include <string_view>

#include "engine/kernel_registry.h"

// The SPIR-V of a kernel where glslang was available at build time, else none (the Vulkan
// backend then reports the kernel unavailable).
#if HG_HAVE_SPIRV
#define HG_SPV(x) std::span<const uint32_t>(x)
#else
#define HG_SPV(x) std::span<const uint32_t>()
#endif

namespace hg {

// A 1D kernel's registration, for addKernel.
struct KernelSpec {
  const char* name = "";
  uint32_t buffers = 0, paramBytes = 0, localX = 1;
  CpuKernelFn reference = nullptr, fast = nullptr;
  std::span<const uint32_t> spirv;
  std::string_view openclSource;
  const char* openclEntry = "";
  uint32_t cpuParallelFrom = 0;  // KernelDesc::cpuParallelFrom
};
void addKernel(KernelRegistry& registry, const KernelSpec& spec);

// A family registers itself: HG_KERNEL_FAMILY(octree, registerOctreeKernels) in its _ref.cpp
// puts the function on a list at static initialisation, and KernelRegistry::global() runs every
// function on it (in the families' name order). Adding a family edits no list elsewhere.
using KernelFamilyFn = void (*)(KernelRegistry&);
bool addKernelFamily(const char* family, KernelFamilyFn fn);
#define HG_KERNEL_FAMILY(family, fn) \
  [[maybe_unused]] static const bool hg_kernel_family_registered_##family = ::hg::addKernelFamily(#family, fn)

}  // namespace hg
