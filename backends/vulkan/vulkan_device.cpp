#include "backends/vulkan/vulkan_device.h"

#include <vulkan/vulkan.h>

#include <algorithm>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "backends/backend_module.h"
#include "engine/disk_cache.h"
#include "engine/error.h"

namespace hg {
namespace {

static_assert(sizeof(IndirectGroups) == sizeof(VkDispatchIndirectCommand),
              "IndirectGroups must match the layout vkCmdDispatchIndirect reads");

constexpr const char* kValidationLayer = "VK_LAYER_KHRONOS_validation";

std::string resultString(VkResult r) {
  switch (r) {
#define HG_VK_CASE(x) \
  case x:             \
    return #x;
    HG_VK_CASE(VK_SUCCESS)
    HG_VK_CASE(VK_NOT_READY)
    HG_VK_CASE(VK_TIMEOUT)
    HG_VK_CASE(VK_EVENT_SET)
    HG_VK_CASE(VK_EVENT_RESET)
    HG_VK_CASE(VK_INCOMPLETE)
    HG_VK_CASE(VK_ERROR_OUT_OF_HOST_MEMORY)
    HG_VK_CASE(VK_ERROR_OUT_OF_DEVICE_MEMORY)
    HG_VK_CASE(VK_ERROR_INITIALIZATION_FAILED)
    HG_VK_CASE(VK_ERROR_DEVICE_LOST)
    HG_VK_CASE(VK_ERROR_MEMORY_MAP_FAILED)
    HG_VK_CASE(VK_ERROR_LAYER_NOT_PRESENT)
    HG_VK_CASE(VK_ERROR_EXTENSION_NOT_PRESENT)
    HG_VK_CASE(VK_ERROR_FEATURE_NOT_PRESENT)
    HG_VK_CASE(VK_ERROR_INCOMPATIBLE_DRIVER)
    HG_VK_CASE(VK_ERROR_TOO_MANY_OBJECTS)
    HG_VK_CASE(VK_ERROR_FORMAT_NOT_SUPPORTED)
    HG_VK_CASE(VK_ERROR_FRAGMENTED_POOL)
    HG_VK_CASE(VK_ERROR_UNKNOWN)
    HG_VK_CASE(VK_ERROR_OUT_OF_POOL_MEMORY)
    HG_VK_CASE(VK_ERROR_INVALID_EXTERNAL_HANDLE)
    HG_VK_CASE(VK_ERROR_FRAGMENTATION)
    HG_VK_CASE(VK_ERROR_INVALID_OPAQUE_CAPTURE_ADDRESS)
    HG_VK_CASE(VK_PIPELINE_COMPILE_REQUIRED)
    HG_VK_CASE(VK_ERROR_INVALID_SHADER_NV)
#undef HG_VK_CASE
    default:
      break;
  }
  return "VkResult(" + std::to_string(static_cast<int>(r)) + ")";
}

[[noreturn]] void throwVk(const std::string& call, VkResult r) {
  throw DeviceError("vulkan: " + call + " failed: " + resultString(r));
}

void vkCheck(VkResult r, const char* call) {
  if (r != VK_SUCCESS) throwVk(call, r);
}

std::string versionString(uint32_t v) {
  return std::to_string(VK_API_VERSION_MAJOR(v)) + "." + std::to_string(VK_API_VERSION_MINOR(v)) +
         "." + std::to_string(VK_API_VERSION_PATCH(v));
}

// driverVersion is vendor-defined; NVIDIA packs it 10.8.8.6, most others follow VK_MAKE_VERSION.
std::string driverVersionString(uint32_t vendor, uint32_t v) {
  if (vendor == 0x10DE)
    return std::to_string(v >> 22) + "." + std::to_string((v >> 14) & 0xff) + "." +
           std::to_string((v >> 6) & 0xff);
  return versionString(v);
}

std::string hexBytes(const void* data, size_t n) {
  static const char digits[] = "0123456789abcdef";
  std::string s;
  for (size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<const unsigned char*>(data)[i];
    s += digits[c >> 4];
    s += digits[c & 15];
  }
  return s;
}

std::string hex32(uint32_t v) {
  char buf[9];
  std::snprintf(buf, sizeof buf, "%08x", v);
  return buf;
}

constexpr VkDeviceSize roundUp(VkDeviceSize v, VkDeviceSize a) { return (v + a - 1) / a * a; }

// The two-call enumeration idiom, retried when the list grows between the calls.
template <class T, class F>
std::vector<T> enumerate(F&& call, const char* what) {
  for (;;) {
    uint32_t n = 0;
    VkResult r = call(&n, nullptr);
    if (r != VK_SUCCESS) throwVk(what, r);
    std::vector<T> v(n);
    r = call(&n, v.data());
    if (r == VK_INCOMPLETE) continue;
    if (r != VK_SUCCESS) throwVk(what, r);
    v.resize(n);
    return v;
  }
}

bool hasExtension(const std::vector<VkExtensionProperties>& list, const char* name) {
  return std::any_of(list.begin(), list.end(), [&](const VkExtensionProperties& e) {
    return std::strcmp(e.extensionName, name) == 0;
  });
}

// Owns a handle created on a VkDevice and destroys it with `Destroy`.
template <class T, auto Destroy>
class Owned {
 public:
  Owned() = default;
  Owned(VkDevice device, T handle) : device_(device), handle_(handle) {}
  Owned(Owned&& o) noexcept
      : device_(o.device_), handle_(std::exchange(o.handle_, VK_NULL_HANDLE)) {}
  Owned& operator=(Owned&& o) noexcept {
    if (this != &o) {
      reset();
      device_ = o.device_;
      handle_ = std::exchange(o.handle_, VK_NULL_HANDLE);
    }
    return *this;
  }
  ~Owned() { reset(); }
  void reset() {
    if (handle_ != VK_NULL_HANDLE) Destroy(device_, handle_, nullptr);
    handle_ = VK_NULL_HANDLE;
  }
  T get() const { return handle_; }
  explicit operator bool() const { return handle_ != VK_NULL_HANDLE; }

 private:
  VkDevice device_ = VK_NULL_HANDLE;
  T handle_ = VK_NULL_HANDLE;
};

using OwnedBuffer = Owned<VkBuffer, vkDestroyBuffer>;
using OwnedMemory = Owned<VkDeviceMemory, vkFreeMemory>;
using OwnedShaderModule = Owned<VkShaderModule, vkDestroyShaderModule>;
using OwnedSetLayout = Owned<VkDescriptorSetLayout, vkDestroyDescriptorSetLayout>;
using OwnedPipelineLayout = Owned<VkPipelineLayout, vkDestroyPipelineLayout>;
using OwnedPipeline = Owned<VkPipeline, vkDestroyPipeline>;
using OwnedPipelineCache = Owned<VkPipelineCache, vkDestroyPipelineCache>;
using OwnedCommandPool = Owned<VkCommandPool, vkDestroyCommandPool>;
using OwnedDescriptorPool = Owned<VkDescriptorPool, vkDestroyDescriptorPool>;
using OwnedQueryPool = Owned<VkQueryPool, vkDestroyQueryPool>;
using OwnedFence = Owned<VkFence, vkDestroyFence>;

class VulkanCommandList;

// Instance, device and queue. The Device, its buffers and its command lists share it, so that a
// buffer or list released after the Device object still frees itself on a live VkDevice, and
// the VkDevice goes only after the last object made on it.
struct Core {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  PFN_vkDestroyDebugUtilsMessengerEXT destroyMessenger = nullptr;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  uint32_t apiVersion = VK_API_VERSION_1_0;  // what both the instance and the device offer
  VkPhysicalDeviceProperties props{};
  VkPhysicalDeviceMemoryProperties memory{};
  uint32_t timestampValidBits = 0;

  std::mutex queueMu;  // a VkQueue is externally synchronized
  std::atomic<SubmitTicket> lastTicket{0};
  std::mutex inFlightMu;
  std::map<SubmitTicket, VulkanCommandList*> inFlight;  // submitted, not yet waited for

  mutable std::mutex messagesMu;
  std::vector<std::string> messages;

