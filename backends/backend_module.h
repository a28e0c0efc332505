#pragma once
// The entry points a run-time loaded backend module exports. createDevice() checks the ABI
// version before it calls anything else: a module built against another Device interface (a
// stale build folder, a module copied from another version) is refused with a clear error
// instead of crashing in a virtual call that does not exist.
#include <cstdint>

#include "backends/backends.h"

// Bump whenever Device, Buffer, CommandList, Kernel, KernelDesc or BackendOptions change layout
// or virtual functions.
#define HG_BACKEND_ABI_VERSION 2u

// Defines the module's two exported functions: hg_backend_abi_version() and
// hg_create_<name>_device(options), which returns a new device or throws.
#define HG_BACKEND_MODULE(name, create)                                                     \
  extern "C" __attribute__((visibility("default"))) uint32_t hg_backend_abi_version() {     \
    return HG_BACKEND_ABI_VERSION;                                                          \
  }                                                                                         \
  extern "C" __attribute__((visibility("default"))) hg::Device* hg_create_##name##_device( \
      const hg::BackendOptions* options) {                                                  \
    return create(*options).release();                                                     \
  }
