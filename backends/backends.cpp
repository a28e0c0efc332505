#include "backends/backends.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include "backends/cpu/cpu_device.h"
#include "engine/error.h"
#if HG_HAVE_VULKAN
#include "backends/vulkan/vulkan_device.h"
#endif
#if HG_HAVE_OPENCL
#include "backends/opencl/opencl_device.h"
#endif

namespace hg {

std::unique_ptr<Device> createDevice(BackendKind kind, const BackendOptions& options) {
  switch (kind) {
    case BackendKind::Cpu:
      return createCpuDevice(options);
    case BackendKind::Vulkan:
#if HG_HAVE_VULKAN
      return createVulkanDevice(options);
#else
      throw BackendUnavailable("vulkan: not built in (Vulkan SDK or glslangValidator missing at configure time)");
#endif
    case BackendKind::OpenCL:
#if HG_HAVE_OPENCL
      return createOpenCLDevice(options);
#else
      throw BackendUnavailable("opencl: not built in (OpenCL headers/loader missing at configure time)");
#endif
  }
  throw BackendUnavailable("unknown backend");
}

std::vector<BackendProbe> probeBackends(const BackendOptions& options) {
  std::vector<BackendProbe> out;
  for (BackendKind kind : kAllBackends) {
    BackendProbe p{kind, false, {}, {}};
    try {
      auto dev = createDevice(kind, options);
      p.available = true;
      p.info = dev->info();
    } catch (const std::exception& e) {
      p.reason = e.what();
    }
    out.push_back(std::move(p));
  }
  return out;
}

BackendKind parseBackend(std::string_view name) {
  std::string n(name);
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  for (BackendKind kind : kAllBackends)
    if (n == backendName(kind)) return kind;
  throw InputError("unknown backend '" + std::string(name) + "' (choose cpu, vulkan or opencl)");
}

int envInt(const char* name, int fallback) {
  const char* v = std::getenv(name);
  if (!v || !*v) return fallback;
  char* end = nullptr;
  long x = std::strtol(v, &end, 10);
  if (*end != '\0' || x < 0 || x > 1 << 20)
    throw InputError(std::string("environment variable ") + name + "='" + v +
                     "' is not a non-negative integer");
  return static_cast<int>(x);
}

}  // namespace hg