  Core() = default;
  Core(const Core&) = delete;
  Core& operator=(const Core&) = delete;
  ~Core() {
    if (device) {
      vkDeviceWaitIdle(device);
      vkDestroyDevice(device, nullptr);
    }
    if (messenger) destroyMessenger(instance, messenger, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

VKAPI_ATTR VkBool32 VKAPI_CALL onDebugMessage(VkDebugUtilsMessageSeverityFlagBitsEXT severity,
                                              VkDebugUtilsMessageTypeFlagsEXT types,
                                              const VkDebugUtilsMessengerCallbackDataEXT* data,
                                              void* user) {
  auto* core = static_cast<Core*>(user);
  try {
    std::string m =
        (severity & VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT) ? "error" : "warning";
    if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT)
      m += " (validation)";
    else if (types & VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT)
      m += " (performance)";
    else
      m += " (general)";
    m += ": ";
    m += data && data->pMessage ? data->pMessage : "(no text)";
    std::lock_guard lock(core->messagesMu);
    core->messages.push_back(std::move(m));
  } catch (...) {
    // Exceptions must not unwind into the driver; losing one message is the lesser harm.
  }
  return VK_FALSE;
}

VkDebugUtilsMessengerCreateInfoEXT messengerInfo(Core& core) {
  VkDebugUtilsMessengerCreateInfoEXT ci{};
  ci.sType = VK_STRUCTURE_TYPE_DEBUG_UTILS_MESSENGER_CREATE_INFO_EXT;
  ci.messageSeverity = VK_DEBUG_UTILS_MESSAGE_SEVERITY_WARNING_BIT_EXT |
                       VK_DEBUG_UTILS_MESSAGE_SEVERITY_ERROR_BIT_EXT;
  ci.messageType = VK_DEBUG_UTILS_MESSAGE_TYPE_GENERAL_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_VALIDATION_BIT_EXT |
                   VK_DEBUG_UTILS_MESSAGE_TYPE_PERFORMANCE_BIT_EXT;
  ci.pfnUserCallback = onDebugMessage;
  ci.pUserData = &core;
  return ci;
}

void createInstance(Core& core, bool validation) {
  // vkEnumerateInstanceVersion is absent from 1.0 loaders, and a 1.0 driver refuses any
  // higher apiVersion, hence the lookup instead of a direct call.
  uint32_t loaderVersion = VK_API_VERSION_1_0;
  if (auto enumerateVersion = reinterpret_cast<PFN_vkEnumerateInstanceVersion>(
          vkGetInstanceProcAddr(VK_NULL_HANDLE, "vkEnumerateInstanceVersion")))
    if (enumerateVersion(&loaderVersion) != VK_SUCCESS) loaderVersion = VK_API_VERSION_1_0;
  const uint32_t apiVersion = std::min<uint32_t>(
      VK_API_VERSION_1_3, VK_MAKE_API_VERSION(0, VK_API_VERSION_MAJOR(loaderVersion),
                                              VK_API_VERSION_MINOR(loaderVersion), 0));

  const auto extensions = enumerate<VkExtensionProperties>(
      [](uint32_t* n, VkExtensionProperties* p) {
        return vkEnumerateInstanceExtensionProperties(nullptr, n, p);
      },
      "vkEnumerateInstanceExtensionProperties");
  std::vector<const char*> layers, enabled;
  VkInstanceCreateFlags flags = 0;
  if (validation) {
    const auto available = enumerate<VkLayerProperties>(
        [](uint32_t* n, VkLayerProperties* p) { return vkEnumerateInstanceLayerProperties(n, p); },
        "vkEnumerateInstanceLayerProperties");
    if (std::none_of(available.begin(), available.end(), [](const VkLayerProperties& l) {
          return std::strcmp(l.layerName, kValidationLayer) == 0;
        }))
      throw BackendUnavailable(std::string("vulkan: validation requested but ") + kValidationLayer +
                               " is not installed");
    const auto layerExtensions = enumerate<VkExtensionProperties>(
        [](uint32_t* n, VkExtensionProperties* p) {
          return vkEnumerateInstanceExtensionProperties(kValidationLayer, n, p);
        },
        "vkEnumerateInstanceExtensionProperties");
    if (!hasExtension(extensions, VK_EXT_DEBUG_UTILS_EXTENSION_NAME) &&
        !hasExtension(layerExtensions, VK_EXT_DEBUG_UTILS_EXTENSION_NAME))
      throw BackendUnavailable(
          "vulkan: validation requested but VK_EXT_debug_utils is unavailable");
    layers.push_back(kValidationLayer);
    enabled.push_back(VK_EXT_DEBUG_UTILS_EXTENSION_NAME);
  }
  // Without it the loader hides portability drivers such as MoltenVK.
  if (hasExtension(extensions, VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME)) {
    enabled.push_back(VK_KHR_PORTABILITY_ENUMERATION_EXTENSION_NAME);
    flags |= VK_INSTANCE_CREATE_ENUMERATE_PORTABILITY_BIT_KHR;
  }

  VkApplicationInfo app{};
  app.sType = VK_STRUCTURE_TYPE_APPLICATION_INFO;
  app.pApplicationName = "hullgraph";
  app.pEngineName = "hullgraph";
  app.apiVersion = apiVersion;
  // Chained here as well, so that vkCreateInstance and vkDestroyInstance are covered, which
  // the separately created messenger cannot be.
  VkDebugUtilsMessengerCreateInfoEXT mci = messengerInfo(core);
  VkInstanceCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO;
  ci.pNext = validation ? &mci : nullptr;
  ci.flags = flags;
  ci.pApplicationInfo = &app;
  ci.enabledLayerCount = static_cast<uint32_t>(layers.size());
  ci.ppEnabledLayerNames = layers.data();
  ci.enabledExtensionCount = static_cast<uint32_t>(enabled.size());
  ci.ppEnabledExtensionNames = enabled.data();
  VkInstance instance = VK_NULL_HANDLE;
  const VkResult r = vkCreateInstance(&ci, nullptr, &instance);
  if (r != VK_SUCCESS)
    throw BackendUnavailable(
        "vulkan: vkCreateInstance failed: " + resultString(r) +
        (r == VK_ERROR_INCOMPATIBLE_DRIVER ? " (no usable Vulkan driver)" : ""));
  core.instance = instance;
  core.apiVersion = apiVersion;

  if (validation) {
    auto create = reinterpret_cast<PFN_vkCreateDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkCreateDebugUtilsMessengerEXT"));
    core.destroyMessenger = reinterpret_cast<PFN_vkDestroyDebugUtilsMessengerEXT>(
        vkGetInstanceProcAddr(instance, "vkDestroyDebugUtilsMessengerEXT"));
    if (!create || !core.destroyMessenger)
      throw BackendUnavailable("vulkan: VK_EXT_debug_utils enabled but its functions are missing");
    vkCheck(create(instance, &mci, nullptr, &core.messenger), "vkCreateDebugUtilsMessengerEXT");
  }
}

std::string deviceName(VkPhysicalDevice pd) {
  VkPhysicalDeviceProperties p;
  vkGetPhysicalDeviceProperties(pd, &p);
  return p.deviceName;
}

void selectPhysicalDevice(Core& core, const BackendOptions& options) {
  const auto devices = enumerate<VkPhysicalDevice>(
      [&](uint32_t* n, VkPhysicalDevice* p) {
        return vkEnumeratePhysicalDevices(core.instance, n, p);
      },
      "vkEnumeratePhysicalDevices");
  if (devices.empty()) throw BackendUnavailable("vulkan: no physical devices");
  const int index =
      options.vulkanDevice >= 0 ? options.vulkanDevice : envInt("HULLGRAPH_VK_DEVICE", 0);
  if (static_cast<size_t>(index) >= devices.size()) {
    std::string names;
    for (size_t i = 0; i < devices.size(); ++i)
      names += (i ? ", " : "") + std::to_string(i) + ": " + deviceName(devices[i]);
    throw BackendUnavailable("vulkan: device index " + std::to_string(index) +
                             " out of range; available: " + names);
  }
  core.physical = devices[index];
  vkGetPhysicalDeviceProperties(core.physical, &core.props);
  vkGetPhysicalDeviceMemoryProperties(core.physical, &core.memory);
  core.apiVersion = std::min(core.apiVersion, core.props.apiVersion);

  uint32_t familyCount = 0;
  vkGetPhysicalDeviceQueueFamilyProperties(core.physical, &familyCount, nullptr);
  std::vector<VkQueueFamilyProperties> families(familyCount);
  vkGetPhysicalDeviceQueueFamilyProperties(core.physical, &familyCount, families.data());
  for (uint32_t i = 0; i < familyCount; ++i) {
    if (families[i].queueFlags & VK_QUEUE_COMPUTE_BIT) {
      core.queueFamily = i;
      core.timestampValidBits = families[i].timestampValidBits;
      return;
    }
  }
  throw BackendUnavailable(std::string("vulkan: device '") + core.props.deviceName +
                           "' has no compute queue");
}

void createLogicalDevice(Core& core) {
  const auto extensions = enumerate<VkExtensionProperties>(
      [&](uint32_t* n, VkExtensionProperties* p) {
        return vkEnumerateDeviceExtensionProperties(core.physical, nullptr, n, p);
      },
      "vkEnumerateDeviceExtensionProperties");
  std::vector<const char*> enabled;
  // The spec requires enabling it wherever the device exposes it.
  if (hasExtension(extensions, "VK_KHR_portability_subset"))
    enabled.push_back("VK_KHR_portability_subset");

  const float priority = 1.0f;
  VkDeviceQueueCreateInfo qi{};
  qi.sType = VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO;
  qi.queueFamilyIndex = core.queueFamily;
  qi.queueCount = 1;
  qi.pQueuePriorities = &priority;
  VkDeviceCreateInfo ci{};
  ci.sType = VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO;
  ci.queueCreateInfoCount = 1;
  ci.pQueueCreateInfos = &qi;
  ci.enabledExtensionCount = static_cast<uint32_t>(enabled.size());
  ci.ppEnabledExtensionNames = enabled.data();
  VkDevice device = VK_NULL_HANDLE;
  const VkResult r = vkCreateDevice(core.physical, &ci, nullptr, &device);
  if (r != VK_SUCCESS)
    throw BackendUnavailable("vulkan: vkCreateDevice failed on '" +
                             std::string(core.props.deviceName) + "': " + resultString(r));
  core.device = device;
  vkGetDeviceQueue(device, core.queueFamily, 0, &core.queue);
}

DeviceInfo describe(const Core& core) {
  DeviceInfo info;
  info.backend = BackendKind::Vulkan;
  info.deviceName = core.props.deviceName;
  info.api = "Vulkan " + versionString(core.props.apiVersion);
  info.driver = driverVersionString(core.props.vendorID, core.props.driverVersion);
  bool driverProperties = core.apiVersion >= VK_API_VERSION_1_2;
  if (!driverProperties && core.apiVersion >= VK_API_VERSION_1_1) {
    const auto extensions = enumerate<VkExtensionProperties>(
        [&](uint32_t* n, VkExtensionProperties* p) {
          return vkEnumerateDeviceExtensionProperties(core.physical, nullptr, n, p);
        },
        "vkEnumerateDeviceExtensionProperties");
    driverProperties = hasExtension(extensions, VK_KHR_DRIVER_PROPERTIES_EXTENSION_NAME);
  }
  if (driverProperties) {
    VkPhysicalDeviceDriverProperties dp{};
    dp.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_DRIVER_PROPERTIES;
    VkPhysicalDeviceProperties2 p2{};
    p2.sType = VK_STRUCTURE_TYPE_PHYSICAL_DEVICE_PROPERTIES_2;
    p2.pNext = &dp;
    vkGetPhysicalDeviceProperties2(core.physical, &p2);
    if (dp.driverName[0]) {
      info.driver = dp.driverName;
      if (dp.driverInfo[0]) info.driver += std::string(" ") + dp.driverInfo;
    }
  }
  // Vulkan has no portable count of compute units.
  info.computeUnits = 0;
  return info;
}

// A VkBuffer with a dedicated allocation, optionally persistently mapped.
class RawBuffer {
 public:
  RawBuffer(const Core& core, VkDeviceSize size, VkBufferUsageFlags usage,
            VkMemoryPropertyFlags required, VkMemoryPropertyFlags preferred, bool map,
            const std::string& name)
      : size_(size) {
    const std::string what = " for buffer '" + name + "' (" + std::to_string(size) + " bytes)";
    VkBufferCreateInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO;
    bi.size = size;
    bi.usage = usage;
    bi.sharingMode = VK_SHARING_MODE_EXCLUSIVE;
    VkBuffer buffer = VK_NULL_HANDLE;
    if (VkResult r = vkCreateBuffer(core.device, &bi, nullptr, &buffer); r != VK_SUCCESS)
      throwVk("vkCreateBuffer" + what, r);
    buffer_ = OwnedBuffer(core.device, buffer);

    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(core.device, buffer, &req);
    // Types with the preferred flags first; within each group the driver's order, which puts
    // the fastest type first. A type that is full falls through to the next one.
    std::vector<uint32_t> candidates;
    for (VkMemoryPropertyFlags want : {required | preferred, required})
      for (uint32_t i = 0; i < core.memory.memoryTypeCount; ++i)
        if ((req.memoryTypeBits >> i & 1) &&
            (core.memory.memoryTypes[i].propertyFlags & want) == want &&
            std::find(candidates.begin(), candidates.end(), i) == candidates.end())
          candidates.push_back(i);
    if (candidates.empty()) throw DeviceError("vulkan: no suitable memory type" + what);
    VkResult r = VK_ERROR_OUT_OF_DEVICE_MEMORY;
    for (uint32_t type : candidates) {
      VkMemoryAllocateInfo ai{};
      ai.sType = VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO;
      ai.allocationSize = req.size;
      ai.memoryTypeIndex = type;
      VkDeviceMemory memory = VK_NULL_HANDLE;
      r = vkAllocateMemory(core.device, &ai, nullptr, &memory);
      if (r == VK_SUCCESS) {
        memory_ = OwnedMemory(core.device, memory);
        break;
      }
    }
    if (r != VK_SUCCESS) throwVk("vkAllocateMemory" + what, r);
    vkCheck(vkBindBufferMemory(core.device, buffer, memory_.get(), 0), "vkBindBufferMemory");
    if (map) {
      void* p = nullptr;
      vkCheck(vkMapMemory(core.device, memory_.get(), 0, VK_WHOLE_SIZE, 0, &p), "vkMapMemory");
      mapped_ = static_cast<unsigned char*>(p);
    }
  }

  VkBuffer handle() const { return buffer_.get(); }
  VkDeviceSize size() const { return size_; }
  unsigned char* mapped() const { return mapped_; }

 private:
  OwnedMemory memory_;  // declared first so the buffer is destroyed before its memory
  OwnedBuffer buffer_;
  VkDeviceSize size_ = 0;
  unsigned char* mapped_ = nullptr;
};

constexpr VkBufferUsageFlags kKernelBufferUsage =
    VK_BUFFER_USAGE_STORAGE_BUFFER_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT |
    VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_INDIRECT_BUFFER_BIT;
constexpr VkBufferUsageFlags kStagingUsage =
    VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT;
constexpr VkMemoryPropertyFlags kHostMemory =
    VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;

RawBuffer makeStaging(const Core& core, VkDeviceSize bytes, const std::string& name) {
  // Cached memory: reading back from write-combined memory is an order of magnitude slower,
  // while writing into cached memory costs little.
  return RawBuffer(core, bytes, kStagingUsage, kHostMemory, VK_MEMORY_PROPERTY_HOST_CACHED_BIT,
                   true, name);
}

// Staging chunks recycled across command lists. Fresh host memory page-faults on first touch,
// and for a download that touch is the device's copy: on lavapipe a 1 MiB download into new
// staging memory took 2.6 ms of device time.
class StagingPool {
 public:
  // The smallest pooled chunk of at least `bytes`, or none.
  std::optional<RawBuffer> take(VkDeviceSize bytes) {
    std::lock_guard lock(mu_);
    auto best = free_.end();
    for (auto it = free_.begin(); it != free_.end(); ++it)
      if (it->size() >= bytes && (best == free_.end() || it->size() < best->size())) best = it;
    if (best == free_.end()) return std::nullopt;
    RawBuffer b = std::move(*best);
    free_.erase(best);
    pooled_ -= b.size();
    return b;
  }
  // Keeps the chunk unless the pool already holds kMaxPooled bytes.
  void give(RawBuffer b) {
    std::lock_guard lock(mu_);
    if (pooled_ + b.size() > kMaxPooled) return;
    pooled_ += b.size();
    free_.push_back(std::move(b));
  }

 private:
  static constexpr VkDeviceSize kMaxPooled = 256ull << 20;
  std::mutex mu_;
  std::vector<RawBuffer> free_;
  VkDeviceSize pooled_ = 0;
};

class VulkanBuffer final : public Buffer {
 public:
  VulkanBuffer(std::shared_ptr<Core> core, const BufferDesc& desc)
      : Buffer(desc), core_(std::move(core)), raw_(create(*core_, desc)) {
    if (raw_.mapped()) std::memset(raw_.mapped(), 0, raw_.size());
  }

  void* mapped() override { return usage() == BufferUsage::DeviceLocal ? nullptr : raw_.mapped(); }
  const Core* core() const { return core_.get(); }
  VkBuffer handle() const { return raw_.handle(); }
  // The allocation, at least size() rounded up to 4 bytes: what a descriptor can expose.
  VkDeviceSize allocatedSize() const { return raw_.size(); }
  unsigned char* host() const {
    return usage() == BufferUsage::DeviceLocal ? nullptr : raw_.mapped();
  }

 private:
  static RawBuffer create(const Core& core, const BufferDesc& d) {
    // Never empty (Vulkan has no zero-sized buffers) and whole words, so fills and word-sized
    // shader accesses may cover the last bytes.
    const VkDeviceSize bytes = roundUp(std::max<VkDeviceSize>(d.size, 4), 4);
    switch (d.usage) {
      case BufferUsage::DeviceLocal:
        return RawBuffer(core, bytes, kKernelBufferUsage, 0, VK_MEMORY_PROPERTY_DEVICE_LOCAL_BIT,
                         false, d.name);
      case BufferUsage::HostVisible:
        return RawBuffer(core, bytes, kKernelBufferUsage, kHostMemory,
                         VK_MEMORY_PROPERTY_HOST_CACHED_BIT, true, d.name);
      case BufferUsage::Staging:
        return makeStaging(core, bytes, d.name);
    }
    throw std::invalid_argument("buffer '" + d.name + "': unknown usage");
  }

  std::shared_ptr<Core> core_;
  RawBuffer raw_;
};

VulkanBuffer& vulkanBuffer(Buffer& b, const Core& core) {
  auto* vb = dynamic_cast<VulkanBuffer*>(&b);
  if (!vb || vb->core() != &core)
    throw std::invalid_argument("buffer '" + b.name() + "' belongs to another device");
  return *vb;
}

class VulkanKernel final : public Kernel {
 public:
  VulkanKernel(const KernelDesc& d, const Core& core, VkPipelineCache cache)
      : Kernel(d), core_(&core) {
    const std::string prefix = "building kernel '" + d.name + "': ";
    auto check = [&](VkResult r, const char* call) {
      if (r != VK_SUCCESS) throwVk(prefix + call, r);
    };
    const VkPhysicalDeviceLimits& limits = core.props.limits;
    if (d.spirv.empty())
      throw DeviceError("vulkan: kernel '" + d.name +
                        "' has no SPIR-V (glslangValidator was missing when hullgraph was built)");
    if (d.paramBytes % 4 || d.paramBytes > limits.maxPushConstantsSize)
      throw DeviceError(
          "vulkan: " + prefix + "a " + std::to_string(d.paramBytes) +
          "-byte parameter block does not fit push constants (multiple of 4, at most " +
          std::to_string(limits.maxPushConstantsSize) + ")");
    if (d.bufferCount > limits.maxPerStageDescriptorStorageBuffers)
      throw DeviceError("vulkan: " + prefix + std::to_string(d.bufferCount) +
                        " storage buffers exceed the device limit of " +
                        std::to_string(limits.maxPerStageDescriptorStorageBuffers));
    const VkDevice dev = core.device;

    VkShaderModuleCreateInfo mi{};
    mi.sType = VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO;
    mi.codeSize = d.spirv.size_bytes();
    mi.pCode = d.spirv.data();
    VkShaderModule module = VK_NULL_HANDLE;
    check(vkCreateShaderModule(dev, &mi, nullptr, &module), "vkCreateShaderModule");
    // Only pipeline creation needs the module; it goes when this constructor returns.
    const OwnedShaderModule moduleOwner(dev, module);

    if (d.bufferCount > 0) {
      std::vector<VkDescriptorSetLayoutBinding> bindings(d.bufferCount);
      for (uint32_t i = 0; i < d.bufferCount; ++i)
        bindings[i] = {i, VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, 1, VK_SHADER_STAGE_COMPUTE_BIT,
                       nullptr};
      VkDescriptorSetLayoutCreateInfo si{};
      si.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO;
      si.bindingCount = d.bufferCount;
      si.pBindings = bindings.data();
      VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
      check(vkCreateDescriptorSetLayout(dev, &si, nullptr, &setLayout),
            "vkCreateDescriptorSetLayout");
      setLayout_ = OwnedSetLayout(dev, setLayout);
    }

    const VkDescriptorSetLayout setLayout = setLayout_.get();
    const VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, d.paramBytes};
    VkPipelineLayoutCreateInfo li{};
    li.sType = VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO;
    li.setLayoutCount = setLayout ? 1 : 0;
    li.pSetLayouts = setLayout ? &setLayout : nullptr;
    li.pushConstantRangeCount = d.paramBytes ? 1 : 0;
    li.pPushConstantRanges = d.paramBytes ? &range : nullptr;
    VkPipelineLayout layout = VK_NULL_HANDLE;
    check(vkCreatePipelineLayout(dev, &li, nullptr, &layout), "vkCreatePipelineLayout");
    layout_ = OwnedPipelineLayout(dev, layout);

    VkComputePipelineCreateInfo pi{};
    pi.sType = VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO;
    pi.stage.sType = VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO;
    pi.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
    pi.stage.module = module;
    pi.stage.pName = "main";
    pi.layout = layout;
    VkPipeline pipeline = VK_NULL_HANDLE;
    check(vkCreateComputePipelines(dev, cache, 1, &pi, nullptr, &pipeline),
          "vkCreateComputePipelines");
    pipeline_ = OwnedPipeline(dev, pipeline);
  }

  const Core* core() const { return core_; }
  VkPipeline pipeline() const { return pipeline_.get(); }
  VkPipelineLayout layout() const { return layout_.get(); }
  VkDescriptorSetLayout setLayout() const { return setLayout_.get(); }

 private:
  const Core* core_;
  OwnedSetLayout setLayout_;
  OwnedPipelineLayout layout_;
  OwnedPipeline pipeline_;
};

struct StageAccess {
  VkPipelineStageFlags stages = 0;
  VkAccessFlags access = 0;
};

StageAccess translate(AccessMask a, bool source) {
  if (a & ~AccessMask(AccessShaderRead | AccessShaderWrite | AccessIndirectRead |
                      AccessTransferRead | AccessTransferWrite | AccessHostRead | AccessHostWrite))
    throw std::invalid_argument("barrier: unknown access bits in " + std::to_string(a));
  // Nothing to wait for, or nothing waiting: the ends of the pipeline, with no memory access.
  if (a == AccessNone)
    return {source ? VkPipelineStageFlags(VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT)
                   : VkPipelineStageFlags(VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT),
            0};
  StageAccess s;
  auto add = [&](AccessMask bit, VkPipelineStageFlags stage, VkAccessFlags access) {
    if (a & bit) {
      s.stages |= stage;
      s.access |= access;
    }
  };
  add(AccessShaderRead, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT);
  add(AccessShaderWrite, VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_WRITE_BIT);
  add(AccessIndirectRead, VK_PIPELINE_STAGE_DRAW_INDIRECT_BIT, VK_ACCESS_INDIRECT_COMMAND_READ_BIT);
  add(AccessTransferRead, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT);
  add(AccessTransferWrite, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_WRITE_BIT);
  add(AccessHostRead, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_READ_BIT);
  add(AccessHostWrite, VK_PIPELINE_STAGE_HOST_BIT, VK_ACCESS_HOST_WRITE_BIT);
  return s;
}

// Records straight into one primary command buffer. Descriptor sets, timestamp queries and
// staging memory come from pools owned by the list, grown as recording goes, so a list needs
// no sizing up front and recording on several threads needs no shared lock.
class VulkanCommandList final : public CommandList {
 public:
  VulkanCommandList(std::shared_ptr<Core> core, std::shared_ptr<StagingPool> stagingPool)
      : core_(std::move(core)), stagingPool_(std::move(stagingPool)), dev_(core_->device) {
    VkCommandPoolCreateInfo pi{};
    pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pi.flags = VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pi.queueFamilyIndex = core_->queueFamily;
    VkCommandPool pool = VK_NULL_HANDLE;
    vkCheck(vkCreateCommandPool(dev_, &pi, nullptr, &pool), "vkCreateCommandPool");
    pool_ = OwnedCommandPool(dev_, pool);

    VkCommandBufferAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    vkCheck(vkAllocateCommandBuffers(dev_, &ai, &cmd_), "vkAllocateCommandBuffers");

    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence = VK_NULL_HANDLE;
    vkCheck(vkCreateFence(dev_, &fi, nullptr, &fence), "vkCreateFence");
    fence_ = OwnedFence(dev_, fence);

    VkCommandBufferBeginInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkCheck(vkBeginCommandBuffer(cmd_, &bi), "vkBeginCommandBuffer");
  }

