// What is specific to the OpenCL backend: device selection, the program binary cache, build
// logs, host-visible memory through submissions, and ordering on an out-of-order queue.
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <algorithm>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "backends/opencl/opencl_device.h"
#include "engine/error.h"
#include "kernels/util/util_params.h"
#include "tests/test_support.h"

namespace hg {
namespace {

namespace fs = std::filesystem;

using test::ScopedEnv;
using test::TempDir;

std::vector<fs::path> binFiles(const fs::path& dir) {
  std::vector<fs::path> out;
  std::error_code ec;
  for (auto& e : fs::directory_iterator(dir, ec))
    if (e.path().extension() == ".hgc") out.push_back(e.path());
  return out;
}

class OpenCLTest : public testing::Test {
 protected:
  void SetUp() override {
    std::string why;
    device_ = test::sharedDevice(BackendKind::OpenCL, &why);
    if (!device_) {
      if (test::backendRequired(BackendKind::OpenCL))
        FAIL() << "required backend unavailable: " << why;
      GTEST_SKIP() << "backend unavailable: " << why;
    }
  }
  Device& device() { return *device_; }

  std::vector<uint32_t> read(Buffer& b) {
    std::vector<uint32_t> out(b.size() / 4);
    device().download(b, 0, out.data(), out.size() * 4);
    return out;
  }

