#include "host/cli/cli_common.h"

#include <CLI/CLI.hpp>

#include "kernels/segment/segment.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <algorithm>
#include <cstdio>
#include <fstream>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

nlohmann::json deviceJson(const DeviceInfo& i) {
  return {{"backend", backendName(i.backend)}, {"device", i.deviceName}, {"driver", i.driver},
          {"api", i.api}, {"compute_units", i.computeUnits}};
}

std::unique_ptr<Device> requireDevice(BackendKind kind, const BackendOptions& opt) {
  try {
    return createDevice(kind, opt);
  } catch (const BackendUnavailable& e) {
    throw InputError(std::string("backend ") + std::string(backendName(kind)) + " is not available: " + e.what());
  }
}

void writeReport(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return;
  writeFileWhole(path, report.dump(2) + "\n");
}

namespace {

uint64_t readNumberAfter(const std::string& path, const std::string& key) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) != 0) continue;
    try {
      return std::stoull(line.substr(key.size()));
    } catch (const std::exception&) {
      return 0;
    }
  }
  return 0;
}

std::string gib(uint64_t bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", double(bytes) / double(1ull << 30));
  return buf;
}

}  // namespace

uint64_t availableMemory() {
  uint64_t avail = readNumberAfter("/proc/meminfo", "MemAvailable:") * 1024;
  if (avail == 0) return UINT64_MAX;  // not Linux, or no such line: do not guess
  // cgroup v2: "max" parses as 0 and leaves the machine's figure.
  std::ifstream cg("/sys/fs/cgroup/memory.max");
  uint64_t limit = 0;
  if (cg >> limit && limit > 0) {
    const uint64_t used = readNumberAfter("/sys/fs/cgroup/memory.current", "");
    avail = std::min(avail, limit > used ? limit - used : 0);
  }
  return avail;
}

void requireMemory(uint64_t bytes, const std::string& what, const std::string& rule) {
  const uint64_t avail = availableMemory();
  if (bytes <= avail) return;
  throw InputError(what + " needs about " + gib(bytes) + " (" + rule + "); this machine has " + gib(avail) + " available");
}

OutputFolder::OutputFolder(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path)) throw InputError(path + ": cannot create the output folder");
  const std::string lock = (std::filesystem::path(path) / ".hullgraph-lock").string();
  fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw InputError(path + ": cannot write into the output folder (" + std::strerror(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err == EWOULDBLOCK)
      throw InputError(path + ": in use by another hullgraph run; wait for it or choose another --out");
    throw InputError(path + ": cannot lock the output folder (" + std::strerror(err) + ")");
  }
}

OutputFolder::~OutputFolder() {
  if (fd_ >= 0) ::close(fd_);
}

void BackgroundArgs::apply(SegmentOptions& options) const {
  options.patterns = patterns;
  options.gainTile = tile;
  options.gainCompensation = compensation;
  options.lightEvents = events;
  options.blendWeight = blendWeight;
  options.weightGateOwn = weightGateOwn;
}

void addBackgroundOptions(CLI::App* c, BackgroundArgs& args) {
  c->add_option("--patterns", args.patterns, "Pattern neurons per pixel (K)")->check(CLI::Range(1, 4));
  c->add_option("--gain-tile", args.tile,
                "Tile side in pixels of the camera nodes' light statistics (light events, gain compensation): a power "
                "of two in [8, 128]")
      ->check(CLI::IsMember({8u, 16u, 32u, 64u, 128u}));
  c->add_flag("--gain-compensation", args.compensation,
              "Divide the tiles' gain field out of each frame (experimental, measured in bench/README.md)");
  c->add_flag("--light-events", args.events,
              "Re-learn the background when the light changes at once over the view (experimental, measured in "
              "bench/README.md)");
  c->add_option("--blend-weight", args.blendWeight,
                "Moving textures: a colour between two background patterns held with at least this weight is a "
                "blend of them, background, and reported unknown (0: off; bench/README.md)")
      ->check(CLI::Range(0.0, 1.0));
  c->add_flag("--weight-gate-own", args.weightGateOwn,
              "Moving textures: a pixel foreground by the previous silhouette alone reinforces the pattern that "
              "explains it at the fast rate (bench/README.md)");
}

}  // namespace hg
