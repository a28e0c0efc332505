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
// One workgroup: each invocation counts, over a contiguous chunk of items, the next level's items
// and the blocks taken and released; invocation 0 scans the counts; then each numbers its chunk's
// actions. The statistics are summed in shared memory.
shared uint partItems[HG_OCT_SCAN_LOCAL_X];
shared uint partAllocs[HG_OCT_SCAN_LOCAL_X];
shared uint partReleases[HG_OCT_SCAN_LOCAL_X];
shared uint statSum[12];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint n = work[HG_OCT_WH_COUNT + p.depth];
  uint start = work[HG_OCT_WH_START + p.depth];
  uint next = start + n;
  uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  uint b = start + min(t * chunk, n), e = start + min(t * chunk + chunk, n);
  if (t < 12u) statSum[t] = 0u;
  uint items = 0u, allocs = 0u, releases = 0u, gone0 = 0u, gone1 = 0u, gone2 = 0u;
  uint counts[9] = uint[9](0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u);
  for (uint i = b; i < e; ++i) {
    uint a = work[octItemBase(i) + HG_OCT_I_ACT];
    uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    uint act = a & 3u;
    items += octItemCount(act, g);
    gone0 += g & 15u;
    gone1 += (g >> 4u) & 15u;
    gone2 += (g >> 8u) & 15u;
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
    for (uint k = 0u; k < 9u; ++k) counts[k] += (a >> (2u + k)) & 1u;
  }
  partItems[t] = items;
  partAllocs[t] = allocs;
  partReleases[t] = releases;
  memoryBarrierShared();
  barrier();
  for (uint k = 0u; k < 9u; ++k)
    if (counts[k] != 0u) atomicAdd(statSum[k], counts[k]);
  if (gone0 != 0u) atomicAdd(statSum[9], gone0);
  if (gone1 != 0u) atomicAdd(statSum[10], gone1);
  if (gone2 != 0u) atomicAdd(statSum[11], gone2);
  memoryBarrierShared();
  barrier();
  if (t == 0u) {
    // Allocations and releases are numbered from the frame's start.
    uint ra = 0u, rf = work[HG_OCT_WH_ALLOCS], rr = work[HG_OCT_WH_RELEASES];
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      uint vi = partItems[j], vf = partAllocs[j], vr = partReleases[j];
      partItems[j] = ra;
      partAllocs[j] = rf;
      partReleases[j] = rr;
      ra += vi;
      rf += vf;
      rr += vr;
    }
    octScanFinish(p, next, ra, rf, rr, statSum[0], statSum[1], statSum[2], statSum[3] - statSum[6],
                  statSum[4] - statSum[7], statSum[5] - statSum[8], statSum[9], statSum[10], statSum[11]);
  }
  memoryBarrierShared();
  barrier();
  items = partItems[t];
  allocs = partAllocs[t];
  releases = partReleases[t];
  for (uint i = b; i < e; ++i) {
    uint act = work[octItemBase(i) + HG_OCT_I_ACT] & 3u;
    uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    octScanItem(i, next + items, act == HG_OCT_A_FRESH ? allocs : releases);
    items += octItemCount(act, g);
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
  }
}
#endif
