#include "backends/vulkan/vulkan_device.h"
#include "engine/error.h"
namespace hg {
std::unique_ptr<Device> createVulkanDevice(const BackendOptions&) {
  throw BackendUnavailable("vulkan: backend under construction");
}
}  // namespace hg
