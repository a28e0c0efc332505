#pragma once
// How a kernel family contributes its cases to the harness (conformance.cpp gathers them).
#include <functional>
#include <string>

#include "host/conformance/conformance.h"

namespace hg {

using AddCase = std::function<void(const std::string& family, std::string name, std::function<std::string(Device&)> run)>;

void addRasterCases(const AddCase& add);
void addSegmentCases(const AddCase& add);
void addOctreeCases(const AddCase& add);

}  // namespace hg
