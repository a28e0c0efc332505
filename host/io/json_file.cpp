#include "host/io/json_file.h"

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

nlohmann::json parseJsonText(std::string_view text, const std::string& origin) {
  using json = nlohmann::json;
  // nlohmann's parser keeps its own stack, but a document nested thousands deep is never a scene
  // and costs recursion in everything that walks it afterwards.
  const json::parser_callback_t bound = [&](int depth, json::parse_event_t, json&) {
    if (depth > kMaxJsonDepth)
      throw InputError(origin + ": not valid JSON: nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    return true;
  };
  try {
    return json::parse(text.begin(), text.end(), bound);
  } catch (const json::exception& e) {
    // Drop nlohmann's "[json.exception.parse_error.101] " prefix; keep the line and column.
    std::string why = e.what();
    if (const size_t cut = why.find("] "); cut != std::string::npos) why.erase(0, cut + 2);
    throw InputError(origin + ": not valid JSON: " + why);
  }
}

nlohmann::json parseJsonFile(const std::string& path, const char* what) {
  return parseJsonText(readInputFile(path, kMaxJsonBytes, what), path);
}

}  // namespace hg
