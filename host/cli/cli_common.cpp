#include "host/cli/cli_common.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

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

}  // namespace hg
