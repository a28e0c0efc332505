#pragma once
#include <memory>

#include "backends/backends.h"

namespace hg {
// Throws BackendUnavailable with the reason when no usable device exists.
std::unique_ptr<Device> createVulkanDevice(const BackendOptions& options);
}  // namespace hg
