#pragma once
// What the subcommands share: the --report FILE JSON every evaluating command writes, and the
// devices they were asked for.
#include <nlohmann/json.hpp>

#include <chrono>
#include <memory>
#include <string>

#include "backends/backends.h"

namespace hg {

using Clock = std::chrono::steady_clock;
inline double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

nlohmann::json deviceJson(const DeviceInfo& info);

// A device the user asked for by name: absent is bad input (InputError, exit 2), with the reason.
std::unique_ptr<Device> requireDevice(BackendKind kind, const BackendOptions& options);

// No-op for an empty path; throws InputError naming the file when it cannot be written.
// Creates the folder (and its parents); InputError when it cannot.
void createOutputFolder(const std::string& path);

void writeReport(const std::string& path, const nlohmann::json& report);

}  // namespace hg
