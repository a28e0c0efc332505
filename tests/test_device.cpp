// The device interface on every backend: buffers, transfers, dispatch with bindings and
// parameters, barriers, indirect dispatch, timestamps, asynchronous submission, bad use.
#include <gtest/gtest.h>

#include <numeric>
#include <vector>

#include "engine/error.h"
#include "kernels/util/util_params.h"
#include "tests/test_support.h"

namespace hg {
namespace {

using test::BackendTest;

class DeviceTest : public BackendTest {};

std::vector<uint32_t> download(Device& dev, Buffer& b) {
  std::vector<uint32_t> out(b.size() / 4);
  dev.download(b, 0, out.data(), out.size() * 4);
  return out;
}

TEST_P(DeviceTest, UploadDownloadRoundTripsEveryUsage) {
  for (BufferUsage u : {BufferUsage::DeviceLocal, BufferUsage::HostVisible, BufferUsage::Staging}) {
    auto buf = device().createBuffer({1000, u, "roundtrip"});
    std::vector<unsigned char> in(1000);
    for (size_t i = 0; i < in.size(); ++i) in[i] = static_cast<unsigned char>(i * 31 + 7);
    device().upload(*buf, 0, in.data(), in.size());
    std::vector<unsigned char> out(998);
    device().download(*buf, 2, out.data(), out.size());
    EXPECT_TRUE(std::equal(out.begin(), out.end(), in.begin() + 2));
    if (u != BufferUsage::DeviceLocal) {
      EXPECT_NE(buf->mapped(), nullptr);
    }
  }
}

TEST_P(DeviceTest, DispatchWritesParamsAndBindings) {
  const uint32_t n = 1000;  // not a multiple of the workgroup size
  auto out = device().createBuffer({n * 4 + 64, BufferUsage::DeviceLocal, "iota"});
  std::vector<uint32_t> sentinel(out->size() / 4, 0xdeadbeef);
  device().upload(*out, 0, sentinel.data(), out->size());
  auto cl = device().createCommandList();
  UtilIotaParams p{n, 3, 11, 0};
  Buffer* bufs[] = {out.get()};
  cl->dispatch(device().kernel("util.iota"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, bufs, &p,
               sizeof p, "iota");
  device().submitAndWait(*cl);
  auto v = download(device(), *out);
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(v[i], i * 3 + 11) << i;
  for (uint32_t i = n; i < v.size(); ++i) ASSERT_EQ(v[i], 0xdeadbeefu) << "wrote past count";
}

TEST_P(DeviceTest, BarrierOrdersDependentDispatchesAndTransfers) {
  const uint32_t n = 4096;
  auto a = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "a"});
  auto b = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "b"});
  auto cl = device().createCommandList();
  std::vector<uint32_t> ones(n, 1), result(n);
  cl->upload(*b, 0, ones.data(), n * 4);
  UtilIotaParams ip{n, 1, 0, 0};
  Buffer* wa[] = {a.get()};
  cl->dispatch(device().kernel("util.iota"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, wa, &ip, sizeof ip);
  BufferBarrier bar[] = {{a.get(), AccessShaderWrite, AccessShaderRead},
                         {b.get(), AccessTransferWrite, AccessShaderRead | AccessShaderWrite}};
  cl->barrier(bar);
  UtilCountParams cp{n, 0, 0, 0};
  Buffer* ab[] = {a.get(), b.get()};
  for (int rep = 0; rep < 5; ++rep) {
    cl->dispatch(device().kernel("util.add"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, ab, &cp, sizeof cp);
    BufferBarrier rmw[] = {{b.get(), AccessShaderWrite | AccessShaderRead, AccessShaderRead | AccessShaderWrite}};
    cl->barrier(rmw);
  }
  BufferBarrier toHost[] = {{b.get(), AccessShaderWrite, AccessTransferRead}};
  cl->barrier(toHost);
  cl->download(*b, 0, result.data(), n * 4);
  device().submitAndWait(*cl);
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(result[i], 1 + 5 * i) << i;
}

TEST_P(DeviceTest, IndirectDispatchReadsGroupCountsWrittenOnDevice) {
  const uint32_t n = 777;
  auto count = device().createBuffer({4, BufferUsage::DeviceLocal, "count"});
  auto args = device().createBuffer({64, BufferUsage::DeviceLocal, "args"});
  auto out = device().createBuffer({1024 * 4, BufferUsage::DeviceLocal, "out"});
  device().upload(*count, 0, &n, 4);
  auto cl = device().createCommandList();
  cl->fill(*out, 0, out->size(), 0);
  UtilCountParams gp{0, HG_UTIL_LOCAL_X, 4, 0};  // IndirectGroups at byte offset 16
  Buffer* ca[] = {count.get(), args.get()};
  cl->dispatch(device().kernel("util.groups_for"), {1, 1, 1}, ca, &gp, sizeof gp);
  BufferBarrier bar[] = {{args.get(), AccessShaderWrite, AccessIndirectRead},
                         {out.get(), AccessTransferWrite, AccessShaderWrite}};
  cl->barrier(bar);
  UtilIotaParams ip{1024, 1, 1, 0};  // writes i+1 for every invocation launched
  Buffer* o[] = {out.get()};
  cl->dispatchIndirect(device().kernel("util.iota"), *args, 16, o, &ip, sizeof ip);
  device().submitAndWait(*cl);
  auto v = download(device(), *out);
  const uint32_t launched = groupsFor(n, HG_UTIL_LOCAL_X) * HG_UTIL_LOCAL_X;
  for (uint32_t i = 0; i < 1024; ++i) ASSERT_EQ(v[i], i < launched ? i + 1 : 0u) << i;
}

TEST_P(DeviceTest, TimingsCoverEveryCommandInOrder) {
  auto out = device().createBuffer({4096 * 4, BufferUsage::DeviceLocal, "t"});
  auto cl = device().createCommandList();
  UtilIotaParams p{4096, 1, 0, 0};
  Buffer* bufs[] = {out.get()};
  cl->dispatch(device().kernel("util.iota"), {64, 1, 1}, bufs, &p, sizeof p, "first");
  BufferBarrier bar[] = {{out.get(), AccessShaderWrite, AccessShaderWrite}};
  cl->barrier(bar);
  cl->dispatch(device().kernel("util.iota"), {64, 1, 1}, bufs, &p, sizeof p, "second");
  device().submitAndWait(*cl);
  auto t = cl->timings();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t[0].label, "first");
  EXPECT_EQ(t[1].label, "second");
  for (const auto& x : t) {
    EXPECT_GE(x.startNs, 0.0);
    EXPECT_GE(x.endNs, x.startNs);
  }
  EXPECT_GE(t[1].startNs, t[0].startNs);
}

