#include "engine/device.h"

#include <stdexcept>

namespace hg {

std::string_view backendName(BackendKind kind) {
  switch (kind) {
    case BackendKind::Cpu: return "cpu";
    case BackendKind::Vulkan: return "vulkan";
    case BackendKind::OpenCL: return "opencl";
  }
  return "?";
}

std::string accessString(AccessMask a) {
  static const std::pair<AccessMask, const char*> names[] = {
      {AccessShaderRead, "shader-read"},     {AccessShaderWrite, "shader-write"},
      {AccessIndirectRead, "indirect-read"}, {AccessTransferRead, "transfer-read"},
      {AccessTransferWrite, "transfer-write"}, {AccessHostRead, "host-read"},
      {AccessHostWrite, "host-write"}};
  std::string s;
  for (auto [bit, name] : names)
    if (a & bit) {
      if (!s.empty()) s += '|';
      s += name;
    }
  return s.empty() ? "none" : s;
}

void checkDispatchArgs(const KernelDesc& d, std::span<Buffer* const> buffers, const void* params,
                       size_t paramBytes) {
  if (buffers.size() != d.bufferCount)
    throw std::invalid_argument(d.name + ": expects " + std::to_string(d.bufferCount) +
                                " buffers, got " + std::to_string(buffers.size()));
  if (paramBytes != d.paramBytes)
    throw std::invalid_argument(d.name + ": expects a " + std::to_string(d.paramBytes) +
                                "-byte parameter block, got " + std::to_string(paramBytes));
  if (paramBytes && !params) throw std::invalid_argument(d.name + ": null parameter block");
  for (Buffer* b : buffers) {
    if (!b) throw std::invalid_argument(d.name + ": null buffer bound");
    if (b->usage() == BufferUsage::Staging)
      throw std::invalid_argument(d.name + ": staging buffer '" + b->name() +
                                  "' bound to a kernel");
  }
}

void checkBufferRange(const Buffer& b, size_t offset, size_t bytes, const char* what) {
  if (offset > b.size() || bytes > b.size() - offset)
    throw std::out_of_range(std::string(what) + ": range [" + std::to_string(offset) + ", +" +
                            std::to_string(bytes) + ") outside buffer '" + b.name() + "' of " +
                            std::to_string(b.size()) + " bytes");
}

void checkFillRange(const Buffer& b, size_t offset, size_t bytes) {
  if (offset % 4 || bytes % 4)
    throw std::invalid_argument("fill: offset and size must be multiples of 4");
  checkBufferRange(b, offset, bytes, "fill");
}

}  // namespace hg
