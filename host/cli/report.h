#pragma once
// The --report FILE JSON every evaluating command writes.
#include <nlohmann/json.hpp>

#include <string>

namespace hg {

// No-op for an empty path; throws InputError naming the file when it cannot be written.
void writeReport(const std::string& path, const nlohmann::json& report);

}  // namespace hg
