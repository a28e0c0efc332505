#pragma once
// The CPU backend: runs each kernel's CPU implementation (cpuFast where a family has one, else
// the reference), splitting every dispatch's workgroups over a pool of threads.
#include <memory>

#include "backends/backends.h"

namespace hg {
std::unique_ptr<Device> createCpuDevice(const BackendOptions& options);
}  // namespace hg
