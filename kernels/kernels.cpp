// The global registry lives here rather than in engine/ so that the engine does not depend on
// the kernel families, while every program that links the kernels sees all of them.
#include "kernels/kernels.h"

#include <map>
#include <stdexcept>
#include <string>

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
  registry.add(std::move(d));
}

namespace {

// Function-local, so that families registering from other files' static initialisers find it
// constructed whatever the order.
std::map<std::string, KernelFamilyFn>& familyList() {
  static std::map<std::string, KernelFamilyFn> list;
  return list;
}

}  // namespace

bool addKernelFamily(const char* family, KernelFamilyFn fn) {
  if (!familyList().emplace(family, fn).second) throw std::logic_error(std::string("kernel family ") + family + " registered twice");
  return true;
}

const KernelRegistry& KernelRegistry::global() {
  static const KernelRegistry registry = [] {
    KernelRegistry r;
    for (const auto& [family, fn] : familyList()) fn(r);
    return r;
  }();
  return registry;
}

}  // namespace hg
