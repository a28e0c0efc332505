#include "host/cli/report.h"

#include <fstream>

#include "engine/error.h"

namespace hg {

void writeReport(const std::string& path, const nlohmann::json& report) {
  if (path.empty()) return;
  std::ofstream out(path);
  if (!out) throw InputError("cannot write report file '" + path + "'");
  out << report.dump(2) << "\n";
  if (!out) throw InputError("cannot write report file '" + path + "'");
}

}  // namespace hg