  void iota(CommandList& cl, Buffer& out, uint32_t n, uint32_t scale, uint32_t offset) {
    UtilIotaParams p{n, scale, offset, 0};
    Buffer* b[] = {&out};
    cl.dispatch(device().kernel("util.iota"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, b, &p,
                sizeof p);
  }

 private:
  Device* device_ = nullptr;
};

TEST_F(OpenCLTest, ReportsTheDevice) {
  const DeviceInfo& info = device().info();
  EXPECT_EQ(info.backend, BackendKind::OpenCL);
  EXPECT_FALSE(info.deviceName.empty());
  EXPECT_EQ(info.api.rfind("OpenCL ", 0), 0u) << info.api;
  EXPECT_GT(info.computeUnits, 0u);
  EXPECT_FALSE(device().nativeIndirectDispatch());
  std::cout << "[ info     ] " << info.deviceName << " | " << info.driver << " | " << info.api
            << " | out-of-order queue: " << (openclOutOfOrderQueue(device()) ? "yes" : "no")
            << "\n";
}

TEST_F(OpenCLTest, OutOfRangeIndicesAreUnavailable) {
  BackendOptions badPlatform;
  badPlatform.openclPlatform = 999;
  try {
    createDevice(BackendKind::OpenCL, badPlatform);
    ADD_FAILURE() << "platform 999 accepted";
  } catch (const BackendUnavailable& e) {
    EXPECT_NE(std::string(e.what()).find("platform 0"), std::string::npos) << e.what();
  }
  BackendOptions badDevice;
  badDevice.openclDevice = 999;
  EXPECT_THROW(createDevice(BackendKind::OpenCL, badDevice), BackendUnavailable);
  {
    ScopedEnv env("HULLGRAPH_CL_DEVICE", "999");
    EXPECT_THROW(createDevice(BackendKind::OpenCL), BackendUnavailable);
  }
  BackendOptions first;
  first.openclPlatform = 0;
  first.openclDevice = 0;
  EXPECT_NO_THROW(createDevice(BackendKind::OpenCL, first));
}

TEST_F(OpenCLTest, ProgramBinaryCacheIsWrittenThenUsed) {
  TempDir dir;
  ScopedEnv env("HULLGRAPH_CACHE_DIR", dir.path().string());
  {
    auto fresh = createDevice(BackendKind::OpenCL);
    // Racing first uses of one family still build it once, and all get the same kernel.
    const char* names[] = {"util.iota", "util.add", "util.iota", "util.groups_for"};
    const Kernel* got[4] = {};
    std::vector<std::thread> threads;
    for (int i = 0; i < 4; ++i) threads.emplace_back([&, i] { got[i] = &fresh->kernel(names[i]); });
    for (auto& t : threads) t.join();
    EXPECT_EQ(got[0], got[2]);
    EXPECT_EQ(got[0], &fresh->kernel("util.iota"));
    const auto s = openclProgramStats(*fresh);
    EXPECT_EQ(s.builtFromSource, 1);
    EXPECT_EQ(s.loadedFromCache, 0);
  }
  ASSERT_EQ(binFiles(dir.path() / "opencl").size(), 1u);

  auto cached = createDevice(BackendKind::OpenCL);
  cached->kernel("util.iota");
  const auto s = openclProgramStats(*cached);
  EXPECT_EQ(s.builtFromSource, 0);
  EXPECT_EQ(s.loadedFromCache, 1);
  // The program loaded from the binary must run.
  auto out = cached->createBuffer({100 * 4, BufferUsage::DeviceLocal, "out"});
  auto cl = cached->createCommandList();
  UtilIotaParams p{100, 2, 5, 0};
  Buffer* b[] = {out.get()};
  cl->dispatch(cached->kernel("util.iota"), {groupsFor(100, HG_UTIL_LOCAL_X), 1, 1}, b, &p,
               sizeof p);
  cached->submitAndWait(*cl);
  std::vector<uint32_t> v(100);
  cached->download(*out, 0, v.data(), v.size() * 4);
  for (uint32_t i = 0; i < 100; ++i) ASSERT_EQ(v[i], 2 * i + 5) << i;
}

TEST_F(OpenCLTest, UnusableCacheFileOrFolderFallsBackToSource) {
  TempDir dir;
  ScopedEnv env("HULLGRAPH_CACHE_DIR", dir.path().string());
  const fs::path folder = dir.path() / "opencl";
  {
    auto fresh = createDevice(BackendKind::OpenCL);
    fresh->kernel("util.empty");
  }
  auto files = binFiles(folder);
  ASSERT_EQ(files.size(), 1u);
  std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not a program binary";
  // Read-only (where permissions bind, i.e. not as root): the rebuild must not need to write.
  fs::permissions(folder, fs::perms::owner_read | fs::perms::owner_exec);
  auto dev = createDevice(BackendKind::OpenCL);
  const Kernel& k = dev->kernel("util.empty");
  const auto s = openclProgramStats(*dev);
  EXPECT_EQ(s.builtFromSource, 1);
  EXPECT_EQ(s.loadedFromCache, 0);
  auto cl = dev->createCommandList();
  cl->dispatch(k, {1, 1, 1}, {}, nullptr, 0);
  dev->submitAndWait(*cl);
}

// Issue 14: PoCL crashed (heap-buffer-overflow) on a truncated binary and a FIFO hung the run.
TEST_F(OpenCLTest, TruncatedOrFifoCacheEntryIsDroppedWithOneWarningAndRebuilt) {
  TempDir dir;
  ScopedEnv env("HULLGRAPH_CACHE_DIR", dir.path().string());
  const fs::path folder = dir.path() / "opencl";
  createDevice(BackendKind::OpenCL)->kernel("util.iota");
  auto files = binFiles(folder);
  ASSERT_EQ(files.size(), 1u);
  const auto full = fs::file_size(files[0]);
  for (const char* damage : {"truncate", "fifo"}) {
    SCOPED_TRACE(damage);
    if (std::string(damage) == "truncate") {
      fs::resize_file(files[0], full / 2);
    } else {
      fs::remove(files[0]);
      ASSERT_EQ(::mkfifo(files[0].c_str(), 0600), 0);
    }
    testing::internal::CaptureStderr();
    auto dev = createDevice(BackendKind::OpenCL);
    dev->kernel("util.iota");
    const std::string err = testing::internal::GetCapturedStderr();
    const auto s = openclProgramStats(*dev);
    EXPECT_EQ(s.builtFromSource, 1);
    EXPECT_EQ(s.loadedFromCache, 0);
    EXPECT_NE(err.find("warning: dropped kernel cache entry"), std::string::npos) << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
    ASSERT_TRUE(fs::is_regular_file(files[0]));
    EXPECT_EQ(fs::file_size(files[0]), full);  // rewritten whole
  }
  auto again = createDevice(BackendKind::OpenCL);
  again->kernel("util.iota");
  EXPECT_EQ(openclProgramStats(*again).loadedFromCache, 1);
}

TEST_F(OpenCLTest, BuildFailureCarriesTheCompilerLog) {
  const std::string bad =
      "kernel void broken(global uint* p) { p[0] = hg_not_declared_anywhere; }\n";
  try {
    openclCompileForTest(device(), bad);
    FAIL() << "bad source compiled";
  } catch (const DeviceError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("hg_not_declared_anywhere"), std::string::npos) << msg;
    EXPECT_NE(msg.find("test"), std::string::npos) << msg;
  }
  EXPECT_NO_THROW(
      openclCompileForTest(device(), "kernel void fine(global uint* p) { p[0] = 1u; }\n"));
}

TEST_F(OpenCLTest, HostVisibleMemoryFollowsTheSynchronisationRule) {
  const uint32_t n = 3000;
  auto src = device().createBuffer({n * 4, BufferUsage::HostVisible, "src"});
  auto dst = device().createBuffer({n * 4, BufferUsage::HostVisible, "dst"});
  for (uint32_t round = 0; round < 3; ++round) {
    auto* s = static_cast<uint32_t*>(src->mapped());
    for (uint32_t i = 0; i < n; ++i) s[i] = i + round * 1000;  // seen by the next submission
    auto cl = device().createCommandList();
    UtilCountParams p{n, 0, 0, 0};
    Buffer* b[] = {src.get(), dst.get()};
    cl->dispatch(device().kernel("util.add"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, b, &p,
                 sizeof p);
    device().submitAndWait(*cl);
    const auto* d = static_cast<const uint32_t*>(dst->mapped());
    uint32_t expect = 0;
    for (uint32_t i = 0; i < n; ++i) {
      expect = 0;
      for (uint32_t r = 0; r <= round; ++r) expect += i + r * 1000;
      ASSERT_EQ(d[i], expect) << "round " << round << " item " << i;
    }
  }
}

TEST_F(OpenCLTest, StagingTransfersThroughACommandList) {
  const uint32_t n = 1024;
  auto up = device().createBuffer({n * 4, BufferUsage::Staging, "up"});
  auto mid = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "mid"});
  auto down = device().createBuffer({n * 4, BufferUsage::Staging, "down"});
  std::vector<uint32_t> data(n);
  for (uint32_t i = 0; i < n; ++i) data[i] = i * 7 + 1;
  auto cl = device().createCommandList();
  cl->upload(*up, 0, data.data(), n * 4);
  BufferBarrier b1[] = {{up.get(), AccessTransferWrite, AccessTransferRead}};
  cl->barrier(b1);
  cl->copy(*up, 0, *mid, 0, n * 4);
  BufferBarrier b2[] = {{mid.get(), AccessTransferWrite, AccessTransferWrite | AccessTransferRead}};
  cl->barrier(b2);
  cl->fill(*mid, 0, 16, 0xabcdef01u);
  cl->barrier(b2);
  cl->copy(*mid, 0, *down, 0, n * 4);
  device().submitAndWait(*cl);
  const auto* d = static_cast<const uint32_t*>(down->mapped());
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(d[i], i < 4 ? 0xabcdef01u : data[i]) << i;
}

TEST_F(OpenCLTest, OverlappingCopyBehavesLikeMemmove) {
  const uint32_t n = 64;
  auto buf = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "overlap"});
  std::vector<uint32_t> v(n);
  for (uint32_t i = 0; i < n; ++i) v[i] = i;
  device().upload(*buf, 0, v.data(), n * 4);
  auto cl = device().createCommandList();
  cl->copy(*buf, 0, *buf, 8 * 4, 32 * 4);
  device().submitAndWait(*cl);
  const auto r = read(*buf);
  for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(r[i], i >= 8 && i < 40 ? i - 8 : i) << i;
  ASSERT_EQ(cl->timings().size(), 1u);
}

