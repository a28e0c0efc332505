#pragma once
// Error types shared by every layer. The CLI maps UsageError/InputError to exit code 2.
#include <stdexcept>
#include <string>

namespace hg {

// Something the caller did wrong: a bad argument, a malformed file, a wrong size.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A backend that cannot run on this machine (no driver, no device, missing layer).
class BackendUnavailable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A frame graph that cannot be compiled or a pass that broke its declared contract.
class GraphError : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// A driver call failed or a kernel failed to build.
class DeviceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace hg
