#pragma once
// JSON files from users (scene descriptions): bounded in size and nesting, every parser
// exception turned into one InputError line naming the file.
#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

namespace hg {

inline constexpr size_t kMaxJsonBytes = size_t(64) << 20;
inline constexpr int kMaxJsonDepth = 64;

// text: the file's contents; origin names it in errors.
nlohmann::json parseJsonText(std::string_view text, const std::string& origin);
nlohmann::json parseJsonFile(const std::string& path, const char* what);

}  // namespace hg
