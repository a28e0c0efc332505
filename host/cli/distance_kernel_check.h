#pragma once
// The distance command's run of the batched kernel family (kernels/distance/) on the command's
// backend: every queried pose in one batch with the cut-off, timed, and held against the host's
// exact queries of the same poses (never above them; how far below).
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/device.h"
#include "host/distance/distance_query.h"

namespace hg {

struct DistanceKernelCheck {
  std::string device;
  size_t poses = 0;
  uint32_t leafTriangles = 0;
  double batchMs = 0;           // the second run (pipelines and buffers warm), upload to download
  double posesPerSecond = 0;
  double slack = 0;             // what every kernel distance is rounded down by (m)
  double mostBelow = 0;         // the largest kernel distance below the host's (m)
  uint32_t above = 0;           // poses where the kernel reported more than the host: must be 0
  uint32_t cutShort = 0, loopsCut = 0;  // flagged results (distance.h): safe, loose or 0
};

// hostCut[i]: the host's distance of poses[i] with the same cut-off.
DistanceKernelCheck checkDistanceKernel(Device& device, const DistanceQuery& query,
                                        const std::vector<std::vector<double>>& poses,
                                        const std::vector<double>& hostCut, double cutoff);
void printDistanceKernelCheck(const DistanceKernelCheck& c, double cutoff);
nlohmann::json distanceKernelCheckJson(const DistanceKernelCheck& c);

}  // namespace hg
