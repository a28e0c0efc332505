#include "engine/device.h"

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

}  // namespace hg
