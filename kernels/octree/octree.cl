// The octree family in OpenCL C: buffer access around octree_core.h, which holds the per-node
// logic shared with the reference and the GLSL version, and the workgroup scan.
#include "octree/octree_core.h"

__attribute__((reqd_work_group_size(HG_OCT_LOCAL_X, 1, 1)))
kernel void octree_check(global const uint* cam, global const uint* pyr, global const uint* sta,
                         global uint* work, global uint* tree, const OctreeLevelParams p) {
  octCheckNode(cam, pyr, sta, work, tree, p, (uint)get_global_id(0));
}

__attribute__((reqd_work_group_size(HG_OCT_LOCAL_X, 1, 1)))
kernel void octree_emit(global const uint* cam, global const uint* pyr, global const uint* sta,
                        global uint* work, global uint* tree, const OctreeLevelParams p) {
  octEmitNode(cam, pyr, sta, work, tree, p, (uint)get_global_id(0));
}

// One workgroup: each work-item counts, over a contiguous chunk of items, the next level's items
// and the blocks taken and released; work-item 0 scans the counts; then each numbers its chunk's
// actions. The statistics are summed in local memory.
__attribute__((reqd_work_group_size(HG_OCT_SCAN_LOCAL_X, 1, 1)))
kernel void octree_scan(global const uint* cam, global const uint* pyr, global const uint* sta,
                        global uint* work, global uint* tree, const OctreeLevelParams p) {
  local uint partItems[HG_OCT_SCAN_LOCAL_X];
  local uint partAllocs[HG_OCT_SCAN_LOCAL_X];
  local uint partReleases[HG_OCT_SCAN_LOCAL_X];
  local uint statSum[12];
  const uint t = get_local_id(0);
  const uint n = work[HG_OCT_WH_COUNT + p.depth];
  const uint start = work[HG_OCT_WH_START + p.depth];
  const uint next = start + n;
  const uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  const uint b = start + min(t * chunk, n), e = start + min(t * chunk + chunk, n);
  if (t < 12u) statSum[t] = 0u;
  uint items = 0u, allocs = 0u, releases = 0u, gone0 = 0u, gone1 = 0u, gone2 = 0u;
  uint counts[9] = {0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u, 0u};
  for (uint i = b; i < e; ++i) {
    const uint a = work[octItemBase(i) + HG_OCT_I_ACT];
    const uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    const uint act = a & 3u;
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
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint k = 0u; k < 9u; ++k)
    if (counts[k] != 0u) atomic_add(&statSum[k], counts[k]);
  if (gone0 != 0u) atomic_add(&statSum[9], gone0);
  if (gone1 != 0u) atomic_add(&statSum[10], gone1);
  if (gone2 != 0u) atomic_add(&statSum[11], gone2);
  barrier(CLK_LOCAL_MEM_FENCE);
  if (t == 0u) {
    // Allocations and releases are numbered from the frame's start.
    uint ra = 0u, rf = work[HG_OCT_WH_ALLOCS], rr = work[HG_OCT_WH_RELEASES];
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      const uint vi = partItems[j], vf = partAllocs[j], vr = partReleases[j];
      partItems[j] = ra;
      partAllocs[j] = rf;
      partReleases[j] = rr;
      ra += vi;
      rf += vf;
      rr += vr;
    }
    octScanFinish(work, tree, p, next, ra, rf, rr, statSum[0], statSum[1], statSum[2], statSum[3] - statSum[6],
                  statSum[4] - statSum[7], statSum[5] - statSum[8], statSum[9], statSum[10], statSum[11]);
  }
  barrier(CLK_LOCAL_MEM_FENCE | CLK_GLOBAL_MEM_FENCE);
  items = partItems[t];
  allocs = partAllocs[t];
  releases = partReleases[t];
  for (uint i = b; i < e; ++i) {
    const uint act = work[octItemBase(i) + HG_OCT_I_ACT] & 3u;
    const uint g = work[octItemBase(i) + HG_OCT_I_NEXT];
    octScanItem(work, tree, i, next + items, act == HG_OCT_A_FRESH ? allocs : releases);
    items += octItemCount(act, g);
    allocs += act == HG_OCT_A_FRESH ? 1u : 0u;
    releases += act == HG_OCT_A_RELEASE ? 1u : 0u;
  }
}
