#include "host/conformance/conformance.h"

#include <chrono>
#include <cstdio>

#include "engine/named_registry.h"
#include "host/conformance/conformance_cases.h"

namespace hg {
namespace {
struct ConformanceFamilyTag;
using ConformanceFamilies = NamedRegistry<ConformanceFamilyFn, ConformanceFamilyTag>;
}  // namespace

bool addConformanceFamily(const char* family, ConformanceFamilyFn fn) {
  return ConformanceFamilies::add(family, fn, "conformance family");
}

// Runs a kernel's CPU reference over the whole grid on this thread, on host vectors: the
// expected output of every non-family-specific case.
void referenceDispatch(const KernelDesc& k, Groups groups, std::vector<std::vector<uint32_t>*> bufs,
                       const void* params) {
  std::vector<CpuBufferView> views;
  for (auto* b : bufs) views.push_back({b->data(), b->size() * 4});
  runReference(k, groups, views, params);
}

std::string wordName(size_t i) { return "word " + std::to_string(i); }

std::string firstMismatch(std::span<const uint32_t> got, std::span<const uint32_t> want,
                          const std::function<std::string(size_t)>& describe) {
  if (got.size() != want.size())
    return "size " + std::to_string(got.size()) + " words, expected " + std::to_string(want.size());
  size_t bad = 0, first = got.size();
  for (size_t i = 0; i < got.size(); ++i)
    if (got[i] != want[i]) {
      if (first == got.size()) first = i;
      ++bad;
    }
  if (!bad) return {};
  char hex[64];
  std::snprintf(hex, sizeof hex, "got 0x%08x expected 0x%08x", got[first], want[first]);
  return std::to_string(bad) + " of " + std::to_string(got.size()) + " words differ; first at " +
         describe(first) + ": " + hex;
}

std::vector<std::string> conformanceFamilies() {
  std::vector<std::string> out;
  for (const auto& [family, fn] : ConformanceFamilies::entries()) out.push_back(family);
  return out;
}

std::vector<ConformanceCase> conformanceCases(const std::string& family) {
  std::vector<ConformanceCase> cases;
  auto add = [&](const std::string& fam, std::string name, std::function<std::string(Device&)> f) {
    if (family.empty() || family == fam) cases.push_back({fam, std::move(name), std::move(f)});
  };
  for (const auto& [fam, fn] : ConformanceFamilies::entries())
    if (family.empty() || family == fam) fn(add);
  return cases;
}

std::vector<ConformanceResult> runConformance(Device& device, const std::string& family,
                                              const std::function<void(size_t, size_t)>& progress) {
  std::vector<ConformanceResult> out;
  const auto cases = conformanceCases(family);
  for (size_t i = 0; i < cases.size(); ++i) {
    const auto& c = cases[i];
    ConformanceResult r{c.family, c.name, false, {}, 0};
    const size_t messagesBefore = device.debugMessages().size();
    const auto t0 = std::chrono::steady_clock::now();
    try {
      r.detail = c.run(device);
      r.passed = r.detail.empty();
    } catch (const std::exception& e) {
      r.detail = std::string("error: ") + e.what();
    }
    const auto msgs = device.debugMessages();
    if (r.passed && msgs.size() > messagesBefore) {
      r.passed = false;
      r.detail = "validation: " + msgs[messagesBefore];
    }
    r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.push_back(std::move(r));
    if (progress) progress(i + 1, cases.size());
  }
  return out;
}

}  // namespace hg
