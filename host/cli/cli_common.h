#pragma once
// What the subcommands share: the --report FILE JSON every evaluating command writes, and the
// devices they were asked for.
#include <nlohmann/json.hpp>

#include <chrono>
#include <memory>
#include <string>

#include "backends/backends.h"

namespace CLI {
class App;
}

namespace hg {

struct SegmentOptions;

// The camera nodes' background-model options, which segment and reconstruct share: the pattern
// count, changing light (SegmentOptions::gainTile, gainCompensation, lightEvents) and moving textures
// (blendWeight).
struct BackgroundArgs {
  uint32_t patterns = 3;
  uint32_t tile = 64;
  bool compensation = false, events = false;
  double blendWeight = 0;
  bool weightGateOwn = false;
  void apply(SegmentOptions& options) const;
};
void addBackgroundOptions(CLI::App* command, BackgroundArgs& args);

using Clock = std::chrono::steady_clock;
inline double msSince(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

nlohmann::json deviceJson(const DeviceInfo& info);

// A device the user asked for by name: absent is bad input (InputError, exit 2), with the reason.
std::unique_ptr<Device> requireDevice(BackendKind kind, const BackendOptions& options);

// An output folder held by this run: created (with its parents) and locked, so that a second
// run into the same folder is refused instead of interleaving its files with ours. The lock is
// an flock on DIR/.hullgraph-lock, released when the process ends however it ends.
class OutputFolder {
 public:
  explicit OutputFolder(const std::string& path);  // InputError when it cannot, or is in use
  ~OutputFolder();
  OutputFolder(const OutputFolder&) = delete;
  OutputFolder& operator=(const OutputFolder&) = delete;

 private:
  int fd_ = -1;
};

// Memory this run may use now: /proc/meminfo's MemAvailable, lowered to the cgroup's limit.
uint64_t availableMemory();
// Refuses work that would not fit, before it starts: InputError "<what> needs about X GiB
// (<rule>); this machine has Y GiB available".
void requireMemory(uint64_t bytes, const std::string& what, const std::string& rule);

// No-op for an empty path; throws InputError naming the file when it cannot be written.

void writeReport(const std::string& path, const nlohmann::json& report);

}  // namespace hg
