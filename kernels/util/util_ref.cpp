// CPU reference of the util family, and the family's registration.
#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "util/util.cl.h"
#include "util/util_params.h"
#if HG_HAVE_SPIRV
#include "util/util_add.spv.h"
#include "util/util_empty.spv.h"
#include "util/util_groups_for.spv.h"
#include "util/util_iota.spv.h"
#endif

namespace hg {
namespace {

// Calls f(globalInvocationX) for every invocation of the 1D workgroups in the args' range.
template <class F>
void forEachInvocation1D(const CpuKernelArgs& a, F&& f) {
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const uint32_t base = a.groupId(g)[0] * a.localSize[0];
    for (uint32_t l = 0; l < a.localSize[0]; ++l) f(base + l);
  }
}

void emptyRef(const CpuKernelArgs&) {}

void iotaRef(const CpuKernelArgs& a) {
  const auto& p = a.param<UtilIotaParams>();
  uint32_t* out = a.buffers[0].as<uint32_t>();
  forEachInvocation1D(a, [&](uint32_t i) {
    if (i < p.count) out[i] = i * p.scale + p.offset;
  });
}

void addRef(const CpuKernelArgs& a) {
  const auto& p = a.param<UtilCountParams>();
  const uint32_t* src = a.buffers[0].as<const uint32_t>();
  uint32_t* dst = a.buffers[1].as<uint32_t>();
  forEachInvocation1D(a, [&](uint32_t i) {
    if (i < p.count) dst[i] += src[i];
  });
}

void groupsForRef(const CpuKernelArgs& a) {
  const auto& p = a.param<UtilCountParams>();
  const uint32_t* count = a.buffers[0].as<const uint32_t>();
  uint32_t* args = a.buffers[1].as<uint32_t>();
  forEachInvocation1D(a, [&](uint32_t i) {
    if (i != 0) return;
    args[p.outWord + 0] = (count[0] + p.perGroup - 1) / p.perGroup;
    args[p.outWord + 1] = 1;
    args[p.outWord + 2] = 1;
  });
}

}  // namespace

namespace {

void registerUtilKernels(KernelRegistry& r) {
  auto k = [&](const char* name, uint32_t buffers, uint32_t paramBytes, CpuKernelFn fn,
               std::span<const uint32_t> spirv, const char* entry) {
    addKernel(r, {.name = name, .buffers = buffers, .paramBytes = paramBytes, .localX = HG_UTIL_LOCAL_X,
                  .reference = fn, .spirv = spirv, .openclSource = hg_cl_util, .openclEntry = entry});
  };
  k("util.empty", 0, 0, emptyRef, HG_SPV(hg_spv_util_empty), "util_empty");
  k("util.iota", 1, sizeof(UtilIotaParams), iotaRef, HG_SPV(hg_spv_util_iota), "util_iota");
  k("util.add", 2, sizeof(UtilCountParams), addRef, HG_SPV(hg_spv_util_add), "util_add");
  k("util.groups_for", 2, sizeof(UtilCountParams), groupsForRef,
    HG_SPV(hg_spv_util_groups_for), "util_groups_for");
}

}  // namespace

HG_KERNEL_FAMILY(util, registerUtilKernels);

}  // namespace hg
