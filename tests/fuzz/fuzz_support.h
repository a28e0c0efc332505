#pragma once
// What the fuzz targets share. Each target enters through the function the CLI calls for its
// format; an InputError is the expected answer to a bad input, anything else (a crash, a
// sanitizer report, another exception type escaping) is a finding.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include "engine/error.h"

namespace hg::fuzz {

inline std::string_view text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// For parsers that take a path: a per-process scratch folder in /dev/shm (or /tmp).
inline std::filesystem::path scratch() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : "/tmp";
    auto d = base / ("hullgraph-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string writeScratch(const std::string& name, const uint8_t* data, size_t size) {
  const auto p = scratch() / name;
  std::filesystem::create_directories(p.parent_path());
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return p.string();
}

// Runs f; InputError is a clean rejection.
template <class F>
void expectCleanRejection(F&& f) {
  try {
    f();
  } catch (const InputError&) {
  }
}

}  // namespace hg::fuzz
