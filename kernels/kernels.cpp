// The global registry lives here rather than in engine/ so that the engine does not depend on
// the kernel families, while every program that links the kernels sees all of them.
#include "kernels/kernels.h"

#include "engine/named_registry.h"

namespace hg {

void addKernel(KernelRegistry& registry, const KernelSpec& spec) {
  KernelDesc d;
  d.name = spec.name;
  d.bufferCount = spec.buffers;
  d.paramBytes = spec.paramBytes;
  d.localSize = {spec.localX, 1, 1};
  d.cpuReference = spec.reference;
  d.cpuFast = spec.fast;
  d.spirv = spec.spirv;
  d.openclSource = spec.openclSource;
  d.openclEntry = spec.openclEntry;
  d.cpuParallelFrom = spec.cpuParallelFrom;
  registry.add(std::move(d));
}

namespace {
struct KernelFamilyTag;
using KernelFamilies = NamedRegistry<KernelFamilyFn, KernelFamilyTag>;
}  // namespace

bool addKernelFamily(const char* family, KernelFamilyFn fn) { return KernelFamilies::add(family, fn, "kernel family"); }

const KernelRegistry& KernelRegistry::global() {
  static const KernelRegistry registry = [] {
    KernelRegistry r;
    for (const auto& [family, fn] : KernelFamilies::entries()) fn(r);
    return r;
  }();
  return registry;
}

}  // namespace hg