TEST_F(OpenCLTest, ZeroGroupsAndZeroBytesStillGetTimings) {
  auto buf = device().createBuffer({256, BufferUsage::DeviceLocal, "z"});
  auto args = device().createBuffer({16, BufferUsage::DeviceLocal, "zero-args"});
  auto cl = device().createCommandList();
  UtilIotaParams p{64, 1, 1, 0};
  Buffer* b[] = {buf.get()};
  cl->dispatch(device().kernel("util.iota"), {0, 1, 1}, b, &p, sizeof p);
  cl->dispatchIndirect(device().kernel("util.iota"), *args, 0, b, &p, sizeof p, "indirect-zero");
  cl->upload(*buf, 0, nullptr, 0);
  cl->fill(*buf, 0, 0, 7);
  cl->copy(*buf, 0, *buf, 0, 0);
  device().submitAndWait(*cl);
  const auto t = cl->timings();
  ASSERT_EQ(t.size(), 5u);
  EXPECT_EQ(t[0].label, "util.iota");
  EXPECT_EQ(t[1].label, "indirect-zero");
  EXPECT_EQ(t[2].label, "upload");
  EXPECT_EQ(t[3].label, "fill");
  EXPECT_EQ(t[4].label, "copy");
  for (const auto& x : t) EXPECT_EQ(x.durationNs(), 0.0) << x.label;
  for (uint32_t x : read(*buf)) ASSERT_EQ(x, 0u) << "a zero-size command wrote";
}

