#pragma once
// Shared helpers of the test programs: devices per backend, skipped when the backend is absent
// (or failed when $HULLGRAPH_REQUIRE_BACKENDS names it), and validation messages as failures.
#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "backends/backends.h"

namespace hg {
// Readable parameter values in test names and failure messages.
inline void PrintTo(BackendKind kind, std::ostream* os) { *os << backendName(kind); }
}  // namespace hg

namespace hg::test {

// True when $HULLGRAPH_REQUIRE_BACKENDS (comma-separated, e.g. "cpu,vulkan,opencl") names it.
bool backendRequired(BackendKind kind);

// The device of a backend, created once per test program with Vulkan validation on.
// Returns nullptr with `whyNot` set when the backend is unavailable.
Device* sharedDevice(BackendKind kind, std::string* whyNot = nullptr);

std::string backendParamName(const testing::TestParamInfo<BackendKind>& info);

// Fixture for tests parameterized over backends: skips (or fails, if required) when the backend
// is absent, and fails a test during which the device reported any debug/validation message.
class BackendTest : public testing::TestWithParam<BackendKind> {
 protected:
  void SetUp() override;
  void TearDown() override;
  Device& device() { return *device_; }

 private:
  Device* device_ = nullptr;
  size_t messagesBefore_ = 0;
};

// Sets an environment variable for the scope and puts the old value back.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value);
  ~ScopedEnv();
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  std::string name_;
  std::optional<std::string> old_;
};

// A fresh folder under the system temp dir, removed with the object (even if a test made it
// read-only).
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

#define HG_ALL_BACKENDS                                                                    \
  testing::Values(hg::BackendKind::Cpu, hg::BackendKind::Vulkan, hg::BackendKind::OpenCL), \
      hg::test::backendParamName

}  // namespace hg::test
