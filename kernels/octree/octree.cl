// The octree family in OpenCL C: buffer access around octree_core.h, which holds the per-node
// logic shared with the reference and the GLSL version, and the workgroup scan.
#include "octree/octree_core.h"
#include "octree/octree_robot.h"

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

// One workgroup: each work-item counts a contiguous chunk of items (octScanCount), work-item 0
// scans the chunks' counts and finishes the level, then each numbers its chunk's actions.
__attribute__((reqd_work_group_size(HG_OCT_SCAN_LOCAL_X, 1, 1)))
kernel void octree_scan(global const uint* cam, global const uint* pyr, global const uint* sta,
                        global uint* work, global uint* tree, const OctreeLevelParams p) {
  local uint partItems[HG_OCT_SCAN_LOCAL_X];
  local uint partAllocs[HG_OCT_SCAN_LOCAL_X];
  local uint partReleases[HG_OCT_SCAN_LOCAL_X];
  local uint sums[HG_OCT_STAT_BITS + 3u];  // the statistic bits and released leaves, summed over the chunks
  const uint t = get_local_id(0);
  const uint n = work[HG_OCT_WH_COUNT + p.depth];
  const uint start = work[HG_OCT_WH_START + p.depth];
  const uint next = start + n;
  const uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  const uint b = start + min(t * chunk, n), e = start + min(t * chunk + chunk, n);
  for (uint k = t; k < HG_OCT_STAT_BITS + 3u; k += HG_OCT_SCAN_LOCAL_X) sums[k] = 0u;
  const OctScanCounts c = octScanCount(work, tree, b, e);
  partItems[t] = c.items;
  partAllocs[t] = c.allocs;
  partReleases[t] = c.releases;
  barrier(CLK_LOCAL_MEM_FENCE);
  for (uint k = 0u; k < HG_OCT_STAT_BITS; ++k)
    if (c.bits[k] != 0u) atomic_add(&sums[k], c.bits[k]);
  for (uint k = 0u; k < 3u; ++k)
    if (c.gone[k] != 0u) atomic_add(&sums[HG_OCT_STAT_BITS + k], c.gone[k]);
  barrier(CLK_LOCAL_MEM_FENCE);
  if (t == 0u) {
    // Allocations and releases are numbered from the frame's start.
    OctScanCounts total;
    total.items = 0u;
    total.allocs = work[HG_OCT_WH_ALLOCS];
    total.releases = work[HG_OCT_WH_RELEASES];
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      const uint vi = partItems[j], va = partAllocs[j], vr = partReleases[j];
      partItems[j] = total.items;
      partAllocs[j] = total.allocs;
      partReleases[j] = total.releases;
      total.items += vi;
      total.allocs += va;
      total.releases += vr;
    }
    for (uint k = 0u; k < HG_OCT_STAT_BITS; ++k) total.bits[k] = sums[k];
    for (uint k = 0u; k < 3u; ++k) total.gone[k] = sums[HG_OCT_STAT_BITS + k];
    octScanLevel(work, tree, p, next, total);
  }
  barrier(CLK_LOCAL_MEM_FENCE | CLK_GLOBAL_MEM_FENCE);
  octScanNumber(work, tree, b, e, next + partItems[t], partAllocs[t], partReleases[t]);
}

__attribute__((reqd_work_group_size(HG_OCT_ROBOT_LOCAL_X, 1, 1)))
kernel void octree_robot(global const uint* cam, global const uint* robot, global uint* pyr,
                         const OctreeRobotParams p) {
  octMergeRobotWord(cam, robot, pyr, p, (uint)get_global_id(0));
}