  ~VulkanCommandList() override {
    // Freeing the command buffer and staging memory while the GPU still uses them is undefined,
    // so a list dropped without a wait waits here.
    if (state_ == State::Submitted) {
      const VkFence fence = fence_.get();
      vkWaitForFences(dev_, 1, &fence, VK_TRUE, UINT64_MAX);
      std::lock_guard lock(core_->inFlightMu);
      core_->inFlight.erase(ticket_);
    }
    for (StagingChunk& c : staging_) stagingPool_->give(std::move(c.buffer));
  }

  const Core* core() const { return core_.get(); }

  void dispatch(const Kernel& kernel, Groups groups, std::span<Buffer* const> buffers,
                const void* params, size_t paramBytes, std::string_view label) override {
    requireRecording();
    const VulkanKernel& k = vulkanKernel(kernel);
    const auto& max = core_->props.limits.maxComputeWorkGroupCount;
    for (int i = 0; i < 3; ++i)
      if (groups[i] > max[i])
        throw std::invalid_argument(k.desc().name + ": " + std::to_string(groups[i]) +
                                    " workgroups along " + "xyz"[i] +
                                    " exceed the device limit of " + std::to_string(max[i]));
    const VkDescriptorSet set = bind(k, buffers, params, paramBytes);
    beginCommand(label.empty() ? k.desc().name : std::string(label));
    usePipeline(k, set, params);
    vkCmdDispatch(cmd_, groups[0], groups[1], groups[2]);
    endCommand();
  }

