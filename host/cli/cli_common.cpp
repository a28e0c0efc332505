#include "host/cli/cli_common.h"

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

void createOutputFolder(const std::string& path) {
  std::error_code ec;
  std::filesystem::create_directories(path, ec);
  if (ec || !std::filesystem::is_directory(path)) throw InputError(path + ": cannot create the output folder");
}

}  // namespace hg
