#include "backends/opencl/opencl_device.h"
#include "engine/error.h"
namespace hg {
std::unique_ptr<Device> createOpenCLDevice(const BackendOptions&) {
  throw BackendUnavailable("opencl: backend under construction");
}
}  // namespace hg