  void dispatchIndirect(const Kernel& kernel, Buffer& args, size_t offset,
                        std::span<Buffer* const> buffers, const void* params, size_t paramBytes,
                        std::string_view label) override {
    requireRecording();
    const VulkanKernel& k = vulkanKernel(kernel);
    VulkanBuffer& a = vulkanBuffer(args, *core_);
    checkBufferRange(args, offset, sizeof(IndirectGroups), "dispatchIndirect");
    if (offset % 4) throw std::invalid_argument("dispatchIndirect: offset must be a multiple of 4");
    if (args.usage() == BufferUsage::Staging)
      throw std::invalid_argument("dispatchIndirect: staging buffer '" + args.name() +
                                  "' cannot hold group counts");
    // Counts above maxComputeWorkGroupCount are undefined behaviour in Vulkan; they are only
    // known on the device, so the kernel writing them must respect the limit.
    const VkDescriptorSet set = bind(k, buffers, params, paramBytes);
    beginCommand(label.empty() ? k.desc().name : std::string(label));
    usePipeline(k, set, params);
    vkCmdDispatchIndirect(cmd_, a.handle(), offset);
    endCommand();
  }

  void barrier(std::span<const BufferBarrier> barriers) override {
    requireRecording();
    std::vector<VkBufferMemoryBarrier> vk;
    VkPipelineStageFlags srcStages = 0, dstStages = 0;
    for (const BufferBarrier& b : barriers) {
      if (!b.buffer) throw std::invalid_argument("barrier: null buffer");
      const VulkanBuffer& vb = vulkanBuffer(*b.buffer, *core_);
      const StageAccess src = translate(b.src, true), dst = translate(b.dst, false);
      srcStages |= src.stages;
      dstStages |= dst.stages;
      VkBufferMemoryBarrier m{};
      m.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
      m.srcAccessMask = src.access;
      m.dstAccessMask = dst.access;
      m.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      m.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      m.buffer = vb.handle();
      m.offset = 0;
      m.size = VK_WHOLE_SIZE;
      vk.push_back(m);
    }
    if (vk.empty()) return;
    vkCmdPipelineBarrier(cmd_, srcStages, dstStages, 0, 0, nullptr,
                         static_cast<uint32_t>(vk.size()), vk.data(), 0, nullptr);
  }