// Several independent chains of dependent commands recorded interleaved: on an out-of-order
// queue the chains run concurrently, and only the barriers keep each chain in order.
TEST_F(OpenCLTest, BarriersOrderInterleavedChains) {
  const uint32_t n = 1 << 14, chains = 4, steps = 12;
  std::vector<BufferPtr> a, acc;
  std::vector<std::vector<uint32_t>> result(chains, std::vector<uint32_t>(n));
  for (uint32_t c = 0; c < chains; ++c) {
    a.push_back(device().createBuffer({n * 4, BufferUsage::DeviceLocal, "a"}));
    acc.push_back(device().createBuffer({n * 4, BufferUsage::DeviceLocal, "acc"}));
  }
  for (int rep = 0; rep < 3; ++rep) {
    auto cl = device().createCommandList();
    for (uint32_t c = 0; c < chains; ++c) {
      cl->fill(*acc[c], 0, n * 4, c);
      iota(*cl, *a[c], n, c + 1, 0);
    }
    for (uint32_t c = 0; c < chains; ++c) {
      BufferBarrier bar[] = {
          {a[c].get(), AccessShaderWrite, AccessShaderRead},
          {acc[c].get(), AccessTransferWrite, AccessShaderRead | AccessShaderWrite}};
      cl->barrier(bar);
    }
    for (uint32_t s = 0; s < steps; ++s)
      for (uint32_t c = 0; c < chains; ++c) {
        UtilCountParams p{n, 0, 0, 0};
        Buffer* b[] = {a[c].get(), acc[c].get()};
        cl->dispatch(device().kernel("util.add"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, b, &p,
                     sizeof p);
        BufferBarrier rmw[] = {{acc[c].get(), AccessShaderRead | AccessShaderWrite,
                                AccessShaderRead | AccessShaderWrite | AccessTransferRead}};
        cl->barrier(rmw);
      }
    for (uint32_t c = 0; c < chains; ++c) cl->download(*acc[c], 0, result[c].data(), n * 4);
    device().submitAndWait(*cl);
    for (uint32_t c = 0; c < chains; ++c)
      for (uint32_t i = 0; i < n; ++i)
        ASSERT_EQ(result[c][i], c + steps * i * (c + 1))
            << "rep " << rep << " chain " << c << " item " << i;
  }
}

TEST_F(OpenCLTest, ThreadsSubmitAndWaitConcurrently) {
  const uint32_t n = 4096, perThread = 8;
  device().kernel("util.iota");
  std::vector<std::thread> threads;
  std::vector<int> bad(4, 0);
  for (uint32_t t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      auto buf = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "threaded"});
      std::vector<uint32_t> out(n);
      for (uint32_t k = 0; k < perThread; ++k) {
        auto cl = device().createCommandList();
        iota(*cl, *buf, n, t + 1, k);
        BufferBarrier bar[] = {{buf.get(), AccessShaderWrite, AccessTransferRead}};
        cl->barrier(bar);
        cl->download(*buf, 0, out.data(), n * 4);
        device().submitAndWait(*cl);
        for (uint32_t i = 0; i < n; ++i)
          if (out[i] != i * (t + 1) + k) ++bad[t];
      }
    });
  for (auto& th : threads) th.join();
  for (uint32_t t = 0; t < 4; ++t) EXPECT_EQ(bad[t], 0) << "thread " << t;
}

TEST_F(OpenCLTest, MisuseIsRejected) {
  auto b = device().createBuffer({64, BufferUsage::DeviceLocal, "b"});
  auto staging = device().createBuffer({64, BufferUsage::Staging, "staging"});
  auto cl = device().createCommandList();
  UtilIotaParams p{4, 1, 0, 0};
  Buffer* st[] = {staging.get()};
  EXPECT_THROW(cl->dispatch(device().kernel("util.iota"), {1, 1, 1}, st, &p, sizeof p),
               std::invalid_argument);
  EXPECT_THROW(cl->fill(*b, 2, 4, 0), std::invalid_argument);
  EXPECT_THROW(cl->fill(*b, 0, 6, 0), std::invalid_argument);
  EXPECT_THROW(cl->copy(*b, 32, *b, 0, 64), std::out_of_range);
  EXPECT_THROW(cl->dispatchIndirect(device().kernel("util.iota"), *b, 60, st, &p, sizeof p),
               std::out_of_range);
  std::vector<unsigned char> big(65);
  EXPECT_THROW(device().download(*b, 0, big.data(), big.size()), std::out_of_range);

  auto cpu = createDevice(BackendKind::Cpu);
  auto foreign = cpu->createBuffer({64, BufferUsage::DeviceLocal, "foreign"});
  EXPECT_THROW(cl->fill(*foreign, 0, 4, 0), std::invalid_argument);
  EXPECT_THROW(device().upload(*foreign, 0, big.data(), 4), std::invalid_argument);
  auto cpuList = cpu->createCommandList();
  EXPECT_THROW(device().submit(*cpuList), std::invalid_argument);

  EXPECT_EQ(cl->commandCount(), 0u);
  cl->fill(*b, 0, 64, 1);
  device().submitAndWait(*cl);
  EXPECT_THROW(device().submit(*cl), std::logic_error);
  EXPECT_THROW(device().wait(1u << 30), std::invalid_argument);
}

}  // namespace
}  // namespace hg
