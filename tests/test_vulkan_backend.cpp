// What only the Vulkan backend has: device selection and its failures, the pipeline cache on
// disk, objects outliving the device, single-use command lists, growth of the per-list pools.
#include <gtest/gtest.h>
#include <vulkan/vulkan.h>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "engine/disk_cache.h"
#include "engine/error.h"
#include "kernels/util/util_params.h"
#include "tests/test_support.h"

namespace hg {
namespace {

namespace fs = std::filesystem;

using test::ScopedEnv;
using test::TempDir;

std::unique_ptr<Device> newVulkanDevice(int index = -1) {
  BackendOptions o;
  o.vulkanValidation = true;
  o.vulkanDevice = index;
  return createDevice(BackendKind::Vulkan, o);
}

void expectNoMessages(const Device& dev) {
  for (const auto& m : dev.debugMessages()) ADD_FAILURE() << "validation message: " << m;
}

std::string unavailableReason(const BackendOptions& o) {
  try {
    createDevice(BackendKind::Vulkan, o);
  } catch (const BackendUnavailable& e) {
    return e.what();
  }
  return "(created a device)";
}

std::vector<fs::path> pipelineCacheFiles() {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(cacheDir("vulkan"))) {
    const std::string name = e.path().filename().string();
    if (name.rfind("pipelines-", 0) == 0 && e.path().extension() == ".hgc") out.push_back(e.path());
  }
  return out;
}

// The limits of the physical device the shared device runs on, read through a bare instance.
std::optional<VkPhysicalDeviceLimits> limitsOf(const std::string& deviceName) {
  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.apiVersion = VK_API_VERSION_1_0;
  VkInstanceCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ci.pApplicationInfo = &app;
  VkInstance instance = VK_NULL_HANDLE;
  if (vkCreateInstance(&ci, nullptr, &instance) != VK_SUCCESS) return std::nullopt;
  uint32_t n = 0;
  vkEnumeratePhysicalDevices(instance, &n, nullptr);
  std::vector<VkPhysicalDevice> devices(n);
  vkEnumeratePhysicalDevices(instance, &n, devices.data());
  std::optional<VkPhysicalDeviceLimits> limits;
  for (uint32_t i = 0; i < n && !limits; ++i) {
    VkPhysicalDeviceProperties p;
    vkGetPhysicalDeviceProperties(devices[i], &p);
    if (deviceName == p.deviceName) limits = p.limits;
  }
  vkDestroyInstance(instance, nullptr);
  return limits;
}

std::vector<uint32_t> downloadAll(Device& dev, Buffer& b) {
  std::vector<uint32_t> out(b.size() / 4);
  dev.download(b, 0, out.data(), out.size() * 4);
  return out;
}

class VulkanTest : public test::BackendTest {};

TEST_P(VulkanTest, DeviceInfoDescribesTheDriver) {
  const DeviceInfo& info = device().info();
  EXPECT_EQ(info.backend, BackendKind::Vulkan);
  EXPECT_FALSE(info.deviceName.empty());
  EXPECT_FALSE(info.driver.empty());
  EXPECT_EQ(info.api.rfind("Vulkan 1.", 0), 0u) << info.api;
  EXPECT_TRUE(device().nativeIndirectDispatch());
}

TEST_P(VulkanTest, OutOfRangeDeviceIndexIsUnavailableAndNamesTheDevices) {
  BackendOptions o;
  o.vulkanDevice = 1000;
  std::string why = unavailableReason(o);
  EXPECT_NE(why.find("out of range"), std::string::npos) << why;
  EXPECT_NE(why.find(device().info().deviceName), std::string::npos) << why;

  ScopedEnv env("HULLGRAPH_VK_DEVICE", "1000");
  why = unavailableReason({});
  EXPECT_NE(why.find("out of range"), std::string::npos) << why;
  // The option wins over the environment.
  auto dev = newVulkanDevice(0);
  EXPECT_EQ(dev->info().deviceName, device().info().deviceName);
  expectNoMessages(*dev);
}

TEST_P(VulkanTest, MissingDriverIsUnavailableNotACrash) {
  ScopedEnv files("VK_DRIVER_FILES", "/nonexistent/hullgraph_icd.json");
  ScopedEnv legacy("VK_ICD_FILENAMES", "/nonexistent/hullgraph_icd.json");
  const std::string why = unavailableReason({});
  EXPECT_EQ(why.rfind("vulkan: ", 0), 0u) << why;
}

TEST_P(VulkanTest, MissingValidationLayerIsUnavailable) {
  ScopedEnv layers("VK_LAYER_PATH", "/nonexistent/hullgraph-layers");
  BackendOptions o;
  o.vulkanValidation = true;
  const std::string why = unavailableReason(o);
  EXPECT_NE(why.find("VK_LAYER_KHRONOS_validation"), std::string::npos) << why;
}

TEST_P(VulkanTest, PipelineCacheIsSavedOnDestructionAndReused) {
  TempDir dir;
  ScopedEnv env("HULLGRAPH_CACHE_DIR", dir.path().string());
  {
    auto dev = newVulkanDevice();
    dev->kernel("util.iota");
    EXPECT_TRUE(pipelineCacheFiles().empty()) << "written before the device went";
    expectNoMessages(*dev);
  }
  const auto files = pipelineCacheFiles();
  ASSERT_EQ(files.size(), 1u);
  EXPECT_GE(fs::file_size(files[0]), sizeof(VkPipelineCacheHeaderVersionOne));

  auto runIota = [](Device& dev) {
    auto out = dev.createBuffer({64 * 4, BufferUsage::DeviceLocal, "cached"});
    auto cl = dev.createCommandList();
    UtilIotaParams p{64, 2, 5, 0};
    Buffer* b[] = {out.get()};
    cl->dispatch(dev.kernel("util.iota"), {1, 1, 1}, b, &p, sizeof p);
    dev.submitAndWait(*cl);
    const auto v = downloadAll(dev, *out);
    for (uint32_t i = 0; i < 64; ++i) ASSERT_EQ(v[i], i * 2 + 5);
  };
  {
    auto dev = newVulkanDevice();
    runIota(*dev);
    expectNoMessages(*dev);
  }
  // A damaged file is ignored, not handed to the driver.
  { std::ofstream(files[0], std::ios::binary | std::ios::trunc) << "not a pipeline cache"; }
  {
    auto dev = newVulkanDevice();
    runIota(*dev);
    expectNoMessages(*dev);
  }
  EXPECT_GE(fs::file_size(files[0]), sizeof(VkPipelineCacheHeaderVersionOne)) << "rewritten";
}

TEST_P(VulkanTest, BuffersAndListsMayOutliveTheDevice) {
  auto dev = newVulkanDevice();
  auto buf = dev->createBuffer({256, BufferUsage::HostVisible, "survivor"});
  auto cl = dev->createCommandList();
  const uint32_t word = 7;
  cl->upload(*buf, 0, &word, 4);
  expectNoMessages(*dev);
  dev.reset();
  auto* p = static_cast<uint32_t*>(buf->mapped());
  ASSERT_NE(p, nullptr);
  p[3] = 42;
  EXPECT_EQ(p[3], 42u);
  cl.reset();
  buf.reset();
}

TEST_P(VulkanTest, CommandListsAreSingleUse) {
  auto out = device().createBuffer({64 * 4, BufferUsage::DeviceLocal, "once"});
  auto cl = device().createCommandList();
  UtilIotaParams p{64, 1, 0, 0};
  Buffer* b[] = {out.get()};
  cl->dispatch(device().kernel("util.iota"), {1, 1, 1}, b, &p, sizeof p);
  const SubmitTicket t = device().submit(*cl);
  EXPECT_THROW(device().submit(*cl), std::logic_error);
  EXPECT_THROW(cl->fill(*out, 0, 4, 0), std::logic_error);
  device().wait(t);
  device().wait(t);  // a second wait is a no-op
  EXPECT_THROW(device().wait(t + 1000), std::invalid_argument);
  EXPECT_THROW(device().wait(0), std::invalid_argument);
  ASSERT_EQ(cl->timings().size(), 1u);
  EXPECT_EQ(cl->timings()[0].label, "util.iota");
}

TEST_P(VulkanTest, DroppingASubmittedListWithoutWaitingIsSafe) {
  std::vector<uint32_t> sink(1 << 14);
  auto out = device().createBuffer({sink.size() * 4, BufferUsage::DeviceLocal, "dropped"});
  SubmitTicket t = 0;
  {
    auto cl = device().createCommandList();
    UtilIotaParams p{static_cast<uint32_t>(sink.size()), 1, 0, 0};
    Buffer* b[] = {out.get()};
    cl->dispatch(device().kernel("util.iota"), {groupsFor(p.count, HG_UTIL_LOCAL_X), 1, 1}, b, &p,
                 sizeof p);
    BufferBarrier bar[] = {{out.get(), AccessShaderWrite, AccessTransferRead}};
    cl->barrier(bar);
    cl->download(*out, 0, sink.data(), sink.size() * 4);
    t = device().submit(*cl);
  }
  device().wait(t);  // the list already waited for itself
  EXPECT_EQ(downloadAll(device(), *out)[100], 100u);
}

TEST_P(VulkanTest, MisuseIsRejectedBeforeAnythingIsRecorded) {
  auto buf = device().createBuffer({64, BufferUsage::DeviceLocal, "buf"});
  auto staging = device().createBuffer({64, BufferUsage::Staging, "staging"});
  auto cl = device().createCommandList();
  UtilIotaParams p{16, 1, 0, 0};
  const Kernel& iota = device().kernel("util.iota");
  Buffer* ok[] = {buf.get()};
  Buffer* st[] = {staging.get()};
  Buffer* null[] = {nullptr};

  EXPECT_THROW(cl->fill(*buf, 2, 8, 0), std::invalid_argument);
  EXPECT_THROW(cl->fill(*buf, 0, 6, 0), std::invalid_argument);
  EXPECT_THROW(cl->fill(*buf, 60, 8, 0), std::out_of_range);
  EXPECT_THROW(cl->dispatch(iota, {1, 1, 1}, st, &p, sizeof p), std::invalid_argument);
  EXPECT_THROW(cl->dispatch(iota, {1, 1, 1}, null, &p, sizeof p), std::invalid_argument);
  EXPECT_THROW(cl->dispatch(iota, {1, 1, 1}, ok, nullptr, sizeof p), std::invalid_argument);
  EXPECT_THROW(cl->dispatchIndirect(iota, *buf, 2, ok, &p, sizeof p), std::invalid_argument);
  EXPECT_THROW(cl->dispatchIndirect(iota, *buf, 56, ok, &p, sizeof p), std::out_of_range);
  EXPECT_THROW(cl->dispatchIndirect(iota, *staging, 0, ok, &p, sizeof p), std::invalid_argument);
  EXPECT_THROW(cl->copy(*buf, 32, *staging, 0, 40), std::out_of_range);
  EXPECT_THROW(cl->copy(*buf, 0, *buf, 8, 16), std::invalid_argument);  // overlapping
  EXPECT_THROW(cl->upload(*buf, 0, nullptr, 4), std::invalid_argument);
  BufferBarrier bad[] = {{buf.get(), 1u << 20, AccessShaderRead}};
  EXPECT_THROW(cl->barrier(bad), std::invalid_argument);
  if (auto limits = limitsOf(device().info().deviceName)) {
    const auto& max = limits->maxComputeWorkGroupCount;
    if (max[0] < UINT32_MAX) {
      EXPECT_THROW(cl->dispatch(iota, {max[0] + 1, 1, 1}, ok, &p, sizeof p), std::invalid_argument);
    }
    if (max[2] < UINT32_MAX) {
      EXPECT_THROW(cl->dispatch(iota, {1, 1, max[2] + 1}, ok, &p, sizeof p), std::invalid_argument);
    }
  }
  if (Device* cpu = test::sharedDevice(BackendKind::Cpu)) {
    auto foreign = cpu->createBuffer({64, BufferUsage::DeviceLocal, "foreign"});
    Buffer* f[] = {foreign.get()};
    EXPECT_THROW(cl->dispatch(iota, {1, 1, 1}, f, &p, sizeof p), std::invalid_argument);
    EXPECT_THROW(cl->fill(*foreign, 0, 4, 0), std::invalid_argument);
    EXPECT_THROW(device().upload(*foreign, 0, &p, 4), std::invalid_argument);
    auto cpuList = cpu->createCommandList();
    EXPECT_THROW(device().submit(*cpuList), std::invalid_argument);
    EXPECT_THROW(cl->dispatch(cpu->kernel("util.iota"), {1, 1, 1}, ok, &p, sizeof p),
                 std::invalid_argument);
  }
  EXPECT_EQ(cl->commandCount(), 0u);
  // Nothing half-recorded: the list still records and runs.
  cl->dispatch(iota, {1, 1, 1}, ok, &p, sizeof p);
  device().submitAndWait(*cl);
  EXPECT_EQ(downloadAll(device(), *buf)[15], 15u);
}

TEST_P(VulkanTest, LongListsGrowTheirPoolsAndTimeEveryCommandInOrder) {
  const uint32_t n = 1 << 16;  // 256 KiB: the upload fills the first staging chunk exactly
  const int adds = 150;        // several descriptor pools and query pools
  auto a = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "a"});
  auto b = device().createBuffer({n * 4, BufferUsage::DeviceLocal, "b"});
  std::vector<uint32_t> iota(n), whole(n), words(20);
  for (uint32_t i = 0; i < n; ++i) iota[i] = i;

  auto cl = device().createCommandList();
  cl->upload(*a, 0, iota.data(), n * 4);
  cl->fill(*b, 0, n * 4, 0);
  BufferBarrier start[] = {{a.get(), AccessTransferWrite, AccessShaderRead},
                           {b.get(), AccessTransferWrite, AccessShaderRead | AccessShaderWrite}};
  cl->barrier(start);
  UtilCountParams cp{n, 0, 0, 0};
  Buffer* ab[] = {a.get(), b.get()};
  BufferBarrier rmw[] = {
      {b.get(), AccessShaderRead | AccessShaderWrite, AccessShaderRead | AccessShaderWrite}};
  for (int i = 0; i < adds; ++i) {
    cl->dispatch(device().kernel("util.add"), {groupsFor(n, HG_UTIL_LOCAL_X), 1, 1}, ab, &cp,
                 sizeof cp);
    cl->barrier(rmw);
  }
  BufferBarrier toHost[] = {{b.get(), AccessShaderWrite, AccessTransferRead}};
  cl->barrier(toHost);
  cl->download(*b, 0, whole.data(), n * 4);
  for (uint32_t k = 0; k < words.size(); ++k) cl->download(*b, k * 3000 * 4, &words[k], 4);
  const size_t commands = 2 + adds + 1 + words.size();
  EXPECT_EQ(cl->commandCount(), commands);
  device().submitAndWait(*cl);

  for (uint32_t i = 0; i < n; i += 31) ASSERT_EQ(whole[i], i * adds) << i;
  for (uint32_t k = 0; k < words.size(); ++k) ASSERT_EQ(words[k], k * 3000 * adds) << k;
  const auto t = cl->timings();
  ASSERT_EQ(t.size(), commands);
  EXPECT_EQ(t[0].label, "upload");
  EXPECT_EQ(t[1].label, "fill");
  for (int i = 0; i < adds; ++i) EXPECT_EQ(t[2 + i].label, "util.add");
  for (size_t i = 2 + adds; i < commands; ++i) EXPECT_EQ(t[i].label, "download");
  EXPECT_EQ(t[0].startNs, 0.0);
  for (size_t i = 0; i < t.size(); ++i) {
    EXPECT_GE(t[i].startNs, 0.0);
    EXPECT_GE(t[i].endNs, t[i].startNs);
  }
  // Barriers serialize the adds, so each starts no earlier than the one before.
  for (int i = 1; i < adds; ++i) EXPECT_GE(t[2 + i].startNs, t[1 + i].startNs) << i;
}