  void copy(Buffer& src, size_t srcOffset, Buffer& dst, size_t dstOffset, size_t bytes) override {
    requireRecording();
    VulkanBuffer& s = vulkanBuffer(src, *core_);
    VulkanBuffer& d = vulkanBuffer(dst, *core_);
    checkBufferRange(src, srcOffset, bytes, "copy source");
    checkBufferRange(dst, dstOffset, bytes, "copy destination");
    if (&s == &d && srcOffset < dstOffset + bytes && dstOffset < srcOffset + bytes)
      throw std::invalid_argument("copy: source and destination ranges overlap in buffer '" +
                                  src.name() + "'");
    beginCommand("copy");
    if (bytes) {
      const VkBufferCopy region{srcOffset, dstOffset, bytes};
      vkCmdCopyBuffer(cmd_, s.handle(), d.handle(), 1, &region);
    }
    endCommand();
  }

  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    requireRecording();
    VulkanBuffer& d = vulkanBuffer(dst, *core_);
    checkBufferRange(dst, offset, bytes, "upload");
    if (bytes && !data) throw std::invalid_argument("upload: null data");
    // Host writes before vkQueueSubmit are visible to the device without a barrier.
    Slice slice;
    if (bytes) {
      slice = stage(bytes);
      std::memcpy(slice.data, data, bytes);
    }
    beginCommand("upload");
    if (bytes) {
      const VkBufferCopy region{slice.offset, offset, bytes};
      vkCmdCopyBuffer(cmd_, slice.buffer, d.handle(), 1, &region);
    }
    endCommand();
  }

  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    requireRecording();
    VulkanBuffer& s = vulkanBuffer(src, *core_);
    checkBufferRange(src, offset, bytes, "download");
    if (bytes && !dst) throw std::invalid_argument("download: null destination");
    Slice slice;
    if (bytes) {
      slice = stage(bytes);
      downloads_.reserve(downloads_.size() + 1);
    }
    beginCommand("download");
    if (bytes) {
      const VkBufferCopy region{offset, slice.offset, bytes};
      vkCmdCopyBuffer(cmd_, s.handle(), slice.buffer, 1, &region);
    }
    endCommand();
    if (bytes) {
      VkBufferMemoryBarrier m{};
      m.sType = VK_STRUCTURE_TYPE_BUFFER_MEMORY_BARRIER;
      m.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
      m.dstAccessMask = VK_ACCESS_HOST_READ_BIT;
      m.srcQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      m.dstQueueFamilyIndex = VK_QUEUE_FAMILY_IGNORED;
      m.buffer = slice.buffer;
      m.offset = slice.offset;
      m.size = bytes;
      vkCmdPipelineBarrier(cmd_, VK_PIPELINE_STAGE_TRANSFER_BIT, VK_PIPELINE_STAGE_HOST_BIT, 0, 0,
                           nullptr, 1, &m, 0, nullptr);
      downloads_.push_back({slice.data, dst, bytes});
    }
  }

