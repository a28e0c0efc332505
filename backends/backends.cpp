#include "backends/backends.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>

#include <dlfcn.h>

#include <filesystem>

#include "backends/backend_module.h"
#include "backends/cpu/cpu_device.h"
#include "engine/error.h"

namespace hg {
namespace {

// The folder of the library holding this function: the GPU backend modules sit beside it.
std::filesystem::path moduleFolder() {
  if (const char* d = std::getenv("HULLGRAPH_BACKEND_DIR"); d && *d) return d;
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&moduleFolder), &info) && info.dli_fname)
    return std::filesystem::path(info.dli_fname).parent_path();
  return {};
}

// Loads libhg_backend_<name>.so and calls its hg_create_<name>_device. The module links the
// Vulkan or OpenCL loader; when that library is missing, dlopen says so and the backend is
// reported unavailable instead of the whole program failing to start. Modules stay loaded.
[[maybe_unused]] std::unique_ptr<Device> createModuleDevice(const std::string& name,
                                                            const BackendOptions& options) {
  const std::filesystem::path path = moduleFolder() / ("libhg_backend_" + name + ".so");
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!handle) {
    const char* err = dlerror();
    throw BackendUnavailable(name + ": cannot load the backend module: " +
                             (err ? err : path.string()));
  }
  using VersionFn = uint32_t (*)();
  auto version = reinterpret_cast<VersionFn>(dlsym(handle, "hg_backend_abi_version"));
  if (!version)
    throw BackendUnavailable(name + ": " + path.string() +
                             " is a stale module (no hg_backend_abi_version); rebuild hullgraph");
  if (const uint32_t v = version(); v != HG_BACKEND_ABI_VERSION)
    throw BackendUnavailable(name + ": " + path.string() + " was built for backend ABI " + std::to_string(v) +
                             ", this program needs " + std::to_string(HG_BACKEND_ABI_VERSION) +
                             "; rebuild hullgraph");
  using CreateFn = Device* (*)(const BackendOptions*);
  const std::string symbol = "hg_create_" + name + "_device";
  auto create = reinterpret_cast<CreateFn>(dlsym(handle, symbol.c_str()));
  if (!create) throw BackendUnavailable(name + ": " + path.string() + " has no " + symbol);
  return std::unique_ptr<Device>(create(&options));
}

}  // namespace

std::unique_ptr<Device> createDevice(BackendKind kind, const BackendOptions& options) {
  switch (kind) {
    case BackendKind::Cpu:
      return createCpuDevice(options);
    case BackendKind::Vulkan:
#if HG_HAVE_VULKAN
      return createModuleDevice("vulkan", options);
#else
      throw BackendUnavailable("vulkan: not built in (Vulkan SDK or glslangValidator missing at configure time)");
#endif
    case BackendKind::OpenCL:
#if HG_HAVE_OPENCL
      return createModuleDevice("opencl", options);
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
