#pragma once
// The backend conformance harness (after ggml's test-backend-ops): every kernel family on a
// device against the CPU reference, on random, structured and edge inputs, integers bit-exact.
#include <functional>
#include <string>
#include <span>
#include <vector>

#include "engine/device.h"

namespace hg {

struct ConformanceResult {
  std::string family;
  std::string name;    // the case: input size and pattern
  bool passed = false;
  std::string detail;  // the first mismatch, or the error, when failed
  double seconds = 0;
};

struct ConformanceCase {
  std::string family;
  std::string name;
  // Runs on the device and compares with the reference; throws or returns a mismatch text.
  std::function<std::string(Device&)> run;
};

// Every case of every family; `family` empty = all, else one family ("quadtree", "util").
std::vector<ConformanceCase> conformanceCases(const std::string& family = {});
std::vector<std::string> conformanceFamilies();

// Runs the cases on `device`, never throwing for a failed case (its error is the detail).
std::vector<ConformanceResult> runConformance(Device& device, const std::string& family = {},
                                              const std::function<void(size_t, size_t)>& progress = {});

// Words `got` vs `want`: "" if identical, else where they first differ (`describe` names a word).
std::string firstMismatch(std::span<const uint32_t> got, std::span<const uint32_t> want,
                          const std::function<std::string(size_t)>& describe);

}  // namespace hg