  void fill(Buffer& dst, size_t offset, size_t bytes, uint32_t value) override {
    requireRecording();
    VulkanBuffer& d = vulkanBuffer(dst, *core_);
    checkFillRange(dst, offset, bytes);
    beginCommand("fill");
    if (bytes) vkCmdFillBuffer(cmd_, d.handle(), offset, bytes, value);
    endCommand();
  }

  std::vector<CommandTiming> timings() const override { return timings_; }

  // Ends recording and submits; the caller validated that the list is ours.
  SubmitTicket submit() {
    if (state_ != State::Recording)
      throw std::logic_error("command list submitted twice; record a new list for each submission");
    // Whatever fails below, this command buffer cannot be submitted again.
    state_ = State::Broken;
    vkCheck(vkEndCommandBuffer(cmd_), "vkEndCommandBuffer");
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd_;
    std::lock_guard queueLock(core_->queueMu);
    vkCheck(vkQueueSubmit(core_->queue, 1, &si, fence_.get()), "vkQueueSubmit");
    ticket_ = core_->lastTicket.load() + 1;
    {
      std::lock_guard lock(core_->inFlightMu);
      core_->inFlight[ticket_] = this;
    }
    core_->lastTicket.store(ticket_);
    state_ = State::Submitted;
    return ticket_;
  }

  void waitForFence() const {
    const VkFence fence = fence_.get();
    vkCheck(vkWaitForFences(dev_, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  }

  // After the fence signalled: hands downloads to their destinations and reads the timestamps.
  void complete() {
    state_ = State::Completed;
    for (const Download& d : downloads_) std::memcpy(d.to, d.from, d.bytes);
    downloads_.clear();
    timings_ = readTimings();
  }

 private:
  enum class State { Recording, Submitted, Completed, Broken };
  struct Timed {
    std::string label;
    VkQueryPool pool = VK_NULL_HANDLE;  // null when the queue has no timestamps
    uint32_t query = 0;                 // start; the end is query + 1
  };
  struct QueryChunk {
    OwnedQueryPool pool;
    uint32_t capacity = 0, used = 0;
  };
  struct StagingChunk {
    RawBuffer buffer;
    VkDeviceSize used = 0;
  };
  struct Slice {
    VkBuffer buffer = VK_NULL_HANDLE;
    VkDeviceSize offset = 0;
    unsigned char* data = nullptr;
  };
  struct Download {
    const unsigned char* from;
    void* to;
    size_t bytes;
  };

  void requireRecording() const {
    if (state_ != State::Recording)
      throw std::logic_error("command list already submitted; record into a new list");
  }

  const VulkanKernel& vulkanKernel(const Kernel& kernel) const {
    auto* k = dynamic_cast<const VulkanKernel*>(&kernel);
    if (!k || k->core() != core_.get())
      throw std::invalid_argument("kernel '" + kernel.desc().name + "' belongs to another device");
    return *k;
  }

  // Validates the bindings like every backend does, then writes them into a fresh set.
  VkDescriptorSet bind(const VulkanKernel& k, std::span<Buffer* const> buffers, const void* params,
                       size_t paramBytes) {
    const KernelDesc& d = k.desc();
    checkDispatchArgs(d, buffers, params, paramBytes);
    const VkDeviceSize maxRange = core_->props.limits.maxStorageBufferRange;
    std::vector<VkDescriptorBufferInfo> infos;
    infos.reserve(buffers.size());
    for (Buffer* b : buffers) {
      const VulkanBuffer& vb = vulkanBuffer(*b, *core_);
      // Binding only a prefix would silently hide the rest of the buffer from the kernel.
      if (vb.allocatedSize() > maxRange)
        throw std::invalid_argument(d.name + ": buffer '" + b->name() + "' of " +
                                    std::to_string(b->size()) +
                                    " bytes exceeds the device's storage buffer range of " +
                                    std::to_string(maxRange) + " bytes");
      infos.push_back({vb.handle(), 0, vb.allocatedSize()});
    }
    if (infos.empty()) return VK_NULL_HANDLE;

    const VkDescriptorSet set = allocateSet(k.setLayout(), d.bufferCount);
    std::vector<VkWriteDescriptorSet> writes(infos.size());
    for (uint32_t i = 0; i < infos.size(); ++i) {
      VkWriteDescriptorSet& w = writes[i];
      w.sType = VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET;
      w.dstSet = set;
      w.dstBinding = i;
      w.descriptorCount = 1;
      w.descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      w.pBufferInfo = &infos[i];
    }
    vkUpdateDescriptorSets(dev_, static_cast<uint32_t>(writes.size()), writes.data(), 0, nullptr);
    return set;
  }

  void usePipeline(const VulkanKernel& k, VkDescriptorSet set, const void* params) {
    if (boundPipeline_ != k.pipeline()) {
      vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, k.pipeline());
      boundPipeline_ = k.pipeline();
    }
    if (set)
      vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, k.layout(), 0, 1, &set, 0,
                              nullptr);
    if (k.desc().paramBytes)
      vkCmdPushConstants(cmd_, k.layout(), VK_SHADER_STAGE_COMPUTE_BIT, 0, k.desc().paramBytes,
                         params);
  }

  // Counts what the current pool has left instead of relying on allocation errors, which
  // Vulkan 1.0 drivers are not required to report.
  VkDescriptorSet allocateSet(VkDescriptorSetLayout layout, uint32_t descriptors) {
    if (setsLeft_ == 0 || descriptorsLeft_ < descriptors) {
      const uint32_t sets = nextPoolSets_;
      nextPoolSets_ = std::min(nextPoolSets_ * 2, 4096u);
      const uint32_t count = std::max(sets * 4, descriptors);
      const VkDescriptorPoolSize size{VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, count};
      VkDescriptorPoolCreateInfo ci{};
      ci.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO;
      ci.maxSets = sets;
      ci.poolSizeCount = 1;
      ci.pPoolSizes = &size;
      VkDescriptorPool pool = VK_NULL_HANDLE;
      vkCheck(vkCreateDescriptorPool(dev_, &ci, nullptr, &pool), "vkCreateDescriptorPool");
      descriptorPools_.emplace_back(dev_, pool);
      setsLeft_ = sets;
      descriptorsLeft_ = count;
    }
    VkDescriptorSetAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO;
    ai.descriptorPool = descriptorPools_.back().get();
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &layout;
    VkDescriptorSet set = VK_NULL_HANDLE;
    vkCheck(vkAllocateDescriptorSets(dev_, &ai, &set), "vkAllocateDescriptorSets");
    --setsLeft_;
    descriptorsLeft_ -= descriptors;
    return set;
  }

  Slice stage(size_t bytes) {
    constexpr VkDeviceSize kAlign = 16, kFirstChunk = 256 << 10, kMaxChunk = 64 << 20;
    if (staging_.empty() || staging_.back().buffer.size() - staging_.back().used < bytes) {
      VkDeviceSize size =
          staging_.empty() ? kFirstChunk : std::min(staging_.back().buffer.size() * 2, kMaxChunk);
      size = std::max(size, roundUp(bytes, kAlign));
      std::optional<RawBuffer> pooled = stagingPool_->take(size);
      staging_.push_back(
          {pooled ? std::move(*pooled) : makeStaging(*core_, size, "command list staging"), 0});
    }
    StagingChunk& c = staging_.back();
    const VkDeviceSize offset = c.used;
    c.used = std::min(roundUp(offset + bytes, kAlign), c.buffer.size());
    return {c.buffer.handle(), offset, c.buffer.mapped() + offset};
  }

  std::pair<VkQueryPool, uint32_t> allocateQueries() {
    if (queries_.empty() || queries_.back().used == queries_.back().capacity) {
      const uint32_t capacity =
          queries_.empty() ? 64 : std::min(queries_.back().capacity * 2, 4096u);
      VkQueryPoolCreateInfo ci{};
      ci.sType = VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO;
      ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
      ci.queryCount = capacity;
      VkQueryPool pool = VK_NULL_HANDLE;
      vkCheck(vkCreateQueryPool(dev_, &ci, nullptr, &pool), "vkCreateQueryPool");
      queries_.push_back({OwnedQueryPool(dev_, pool), capacity, 0});
      // Queries must be reset before their first write; doing it in the command buffer avoids
      // needing hostQueryReset.
      vkCmdResetQueryPool(cmd_, pool, 0, capacity);
    }
    QueryChunk& c = queries_.back();
    const uint32_t q = c.used;
    c.used += 2;
    return {c.pool.get(), q};
  }

