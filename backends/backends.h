#pragma once
// Creating devices by backend, and probing which backends this machine can run.
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/device.h"

namespace hg {

struct BackendOptions {
  // cpu: worker threads; 0 = one per hardware thread.
  unsigned cpuThreads = 0;
  // vulkan: physical device index; -1 = $HULLGRAPH_VK_DEVICE, else the first device.
  int vulkanDevice = -1;
  // vulkan: enable VK_LAYER_KHRONOS_validation and record every message it sends; also on
  // when $HULLGRAPH_VK_VALIDATION=1. Creation fails if the layer is requested but missing.
  bool vulkanValidation = false;
  // opencl: platform and device index; -1 = $HULLGRAPH_CL_PLATFORM / $HULLGRAPH_CL_DEVICE,
  // else the first platform that has a device, and its first device.
  int openclPlatform = -1;
  int openclDevice = -1;
};

// Throws BackendUnavailable with the reason when the backend cannot run here (not built in,
// no driver, no device, validation requested but absent).
std::unique_ptr<Device> createDevice(BackendKind kind, const BackendOptions& options = {});

struct BackendProbe {
  BackendKind kind;
  bool available = false;
  std::string reason;  // why not, when unavailable
  DeviceInfo info;     // when available
};
std::vector<BackendProbe> probeBackends(const BackendOptions& options = {});

constexpr BackendKind kAllBackends[] = {BackendKind::Cpu, BackendKind::Vulkan,
                                        BackendKind::OpenCL};
// "cpu" | "vulkan" | "opencl" (case-insensitive); throws InputError listing the choices.
BackendKind parseBackend(std::string_view name);

// Environment variable as an int, or `fallback` when unset/empty; InputError when malformed.
int envInt(const char* name, int fallback);

}  // namespace hg
