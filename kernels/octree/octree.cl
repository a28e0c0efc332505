// The octree family in OpenCL C: buffer access around octree_core.h, which holds the per-node
// logic shared with the reference and the GLSL version, and the workgroup scan.
#include "octree/octree_core.h"

__attribute__((reqd_work_group_size(HG_OCT_LOCAL_X, 1, 1)))
kernel void octree_check(global const uint* cam, global const uint* pyr, global const uint* sta,
                         global const uint* prev, global uint* tree, const OctreeLevelParams p) {
  octCheckNode(cam, pyr, sta, prev, tree, p, (uint)get_global_id(0));
}

__attribute__((reqd_work_group_size(HG_OCT_LOCAL_X, 1, 1)))
kernel void octree_emit(global const uint* cam, global const uint* pyr, global const uint* sta,
                        global const uint* prev, global uint* tree, const OctreeLevelParams p) {
  octEmitNode(cam, pyr, sta, prev, tree, p, (uint)get_global_id(0));
}

// One workgroup: each work-item sums a contiguous chunk of child counts, work-item 0 scans the
// sums, then each rewrites its chunk as child indices. The level's statistics are summed per
// work-item and added atomically.
__attribute__((reqd_work_group_size(HG_OCT_SCAN_LOCAL_X, 1, 1)))
kernel void octree_scan(global const uint* cam, global const uint* pyr, global const uint* sta,
                        global const uint* prev, global uint* tree, const OctreeLevelParams p) {
  local uint part[HG_OCT_SCAN_LOCAL_X];
  const uint t = get_local_id(0);
  const uint n = tree[HG_OCT_H_COUNT + p.depth];
  const uint start = tree[HG_OCT_H_START + p.depth];
  const uint next = start + n;
  const uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  const uint b = min(t * chunk, n), e = min(b + chunk, n);
  uint s = 0u;
  uint counts[HG_OCT_STAT_WORDS] = {0u, 0u, 0u, 0u, 0u, 0u};
  for (uint i = b; i < e; ++i) {
    s += tree[octNodeBase(start + i) + HG_OCT_N_CHILD];
    const uint bits = octStatBits(tree, start + i);
    for (uint k = 0u; k < HG_OCT_STAT_WORDS; ++k) counts[k] += (bits >> k) & 1u;
  }
  for (uint k = 0u; k < HG_OCT_STAT_WORDS; ++k)
    if (counts[k] != 0u) atomic_add(&tree[HG_OCT_H_STATS + HG_OCT_STAT_WORDS * p.depth + k], counts[k]);
  part[t] = s;
  barrier(CLK_LOCAL_MEM_FENCE);
  if (t == 0u) {
    uint run = 0u;
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      const uint v = part[j];
      part[j] = run;
      run += v;
    }
    octScanFinish(tree, p, next, run);
  }
  barrier(CLK_LOCAL_MEM_FENCE | CLK_GLOBAL_MEM_FENCE);
  uint run = next + part[t];
  for (uint i = b; i < e; ++i) {
    const uint nb = octNodeBase(start + i);
    const uint c = tree[nb + HG_OCT_N_CHILD];
    tree[nb + HG_OCT_N_CHILD] = c != 0u ? run : 0u;
    run += c;
  }
}
