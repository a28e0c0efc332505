#pragma once
// The OpenCL backend (OpenCL 1.2 API, so that it runs on any driver).
//
// Queue and ordering. One command queue per device, out of order where the device allows it.
// Nothing orders two commands of a list but barrier(): every command waits on the events of the
// commands that touched its buffers before the last barrier covering them, so commands that no
// barrier separates may run concurrently. Separate submissions are not ordered either; a list
// that consumes another's results must be submitted after waiting on it. Lists are one-shot:
// submitting one twice throws std::logic_error. Device::upload/download block and see the
// results of every submission that was waited on.
//
// Host-visible memory. HostVisible and Staging buffers live in host memory the backend owns
// (CL_MEM_USE_HOST_PTR) and mapped() returns it. Between submissions that memory is the
// authoritative copy: a submission pushes it to the device before its first command on the
// buffer and pulls it back after its last one (map/unmap pairs, free where the device works
// in host memory, as PoCL and integrated GPUs do). Hence the rule: host writes through mapped()
// are seen by commands submitted afterwards, results are seen through mapped() after wait(),
// and the host must not touch the memory of a buffer that a submission still in flight uses.
//
// Buffers start zeroed, like on the CPU backend. Indirect dispatch reads the group counts back
// to the host when the submission is enqueued (nativeIndirectDispatch() is false), so submit()
// blocks until the commands producing them have run.
//
// Programs. One program per kernel family, built on the first kernel() of that family with
// "-cl-std=CL1.2"; the device binary is cached under cacheDir("opencl"), keyed by the source,
// the options and the platform/device/driver versions, and an unusable cache file is rebuilt.
#include <memory>
#include <string>

#include "backends/backends.h"

namespace hg {

// Throws BackendUnavailable with the reason when no usable device exists.
std::unique_ptr<Device> createOpenCLDevice(const BackendOptions& options);

// How this device obtained its programs so far (tests use it to see the binary cache work).
struct OpenCLProgramStats {
  int builtFromSource = 0;
  int loadedFromCache = 0;
};
// Both throw std::invalid_argument when `device` is not an OpenCL device.
OpenCLProgramStats openclProgramStats(Device& device);
bool openclOutOfOrderQueue(Device& device);

// Builds `source` as a program of a family named "test" through the same path as the kernels
// (binary cache included) and throws DeviceError with the compiler's log when that fails.
void openclCompileForTest(Device& device, const std::string& source);

}  // namespace hg
