#include "host/cli/distance_kernel_check.h"

#include <algorithm>
#include <cstdio>

#include "host/cli/cli_common.h"
#include "host/distance/distance_kernel_scene.h"

namespace hg {

DistanceKernelCheck checkDistanceKernel(Device& device, const DistanceQuery& query,
                                        const std::vector<std::vector<double>>& poses,
                                        const std::vector<double>& hostCut, double cutoff) {
  DistanceKernelCheck c;
  c.device = std::string(backendName(device.kind())) + " (" + device.info().deviceName + ")";
  c.poses = poses.size();
  c.leafTriangles = 4;
  const DistanceKernelScene ks = makeDistanceKernelScene(query.robot(), query.octree(), query.breps(), c.leafTriangles);
  c.slack = ks.scene.slack();
  const std::vector<float> packed = packPoses(poses);
  DistanceBatchKernel kernel(device, ks.scene);
  std::vector<DistanceKernelResult> out;
  kernel.run(packed, float(cutoff), out);
  const Clock::time_point t = Clock::now();
  kernel.run(packed, float(cutoff), out);
  c.batchMs = msSince(t);
  c.posesPerSecond = c.batchMs > 0 ? 1000.0 * double(poses.size()) / c.batchMs : 0;
  for (size_t i = 0; i < out.size(); ++i) {
    const double host = std::min(hostCut[i], cutoff);
    if (out[i].distance > host + 1e-9) ++c.above;
    c.mostBelow = std::max(c.mostBelow, host - out[i].distance);
    c.cutShort += out[i].cutShort();
    c.loopsCut += out[i].loopsCut();
  }
  return c;
}

void printDistanceKernelCheck(const DistanceKernelCheck& c, double cutoff) {
  std::printf("  batched kernel on %s: %zu poses, cut-off %.2f m, in %.1f ms (%.0f poses/s); up to %.3g m below the "
              "host (slack %.3g m), above it on %u; %u cut short, %u with loops ended by the driver\n",
              c.device.c_str(), c.poses, cutoff, c.batchMs, c.posesPerSecond, c.mostBelow, c.slack, c.above, c.cutShort,
              c.loopsCut);
}

nlohmann::json distanceKernelCheckJson(const DistanceKernelCheck& c) {
  return {{"device", c.device},           {"poses", c.poses},         {"leaf_triangles", c.leafTriangles},
          {"batch_ms", c.batchMs},        {"poses_per_s", c.posesPerSecond}, {"slack", c.slack},
          {"most_below_host", c.mostBelow}, {"above_host", c.above},  {"cut_short", c.cutShort},
          {"loops_cut", c.loopsCut}};
}

}  // namespace hg