TEST_P(VulkanTest, BuffersStartZeroedAndHostVisibleOnesSeeKernelWrites) {
  auto local = device().createBuffer({1000, BufferUsage::DeviceLocal, "fresh"});
  std::vector<unsigned char> bytes(1000, 0xff);
  device().download(*local, 0, bytes.data(), bytes.size());
  EXPECT_TRUE(std::all_of(bytes.begin(), bytes.end(), [](unsigned char c) { return c == 0; }));
  EXPECT_EQ(local->mapped(), nullptr);

  auto host = device().createBuffer({256 * 4, BufferUsage::HostVisible, "host"});
  auto* words = static_cast<const uint32_t*>(host->mapped());
  ASSERT_NE(words, nullptr);
  EXPECT_EQ(words[255], 0u);
  auto cl = device().createCommandList();
  UtilIotaParams p{256, 3, 1, 0};
  Buffer* b[] = {host.get()};
  cl->dispatch(device().kernel("util.iota"), {4, 1, 1}, b, &p, sizeof p);
  BufferBarrier bar[] = {{host.get(), AccessShaderWrite, AccessHostRead}};
  cl->barrier(bar);
  device().submitAndWait(*cl);
  for (uint32_t i = 0; i < 256; ++i) ASSERT_EQ(words[i], i * 3 + 1);

  auto empty = device().createBuffer({0, BufferUsage::DeviceLocal, "empty"});
  EXPECT_EQ(empty->size(), 0u);
  auto cl2 = device().createCommandList();
  cl2->copy(*empty, 0, *local, 0, 0);
  cl2->fill(*empty, 0, 0, 1);
  cl2->upload(*empty, 0, nullptr, 0);
  cl2->download(*empty, 0, nullptr, 0);
  device().submitAndWait(*cl2);
  EXPECT_EQ(cl2->timings().size(), 4u);
}

TEST_P(VulkanTest, KernelIsBuiltOnceAcrossThreads) {
  std::vector<const Kernel*> seen(4);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < seen.size(); ++i)
    threads.emplace_back([&, i] { seen[i] = &device().kernel("util.groups_for"); });
  for (auto& t : threads) t.join();
  for (const Kernel* k : seen) EXPECT_EQ(k, seen[0]);
  EXPECT_EQ(seen[0]->desc().name, "util.groups_for");
}

INSTANTIATE_TEST_SUITE_P(Backends, VulkanTest, testing::Values(BackendKind::Vulkan),
                         test::backendParamName);

}  // namespace
}  // namespace hg