TEST_P(DeviceTest, AsynchronousSubmissionsCompleteIndependently) {
  const uint32_t n = 1 << 16;
  std::vector<std::unique_ptr<CommandList>> lists;
  std::vector<BufferPtr> bufs;
  std::vector<std::vector<uint32_t>> results(3, std::vector<uint32_t>(n));
  std::vector<SubmitTicket> tickets;
  for (uint32_t k = 0; k < 3; ++k) {
    bufs.push_back(device().createBuffer({n * 4, BufferUsage::DeviceLocal, "async"}));
    lists.push_back(device().createCommandList());
    UtilIotaParams p{n, k + 1, k, 0};
    Buffer* b[] = {bufs.back().get()};
    lists.back()->dispatch(device().kernel("util.iota"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, b, &p, sizeof p);
    BufferBarrier bar[] = {{bufs.back().get(), AccessShaderWrite, AccessTransferRead}};
    lists.back()->barrier(bar);
    lists.back()->download(*bufs.back(), 0, results[k].data(), n * 4);
    tickets.push_back(device().submit(*lists.back()));
  }
  for (int k = 2; k >= 0; --k) device().wait(tickets[k]);
  for (uint32_t k = 0; k < 3; ++k)
    for (uint32_t i = 0; i < n; i += 97) ASSERT_EQ(results[k][i], i * (k + 1) + k);
}

TEST_P(DeviceTest, EmptyKernelAndZeroGroupsAreFine) {
  auto cl = device().createCommandList();
  cl->dispatch(device().kernel("util.empty"), {1, 1, 1}, {}, nullptr, 0);
  device().submitAndWait(*cl);
  SUCCEED();
}

TEST_P(DeviceTest, MisuseIsRejectedWithoutCrashing) {
  EXPECT_THROW(device().kernel("no.such_kernel"), std::out_of_range);
  auto b = device().createBuffer({16, BufferUsage::DeviceLocal, "small"});
  std::vector<unsigned char> big(32);
  EXPECT_ANY_THROW(device().upload(*b, 0, big.data(), big.size()));
  auto cl = device().createCommandList();
  UtilIotaParams p{4, 1, 0, 0};
  EXPECT_ANY_THROW(cl->dispatch(device().kernel("util.iota"), {1, 1, 1}, {}, &p, sizeof p));  // no buffer
  Buffer* bufs[] = {b.get()};
  EXPECT_ANY_THROW(cl->dispatch(device().kernel("util.iota"), {1, 1, 1}, bufs, &p, 4));
}

TEST_P(DeviceTest, AListIsSubmittedOnce) {
  auto cl = device().createCommandList();
  cl->dispatch(device().kernel("util.empty"), {1, 1, 1}, {}, nullptr, 0);
  device().submitAndWait(*cl);
  EXPECT_THROW(device().submit(*cl), std::logic_error);
}

INSTANTIATE_TEST_SUITE_P(Backends, DeviceTest, HG_ALL_BACKENDS);

}  // namespace
}  // namespace hg

namespace hg {
namespace {

#if HG_HAVE_VULKAN
// A module from another build is refused by its ABI version, before anything in it runs.
TEST(BackendModules, AStaleOrForeignModuleIsRefusedWithAClearError) {
  auto reason = [](const std::string& folder) {
    test::ScopedEnv env("HULLGRAPH_BACKEND_DIR", std::string(HG_FIXTURE_MODULES) + "/" + folder);
    try {
      createDevice(BackendKind::Vulkan);
    } catch (const BackendUnavailable& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(reason("stale").find("stale module (no hg_backend_abi_version); rebuild hullgraph"), std::string::npos)
      << reason("stale");
  EXPECT_NE(reason("wrong_abi").find("built for backend ABI 1, this program needs"), std::string::npos)
      << reason("wrong_abi");
}
#endif

}  // namespace
}  // namespace hg