  // Everything that can fail happens before this, so a command is recorded whole or not at all.
  void beginCommand(std::string label) {
    Timed t{std::move(label), VK_NULL_HANDLE, 0};
    if (core_->timestampValidBits) std::tie(t.pool, t.query) = allocateQueries();
    timed_.push_back(std::move(t));
    if (timed_.back().pool)
      vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT, timed_.back().pool,
                          timed_.back().query);
  }

  void endCommand() {
    const Timed& t = timed_.back();
    if (t.pool)
      vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, t.pool, t.query + 1);
    ++commands_;
  }

  std::vector<CommandTiming> readTimings() const {
    std::vector<CommandTiming> out;
    out.reserve(timed_.size());
    if (!core_->timestampValidBits || timed_.empty()) {
      for (const Timed& t : timed_) out.push_back({t.label, 0, 0});
      return out;
    }
    // Queries were handed out in recording order across the chunks: command i owns 2i, 2i+1.
    std::vector<uint64_t> raw;
    raw.reserve(timed_.size() * 2);
    for (const QueryChunk& c : queries_) {
      const size_t base = raw.size();
      raw.resize(base + c.used);
      vkCheck(vkGetQueryPoolResults(dev_, c.pool.get(), 0, c.used, c.used * sizeof(uint64_t),
                                    raw.data() + base, sizeof(uint64_t),
                                    VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT),
              "vkGetQueryPoolResults");
    }
    const uint32_t bits = core_->timestampValidBits;
    const uint64_t mask = bits >= 64 ? ~uint64_t(0) : (uint64_t(1) << bits) - 1;
    const double period = core_->props.limits.timestampPeriod;
    const uint64_t t0 = raw[0] & mask;
    // Differences modulo the counter width survive a wrap; a "negative" one means a command
    // that overlapped the first and started before it, which is clamped to the start.
    auto since = [&](uint64_t v) {
      const uint64_t d = ((v & mask) - t0) & mask;
      return d > mask / 2 ? 0.0 : static_cast<double>(d) * period;
    };
    for (size_t i = 0; i < timed_.size(); ++i) {
      const double start = since(raw[2 * i]), end = since(raw[2 * i + 1]);
      out.push_back({timed_[i].label, start, std::max(start, end)});
    }
    return out;
  }

  std::shared_ptr<Core> core_;  // first, so everything below is destroyed while the device lives
  std::shared_ptr<StagingPool> stagingPool_;
  VkDevice dev_;
  OwnedCommandPool pool_;
  VkCommandBuffer cmd_ = VK_NULL_HANDLE;  // freed with pool_
  OwnedFence fence_;
  std::vector<OwnedDescriptorPool> descriptorPools_;
  uint32_t setsLeft_ = 0, descriptorsLeft_ = 0, nextPoolSets_ = 32;
  std::vector<QueryChunk> queries_;
  std::vector<StagingChunk> staging_;
  std::vector<Timed> timed_;
  std::vector<Download> downloads_;
  std::vector<CommandTiming> timings_;
  VkPipeline boundPipeline_ = VK_NULL_HANDLE;
  State state_ = State::Recording;
  SubmitTicket ticket_ = 0;
};

bool cacheHeaderMatches(const std::vector<unsigned char>& data,
                        const VkPhysicalDeviceProperties& p) {
  VkPipelineCacheHeaderVersionOne h;
  if (data.size() < sizeof h) return false;
  std::memcpy(&h, data.data(), sizeof h);
  return h.headerSize >= sizeof h && h.headerSize <= data.size() &&
         h.headerVersion == VK_PIPELINE_CACHE_HEADER_VERSION_ONE && h.vendorID == p.vendorID &&
         h.deviceID == p.deviceID &&
         std::memcmp(h.pipelineCacheUUID, p.pipelineCacheUUID, VK_UUID_SIZE) == 0;
}

class VulkanDevice final : public Device {
 public:
  explicit VulkanDevice(const BackendOptions& options) : core_(std::make_shared<Core>()) {
    const bool validation = options.vulkanValidation || envInt("HULLGRAPH_VK_VALIDATION", 0) != 0;
    try {
      createInstance(*core_, validation);
      selectPhysicalDevice(*core_, options);
      createLogicalDevice(*core_);
      info_ = describe(*core_);
      createPipelineCache();
      createOneShotResources();
    } catch (const DeviceError& e) {
      // A failing driver call while setting up means the backend cannot run here.
      throw BackendUnavailable(e.what());
    }
  }

  ~VulkanDevice() override {
    {
      std::lock_guard lock(core_->queueMu);
      vkQueueWaitIdle(core_->queue);
    }
    savePipelineCache();
    // Members then go in reverse order: kernels, one-shot resources, the pipeline cache, and
    // the core last, with the device, messenger and instance (unless buffers or lists remain).
  }

  const DeviceInfo& info() const override { return info_; }

  BufferPtr createBuffer(const BufferDesc& desc) override {
    auto b = std::make_shared<VulkanBuffer>(core_, desc);
    // Zeroed like the other backends' buffers, so results never depend on stale memory.
    if (desc.usage == BufferUsage::DeviceLocal)
      oneShot([&](VkCommandBuffer cmd) { vkCmdFillBuffer(cmd, b->handle(), 0, VK_WHOLE_SIZE, 0); });
    return b;
  }

  void upload(Buffer& dst, size_t offset, const void* data, size_t bytes) override {
    VulkanBuffer& d = vulkanBuffer(dst, *core_);
    checkBufferRange(dst, offset, bytes, "upload");
    if (!bytes) return;
    if (!data) throw std::invalid_argument("upload: null data");
    if (unsigned char* p = d.host()) {
      std::memcpy(p + offset, data, bytes);
      return;
    }
    RawBuffer staging = stagingFor(bytes, "upload staging");
    std::memcpy(staging.mapped(), data, bytes);
    oneShot([&](VkCommandBuffer cmd) {
      const VkBufferCopy region{0, offset, bytes};
      vkCmdCopyBuffer(cmd, staging.handle(), d.handle(), 1, &region);
    });
    stagingPool_->give(std::move(staging));
  }

  RawBuffer stagingFor(size_t bytes, const char* name) {
    std::optional<RawBuffer> pooled = stagingPool_->take(bytes);
    return pooled ? std::move(*pooled) : makeStaging(*core_, bytes, name);
  }

  void download(Buffer& src, size_t offset, void* dst, size_t bytes) override {
    VulkanBuffer& s = vulkanBuffer(src, *core_);
    checkBufferRange(src, offset, bytes, "download");
    if (!bytes) return;
    if (!dst) throw std::invalid_argument("download: null destination");
    if (const unsigned char* p = s.host()) {
      std::memcpy(dst, p + offset, bytes);
      return;
    }
    RawBuffer staging = stagingFor(bytes, "download staging");
    oneShot([&](VkCommandBuffer cmd) {
      const VkBufferCopy region{offset, 0, bytes};
      vkCmdCopyBuffer(cmd, s.handle(), staging.handle(), 1, &region);
    });
    std::memcpy(dst, staging.mapped(), bytes);
    stagingPool_->give(std::move(staging));
  }

  const Kernel& kernel(std::string_view name) override {
    std::lock_guard lock(kernelsMu_);
    if (auto it = kernels_.find(name); it != kernels_.end()) return *it->second;
    const KernelDesc& d = KernelRegistry::global().get(name);
    auto k = std::make_unique<VulkanKernel>(d, *core_, pipelineCache_.get());
    return *kernels_.emplace(d.name, std::move(k)).first->second;
  }

  std::unique_ptr<CommandList> createCommandList() override {
    return std::make_unique<VulkanCommandList>(core_, stagingPool_);
  }

  SubmitTicket submit(CommandList& list) override {
    auto* vl = dynamic_cast<VulkanCommandList*>(&list);
    if (!vl || vl->core() != core_.get())
      throw std::invalid_argument("command list belongs to another device");
    return vl->submit();
  }

