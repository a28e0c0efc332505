#version 450
// The octree family in GLSL: buffer declarations around octree_core.h, which holds the per-node
// logic shared with the reference and the OpenCL version, and the workgroup scan.
#extension GL_GOOGLE_include_directive : require
#include "octree/octree_params.h"

#if defined(KERNEL_ROBOT)
layout(local_size_x = HG_OCT_ROBOT_LOCAL_X, local_size_y = 1, local_size_z = 1) in;
layout(std430, binding = 0) readonly buffer Cam { uint cam[]; };
layout(std430, binding = 1) readonly buffer Robot { uint robot[]; };
layout(std430, binding = 2) buffer Pyr { uint pyr[]; };
layout(push_constant) uniform P { OctreeRobotParams p; };
#include "octree/octree_robot.h"
void main() { octMergeRobotWord(p, gl_GlobalInvocationID.x); }
#else

#if defined(KERNEL_SCAN)
layout(local_size_x = HG_OCT_SCAN_LOCAL_X, local_size_y = 1, local_size_z = 1) in;
#else
layout(local_size_x = HG_OCT_LOCAL_X, local_size_y = 1, local_size_z = 1) in;
#endif

layout(std430, binding = 0) readonly buffer Cam { uint cam[]; };
layout(std430, binding = 1) readonly buffer Pyr { uint pyr[]; };
layout(std430, binding = 2) readonly buffer Sta { uint sta[]; };
layout(std430, binding = 3) buffer Work { uint work[]; };
layout(std430, binding = 4) buffer Tree { uint tree[]; };
layout(push_constant) uniform P { OctreeLevelParams p; };

#include "octree/octree_core.h"

#if defined(KERNEL_CHECK)
void main() { octCheckNode(p, gl_GlobalInvocationID.x); }

#elif defined(KERNEL_EMIT)
void main() { octEmitNode(p, gl_GlobalInvocationID.x); }

#elif defined(KERNEL_SCAN)
// One workgroup: each invocation counts a contiguous chunk of items (octScanCount), invocation 0
// scans the chunks' counts and finishes the level, then each numbers its chunk's actions.
shared uint partItems[HG_OCT_SCAN_LOCAL_X];
shared uint partAllocs[HG_OCT_SCAN_LOCAL_X];
shared uint partReleases[HG_OCT_SCAN_LOCAL_X];
shared uint sums[HG_OCT_STAT_BITS + 3u];  // the statistic bits and released leaves, summed over the chunks
void main() {
  uint t = gl_LocalInvocationID.x;
  uint n = work[HG_OCT_WH_COUNT + p.depth];
  uint start = work[HG_OCT_WH_START + p.depth];
  uint next = start + n;
  uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  uint b = start + min(t * chunk, n), e = start + min(t * chunk + chunk, n);
  for (uint k = t; k < HG_OCT_STAT_BITS + 3u; k += HG_OCT_SCAN_LOCAL_X) sums[k] = 0u;
  OctScanCounts c = octScanCount(b, e);
  partItems[t] = c.items;
  partAllocs[t] = c.allocs;
  partReleases[t] = c.releases;
  memoryBarrierShared();
  barrier();
  for (uint k = 0u; k < HG_OCT_STAT_BITS; ++k)
    if (c.bits[k] != 0u) atomicAdd(sums[k], c.bits[k]);
  for (uint k = 0u; k < 3u; ++k)
    if (c.gone[k] != 0u) atomicAdd(sums[HG_OCT_STAT_BITS + k], c.gone[k]);
  memoryBarrierShared();
  barrier();
  if (t == 0u) {
    // Allocations and releases are numbered from the frame's start.
    OctScanCounts total;
    total.items = 0u;
    total.allocs = work[HG_OCT_WH_ALLOCS];
    total.releases = work[HG_OCT_WH_RELEASES];
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      uint vi = partItems[j], va = partAllocs[j], vr = partReleases[j];
      partItems[j] = total.items;
      partAllocs[j] = total.allocs;
      partReleases[j] = total.releases;
      total.items += vi;
      total.allocs += va;
      total.releases += vr;
    }
    for (uint k = 0u; k < HG_OCT_STAT_BITS; ++k) total.bits[k] = sums[k];
    for (uint k = 0u; k < 3u; ++k) total.gone[k] = sums[HG_OCT_STAT_BITS + k];
    octScanLevel(p, next, total);
  }
  memoryBarrierShared();
  barrier();
  octScanNumber(b, e, next + partItems[t], partAllocs[t], partReleases[t]);
}
#endif
#endif  // KERNEL_ROBOT
