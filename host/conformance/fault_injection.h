#pragma once
// A device wrapper that corrupts one bit of every download: the harness must catch it. Used by
// the harness's own failure test and by `hullgraph conformance --inject-fault`.
#include <memory>

#include "engine/device.h"

namespace hg {
std::unique_ptr<Device> makeCorruptingDevice(Device& inner);
}  // namespace hg