  void wait(SubmitTicket ticket) override {
    if (ticket == 0 || ticket > core_->lastTicket.load())
      throw std::invalid_argument("wait: ticket " + std::to_string(ticket) + " was never issued");
    VulkanCommandList* list = nullptr;
    {
      std::lock_guard lock(core_->inFlightMu);
      auto it = core_->inFlight.find(ticket);
      if (it == core_->inFlight.end()) return;  // waited for already
      list = it->second;
    }
    // Outside the lock, so that waits on other tickets and submissions proceed meanwhile.
    list->waitForFence();
    std::lock_guard lock(core_->inFlightMu);
    auto it = core_->inFlight.find(ticket);
    if (it == core_->inFlight.end()) return;  // another thread's wait completed it
    core_->inFlight.erase(it);
    list->complete();
  }

  bool nativeIndirectDispatch() const override { return true; }

  std::vector<std::string> debugMessages() const override {
    std::lock_guard lock(core_->messagesMu);
    return core_->messages;
  }

 private:
  void createPipelineCache() {
    const VkPhysicalDeviceProperties& p = core_->props;
    // Everything that makes a cache blob unusable by another driver or device is in the name.
    const std::string key = hex32(p.vendorID) + "-" + hex32(p.deviceID) + "-" +
                            hex32(p.driverVersion) + "-" +
                            hexBytes(p.pipelineCacheUUID, VK_UUID_SIZE);
    try {
      cachePath_ = cacheDir("vulkan") / ("pipelines-" + key + ".hgc");
    } catch (const std::exception&) {
      cachePath_.clear();  // no usable cache folder: build pipelines from scratch every time
    }
    if (!cachePath_.empty()) {
      // Checked here as well as by the driver: a truncated or foreign file must not reach a
      // driver that trusts its input.
      if (auto bytes = readCacheEntry(cachePath_); bytes && cacheHeaderMatches(*bytes, p))
        loadedCache_ = std::move(*bytes);
    }
    VkPipelineCacheCreateInfo ci{};
    ci.sType = VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO;
    ci.initialDataSize = loadedCache_.size();
    ci.pInitialData = loadedCache_.empty() ? nullptr : loadedCache_.data();
    VkPipelineCache cache = VK_NULL_HANDLE;
    VkResult r = vkCreatePipelineCache(core_->device, &ci, nullptr, &cache);
    if (r != VK_SUCCESS && !loadedCache_.empty()) {
      loadedCache_.clear();
      ci.initialDataSize = 0;
      ci.pInitialData = nullptr;
      r = vkCreatePipelineCache(core_->device, &ci, nullptr, &cache);
    }
    vkCheck(r, "vkCreatePipelineCache");
    pipelineCache_ = OwnedPipelineCache(core_->device, cache);
  }

  void savePipelineCache() noexcept {
    if (cachePath_.empty() || !pipelineCache_) return;
    try {
      size_t n = 0;
      if (vkGetPipelineCacheData(core_->device, pipelineCache_.get(), &n, nullptr) != VK_SUCCESS ||
          n == 0)
        return;
      std::vector<unsigned char> data(n);
      if (vkGetPipelineCacheData(core_->device, pipelineCache_.get(), &n, data.data()) !=
          VK_SUCCESS)
        return;
      data.resize(n);
      if (data != loadedCache_) writeCacheEntry(cachePath_, data);
    } catch (...) {
      // The cache only saves time; failing to write it must not fail teardown.
    }
  }

  void createOneShotResources() {
    VkCommandPoolCreateInfo pi{};
    pi.sType = VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO;
    pi.flags =
        VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT | VK_COMMAND_POOL_CREATE_TRANSIENT_BIT;
    pi.queueFamilyIndex = core_->queueFamily;
    VkCommandPool pool = VK_NULL_HANDLE;
    vkCheck(vkCreateCommandPool(core_->device, &pi, nullptr, &pool), "vkCreateCommandPool");
    oneShotPool_ = OwnedCommandPool(core_->device, pool);
    VkCommandBufferAllocateInfo ai{};
    ai.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO;
    ai.commandPool = pool;
    ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
    ai.commandBufferCount = 1;
    vkCheck(vkAllocateCommandBuffers(core_->device, &ai, &oneShotCmd_), "vkAllocateCommandBuffers");
    VkFenceCreateInfo fi{};
    fi.sType = VK_STRUCTURE_TYPE_FENCE_CREATE_INFO;
    VkFence fence = VK_NULL_HANDLE;
    vkCheck(vkCreateFence(core_->device, &fi, nullptr, &fence), "vkCreateFence");
    oneShotFence_ = OwnedFence(core_->device, fence);
  }

  // Runs transfer commands outside any list and waits for them. The caller cannot place
  // barriers around these, so they are fenced on both sides: after everything submitted
  // before, and visible to everything submitted after and to the host.
  void oneShot(const std::function<void(VkCommandBuffer)>& record) {
    std::lock_guard lock(oneShotMu_);
    const VkCommandBuffer cmd = oneShotCmd_;
    VkCommandBufferBeginInfo bi{};
    bi.sType = VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO;
    bi.flags = VK_COMMAND_BUFFER_USAGE_ONE_TIME_SUBMIT_BIT;
    vkCheck(vkBeginCommandBuffer(cmd, &bi), "vkBeginCommandBuffer");
    VkMemoryBarrier before{};
    before.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    before.srcAccessMask = VK_ACCESS_MEMORY_WRITE_BIT;
    before.dstAccessMask = VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_ALL_COMMANDS_BIT, VK_PIPELINE_STAGE_TRANSFER_BIT, 0,
                         1, &before, 0, nullptr, 0, nullptr);
    record(cmd);
    VkMemoryBarrier after{};
    after.sType = VK_STRUCTURE_TYPE_MEMORY_BARRIER;
    after.srcAccessMask = VK_ACCESS_TRANSFER_WRITE_BIT;
    after.dstAccessMask =
        VK_ACCESS_MEMORY_READ_BIT | VK_ACCESS_MEMORY_WRITE_BIT | VK_ACCESS_HOST_READ_BIT;
    vkCmdPipelineBarrier(cmd, VK_PIPELINE_STAGE_TRANSFER_BIT,
                         VK_PIPELINE_STAGE_ALL_COMMANDS_BIT | VK_PIPELINE_STAGE_HOST_BIT, 0, 1,
                         &after, 0, nullptr, 0, nullptr);
    vkCheck(vkEndCommandBuffer(cmd), "vkEndCommandBuffer");

    const VkFence fence = oneShotFence_.get();
    vkCheck(vkResetFences(core_->device, 1, &fence), "vkResetFences");
    VkSubmitInfo si{};
    si.sType = VK_STRUCTURE_TYPE_SUBMIT_INFO;
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    {
      std::lock_guard queueLock(core_->queueMu);
      vkCheck(vkQueueSubmit(core_->queue, 1, &si, fence), "vkQueueSubmit");
    }
    vkCheck(vkWaitForFences(core_->device, 1, &fence, VK_TRUE, UINT64_MAX), "vkWaitForFences");
  }

  std::shared_ptr<Core> core_;  // first, so it outlives every member below
  std::shared_ptr<StagingPool> stagingPool_ = std::make_shared<StagingPool>();
  DeviceInfo info_;
  std::filesystem::path cachePath_;
  std::vector<unsigned char> loadedCache_;
  OwnedPipelineCache pipelineCache_;
  std::mutex oneShotMu_;
  OwnedCommandPool oneShotPool_;
  VkCommandBuffer oneShotCmd_ = VK_NULL_HANDLE;  // freed with oneShotPool_
  OwnedFence oneShotFence_;
  std::mutex kernelsMu_;
  std::map<std::string, std::unique_ptr<VulkanKernel>, std::less<>> kernels_;
};

}  // namespace

std::unique_ptr<Device> createVulkanDevice(const BackendOptions& options) {
  return std::make_unique<VulkanDevice>(options);
}

}  // namespace hg

// The module's entry points, found by createDevice() with dlsym.
HG_BACKEND_MODULE(vulkan, hg::createVulkanDevice)
