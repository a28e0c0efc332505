#pragma once
// How a kernel family contributes its cases to the harness (conformance.cpp gathers them).
#include <functional>
#include <string>
#include <vector>

#include "host/conformance/conformance.h"

namespace hg {

using AddCase = std::function<void(const std::string& family, std::string name, std::function<std::string(Device&)> run)>;

// A family registers its cases itself: HG_CONFORMANCE_FAMILY(octree, addOctreeCases) in its
// <family>_cases.cpp. The harness runs the families in name order; a test checks that every
// registered kernel is run by some case.
using ConformanceFamilyFn = void (*)(const AddCase&);
bool addConformanceFamily(const char* family, ConformanceFamilyFn fn);
#define HG_CONFORMANCE_FAMILY(family, fn) \
  [[maybe_unused]] static const bool hg_conformance_family_registered_##family = ::hg::addConformanceFamily(#family, fn)

// Helpers the cases share: a kernel's CPU reference run over a whole grid on host vectors, and a
// plain word index as a word's name in a mismatch.
void referenceDispatch(const KernelDesc& k, Groups groups, std::vector<std::vector<uint32_t>*> bufs,
                       const void* params);
std::string wordName(size_t i);

}  // namespace hg
