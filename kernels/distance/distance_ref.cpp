// CPU reference of the distance family (the specification the GLSL and OpenCL versions match
// within the slack of distance.h) and the family's registration.
#include "distance/distance.cl.h"
#include "distance/distance_core.h"
#include "distance/distance_params.h"
#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#if HG_HAVE_SPIRV
#include "distance/distance_poses.spv.h"
#endif

namespace hg {
namespace {

void posesRef(const CpuKernelArgs& a) {
  const auto& p = a.param<DistanceParams>();
  const uint32_t* robot = a.buffers[0].as<const uint32_t>();
  const uint32_t* obst = a.buffers[1].as<const uint32_t>();
  const uint32_t* poses = a.buffers[2].as<const uint32_t>();
  uint32_t* scratch = a.buffers[3].as<uint32_t>();
  uint32_t* res = a.buffers[4].as<uint32_t>();
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g)
    for (uint32_t l = 0; l < a.localSize[0]; ++l)
      dsPose(robot, obst, poses, scratch, res, p, a.groupId(g)[0] * a.localSize[0] + l);
}

void registerDistanceKernels(KernelRegistry& r) {
  // An invocation costs tens of microseconds: spread over the threads from two workgroups on.
  addKernel(r, {"distance.poses", 5, sizeof(DistanceParams), HG_DIST_LOCAL_X, posesRef, nullptr,
                HG_SPV(hg_spv_distance_poses), hg_cl_distance, "distance_poses", 2 * HG_DIST_LOCAL_X});
}

}  // namespace

HG_KERNEL_FAMILY(distance, registerDistanceKernels);

}  // namespace hg
