#include "engine/kernel_registry.h"

#include <set>
#include <stdexcept>

namespace hg {

void KernelRegistry::add(KernelDesc desc) {
  if (desc.paramBytes > 128)
    throw std::logic_error("kernel " + desc.name + ": parameter block over 128 bytes");
  if (!desc.cpuReference) throw std::logic_error("kernel " + desc.name + ": no CPU reference");
  std::string name = desc.name;
  if (!kernels_.emplace(name, std::move(desc)).second)
    throw std::logic_error("kernel registered twice: " + name);
}

const KernelDesc* KernelRegistry::find(std::string_view name) const {
  auto it = kernels_.find(name);
  return it == kernels_.end() ? nullptr : &it->second;
}

const KernelDesc& KernelRegistry::get(std::string_view name) const {
  if (const KernelDesc* d = find(name)) return *d;
  throw std::out_of_range("unknown kernel '" + std::string(name) + "'");
}

std::vector<std::string> KernelRegistry::names() const {
  std::vector<std::string> out;
  for (const auto& [name, desc] : kernels_) out.push_back(name);
  return out;
}

std::vector<std::string> KernelRegistry::families() const {
  std::set<std::string> fams;
  for (const auto& [name, desc] : kernels_) fams.insert(name.substr(0, name.find('.')));
  return {fams.begin(), fams.end()};
}

void runReference(const KernelDesc& k, std::array<uint32_t, 3> groups, std::span<const CpuBufferView> buffers,
                  const void* params) {
  CpuKernelArgs a;
  a.groups = groups;
  a.localSize = k.localSize;
  a.groupBegin = 0;
  a.groupEnd = groups[0] * groups[1] * groups[2];
  a.buffers = buffers;
  a.params = params;
  k.cpuReference(a);
}

}  // namespace hg
