// Conformance cases of the util family: the engine's own kernels (an empty dispatch, iota, add,
// an indirect dispatch whose group count a kernel wrote) against their CPU references.
#include <random>

#include "host/conformance/conformance_cases.h"
#include "kernels/util/util_params.h"

namespace hg {
namespace {


std::string runIota(Device& dev, uint32_t n) {
  const KernelDesc& k = KernelRegistry::global().get("util.iota");
  const UtilIotaParams p{n, 2654435761u, 12345, 0};
  const Groups g{groupsFor(n, HG_UTIL_LOCAL_X), 1, 1};
  std::vector<uint32_t> want(size_t(g[0]) * HG_UTIL_LOCAL_X, 0);
  referenceDispatch(k, g, {&want}, &p);
  auto buf = dev.createBuffer({want.size() * 4, BufferUsage::DeviceLocal, "iota"});
  std::vector<uint32_t> got(want.size());
  auto cl = dev.createCommandList();
  cl->fill(*buf, 0, buf->size(), 0);
  BufferBarrier b1[] = {{buf.get(), AccessTransferWrite, AccessShaderWrite}};
  cl->barrier(b1);
  Buffer* bufs[] = {buf.get()};
  cl->dispatch(dev.kernel("util.iota"), g, bufs, &p, sizeof p);
  BufferBarrier b2[] = {{buf.get(), AccessShaderWrite, AccessTransferRead}};
  cl->barrier(b2);
  cl->download(*buf, 0, got.data(), got.size() * 4);
  dev.submitAndWait(*cl);
  return firstMismatch(got, want, wordName);
}

std::string runAdd(Device& dev, uint32_t n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint32_t> src(n), dst(n);
  for (auto& v : src) v = rng();
  for (auto& v : dst) v = rng();
  const UtilCountParams p{n, 0, 0, 0};
  const Groups g{groupsFor(n, HG_UTIL_LOCAL_X), 1, 1};
  std::vector<uint32_t> want = dst, srcCopy = src;
  referenceDispatch(KernelRegistry::global().get("util.add"), g, {&srcCopy, &want}, &p);
  auto bs = dev.createBuffer({n * 4ull, BufferUsage::DeviceLocal, "src"});
  auto bd = dev.createBuffer({n * 4ull, BufferUsage::DeviceLocal, "dst"});
  dev.upload(*bs, 0, src.data(), n * 4ull);
  dev.upload(*bd, 0, dst.data(), n * 4ull);
  auto cl = dev.createCommandList();
  Buffer* bufs[] = {bs.get(), bd.get()};
  cl->dispatch(dev.kernel("util.add"), g, bufs, &p, sizeof p);
  dev.submitAndWait(*cl);
  std::vector<uint32_t> got(n);
  dev.download(*bd, 0, got.data(), n * 4ull);
  return firstMismatch(got, want, wordName);
}

std::string runIndirect(Device& dev, uint32_t count) {
  // groups_for writes the group counts that the iota dispatch then reads.
  std::vector<uint32_t> countBuf{count}, args(4, 0);
  const UtilCountParams gp{0, HG_UTIL_LOCAL_X, 0, 0};
  referenceDispatch(KernelRegistry::global().get("util.groups_for"), {1, 1, 1},
                    {&countBuf, &args}, &gp);
  const uint32_t cap = 4096;
  const UtilIotaParams ip{cap, 1, 1, 0};
  std::vector<uint32_t> want(cap, 0);
  referenceDispatch(KernelRegistry::global().get("util.iota"), {args[0], args[1], args[2]},
                    {&want}, &ip);
  auto bc = dev.createBuffer({4, BufferUsage::DeviceLocal, "count"});
  auto ba = dev.createBuffer({16, BufferUsage::DeviceLocal, "args"});
  auto bo = dev.createBuffer({cap * 4, BufferUsage::DeviceLocal, "out"});
  dev.upload(*bc, 0, &count, 4);
  std::vector<uint32_t> zeros(cap, 0), got(cap);
  dev.upload(*bo, 0, zeros.data(), cap * 4);
  auto cl = dev.createCommandList();
  Buffer* ca[] = {bc.get(), ba.get()};
  cl->dispatch(dev.kernel("util.groups_for"), {1, 1, 1}, ca, &gp, sizeof gp);
  BufferBarrier b[] = {{ba.get(), AccessShaderWrite, AccessIndirectRead}};
  cl->barrier(b);
  Buffer* o[] = {bo.get()};
  cl->dispatchIndirect(dev.kernel("util.iota"), *ba, 0, o, &ip, sizeof ip);
  dev.submitAndWait(*cl);
  dev.download(*bo, 0, got.data(), cap * 4);
  return firstMismatch(got, want, wordName);
}

void addUtilCases(const AddCase& add) {
  add("util", "empty dispatch", [](Device& d) {
    auto cl = d.createCommandList();
    cl->dispatch(d.kernel("util.empty"), {1, 1, 1}, {}, nullptr, 0);
    d.submitAndWait(*cl);
    return std::string();
  });
  for (uint32_t n : {1u, 1000u, 1u << 20})
    add("util", "iota n=" + std::to_string(n), [n](Device& d) { return runIota(d, n); });
  for (uint32_t n : {1u, 4099u})
    add("util", "add n=" + std::to_string(n), [n](Device& d) { return runAdd(d, n, n); });
  for (uint32_t c : {0u, 1u, 777u})
    add("util", "indirect count=" + std::to_string(c), [c](Device& d) { return runIndirect(d, c); });

}

}  // namespace

HG_CONFORMANCE_FAMILY(util, addUtilCases);

}  // namespace hg
