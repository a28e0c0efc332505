#pragma once
// Files read from users and written for them, with one rule each way:
//  - an input is a regular file of bounded size (a FIFO would block, a device never ends, and a
//    parser handed gigabytes by mistake would take the machine's memory with it);
//  - an output is written whole or not at all: into a temporary file beside it, flushed and
//    closed with every error checked, then renamed over the old one. A failed or interrupted
//    run leaves the previous file as it was; a reader never sees half a file.
// Errors are InputError "<path>: <problem>" with the system's reason ("No space left on device").
#include <cstdio>
#include <string>
#include <string_view>

namespace hg {

// The whole file. `what` names it in errors ("camera calibration", "scene description").
std::string readInputFile(const std::string& path, size_t maxBytes, const char* what);

class OutputFile {
 public:
  // Opens a temporary file beside path. A path that already exists and is not a regular file
  // (/dev/stdout, /dev/null, a FIFO) is written in place: there is nothing to keep whole.
  explicit OutputFile(std::string path);
  ~OutputFile();  // not committed: the temporary is removed, the old file untouched
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  FILE* get() const { return file_; }
  void write(const void* data, size_t bytes);
  void write(std::string_view text) { write(text.data(), text.size()); }
  // Flushes, closes and renames into place; InputError when any of it fails.
  void commit();
  const std::string& path() const { return path_; }

 private:
  [[noreturn]] void fail(int err);
  std::string path_, tmp_;
  FILE* file_ = nullptr;
};

void writeFileWhole(const std::string& path, std::string_view bytes);

}  // namespace hg
