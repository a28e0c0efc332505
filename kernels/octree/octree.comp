#version 450
// The octree family in GLSL: buffer declarations around octree_core.h, which holds the per-node
// logic shared with the reference and the OpenCL version, and the workgroup scan.
#extension GL_GOOGLE_include_directive : require
#include "octree/octree_params.h"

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
// One workgroup: each invocation counts the actions of a contiguous chunk of items, invocation 0
// scans the counts, then each numbers its chunk's actions. The statistic bits are summed in
// shared memory.
shared uint partActs[HG_OCT_SCAN_LOCAL_X];
shared uint partAllocs[HG_OCT_SCAN_LOCAL_X];
shared uint partReleases[HG_OCT_SCAN_LOCAL_X];
shared uint statSum[9];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint n = work[HG_OCT_WH_COUNT + p.depth];
  uint start = work[HG_OCT_WH_START + p.depth];
  uint next = start + n;
  uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  uint b = start + min(t * chunk, n), e = start + min(t * chunk + chunk, n);
  if (t < 9u) statSum[t] = 0u;
  uint acts = 0u, allocs = 0u, releases = 0u;
  uint counts[9] = uint[9](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
  for (uint i = b; i < e; ++i) {
    uint a = work[octItemBase(i) + HG_OCT_I_ACT];
    uint act = a & 3u;
    acts += act != HG_OCT_A_NONE ? 1u : 0u;
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
    for (uint k = 0u; k < 9u; ++k) counts[k] += (a >> (2u + k)) & 1u;
  }
  partActs[t] = acts;
  partAllocs[t] = allocs;
  partReleases[t] = releases;
  memoryBarrierShared();
  barrier();
  for (uint k = 0u; k < 9u; ++k)
    if (counts[k] != 0u) atomicAdd(statSum[k], counts[k]);
  memoryBarrierShared();
  barrier();
  if (t == 0u) {
    // Allocations and releases are numbered from the frame's start.
    uint ra = 0u, rf = work[HG_OCT_WH_ALLOCS], rr = work[HG_OCT_WH_RELEASES];
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      uint va = partActs[j], vf = partAllocs[j], vr = partReleases[j];
      partActs[j] = ra;
      partAllocs[j] = rf;
      partReleases[j] = rr;
      ra += va;
      rf += vf;
      rr += vr;
    }
    octScanFinish(p, next, ra, rf, rr, statSum[0], statSum[1], statSum[2], statSum[3] - statSum[6],
                  statSum[4] - statSum[7], statSum[5] - statSum[8]);
  }
  memoryBarrierShared();
  barrier();
  acts = partActs[t];
  allocs = partAllocs[t];
  releases = partReleases[t];
  for (uint i = b; i < e; ++i) {
    uint act = work[octItemBase(i) + HG_OCT_I_ACT] & 3u;
    octScanItem(i, next, acts, allocs, releases);
    acts += act != HG_OCT_A_NONE ? 1u : 0u;
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
  }
}
#endif
