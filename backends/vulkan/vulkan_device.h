#pragma once
// The Vulkan compute backend: one compute queue of one physical device, a pipeline per kernel
// built from the registry's SPIR-V (backed by an on-disk VkPipelineCache), timestamp queries
// around every command, and the Khronos validation layer on request.
#include <memory>

#include "backends/backends.h"

namespace hg {
// Throws BackendUnavailable with the reason when no usable device exists.
std::unique_ptr<Device> createVulkanDevice(const BackendOptions& options);
}  // namespace hg
