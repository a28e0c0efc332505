#pragma once
// The kernel registry: every kernel, by name, with everything each backend needs to run it.
// A kernel family registers its kernels once (see kernels/kernels.h); backends look them up
// by name and build their pipelines from the fields that concern them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace hg {

// A buffer as a CPU kernel sees it.
struct CpuBufferView {
  void* data = nullptr;
  size_t size = 0;
  template <class T>
  T* as() const {
    return static_cast<T*>(data);
  }
};

// One call of a CPU kernel covers the flattened workgroup range [groupBegin, groupEnd) of a
// dispatch of `groups` workgroups; the CPU backend splits a dispatch into such ranges, one per
// thread. Workgroup g is (g % groups[0], g / groups[0] % groups[1], g / (groups[0]*groups[1])).
struct CpuKernelArgs {
  std::array<uint32_t, 3> groups{1, 1, 1};
  std::array<uint32_t, 3> localSize{1, 1, 1};
  uint32_t groupBegin = 0;
  uint32_t groupEnd = 0;
  std::span<const CpuBufferView> buffers;
  const void* params = nullptr;

  template <class P>
  const P& param() const {
    return *static_cast<const P*>(params);
  }
  std::array<uint32_t, 3> groupId(uint32_t flat) const {
    return {flat % groups[0], flat / groups[0] % groups[1], flat / (groups[0] * groups[1])};
  }
};

using CpuKernelFn = void (*)(const CpuKernelArgs&);

struct KernelDesc {
  std::string name;                   // "<family>.<kernel>", e.g. "quadtree.base"
  uint32_t bufferCount = 0;           // storage buffers at bindings 0..bufferCount-1
  uint32_t paramBytes = 0;            // size of the parameter block (push constants); <= 128
  std::array<uint32_t, 3> localSize{1, 1, 1};
  // The reference: plain code that is the specification of the kernel.
  CpuKernelFn cpuReference = nullptr;
  // Optional faster CPU path with identical results, used by the CPU backend when present;
  // the conformance suite checks it against cpuReference like any other backend.
  CpuKernelFn cpuFast = nullptr;
  std::span<const uint32_t> spirv;    // SPIR-V compiled at build time from the family's .comp
  std::string_view openclSource;      // the family's .cl with its includes resolved
  std::string openclEntry;            // kernel function name inside openclSource
  // Invocations from which the CPU backend spreads a dispatch over its threads (0: its default,
  // sized for kernels of a few operations an invocation): a kernel whose invocations cost
  // microseconds pays for fanning out already at a few workgroups.
  uint32_t cpuParallelFrom = 0;
};

class KernelRegistry {
 public:
  // The process-wide registry holding every kernel of hullgraph (filled on first use).
  static const KernelRegistry& global();

  void add(KernelDesc desc);  // throws std::logic_error on a duplicate name
  const KernelDesc* find(std::string_view name) const;
  const KernelDesc& get(std::string_view name) const;  // throws std::out_of_range naming it
  std::vector<std::string> names() const;
  std::vector<std::string> families() const;  // distinct "<family>" prefixes

 private:
  std::map<std::string, KernelDesc, std::less<>> kernels_;
};

// Runs a kernel's CPU reference over a whole grid of `groups` workgroups on one thread: the
// specification on host memory, for the families' host-side reference runs and the conformance
// suite.
void runReference(const KernelDesc& k, std::array<uint32_t, 3> groups, std::span<const CpuBufferView> buffers,
                  const void* params);

// Workgroups needed to cover `n` items with groups of `local`.
constexpr uint32_t groupsFor(uint32_t n, uint32_t local) { return (n + local - 1) / local; }

}  // namespace hg
