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
layout(std430, binding = 3) readonly buffer Prev { uint prev[]; };
layout(std430, binding = 4) buffer Tree { uint tree[]; };
layout(push_constant) uniform P { OctreeLevelParams p; };

#include "octree/octree_core.h"

#if defined(KERNEL_CHECK)
void main() { octCheckNode(p, gl_GlobalInvocationID.x); }

#elif defined(KERNEL_EMIT)
void main() { octEmitNode(p, gl_GlobalInvocationID.x); }

#elif defined(KERNEL_SCAN)
// One workgroup: each invocation sums a contiguous chunk of child counts, invocation 0 scans
// the sums, then each rewrites its chunk as child indices. The level's statistics are summed per
// invocation and added atomically.
shared uint part[HG_OCT_SCAN_LOCAL_X];
void main() {
  uint t = gl_LocalInvocationID.x;
  uint n = tree[HG_OCT_H_COUNT + p.depth];
  uint start = tree[HG_OCT_H_START + p.depth];
  uint next = start + n;
  uint chunk = (n + HG_OCT_SCAN_LOCAL_X - 1u) / HG_OCT_SCAN_LOCAL_X;
  uint b = min(t * chunk, n), e = min(b + chunk, n);
  uint s = 0u;
  uint counts[HG_OCT_STAT_WORDS] = uint[HG_OCT_STAT_WORDS](0u, 0u, 0u, 0u, 0u, 0u);
  for (uint i = b; i < e; ++i) {
    s += tree[octNodeBase(start + i) + HG_OCT_N_CHILD];
    uint bits = octStatBits(start + i);
    for (uint k = 0u; k < HG_OCT_STAT_WORDS; ++k) counts[k] += (bits >> k) & 1u;
  }
  for (uint k = 0u; k < HG_OCT_STAT_WORDS; ++k)
    if (counts[k] != 0u) atomicAdd(tree[HG_OCT_H_STATS + HG_OCT_STAT_WORDS * p.depth + k], counts[k]);
  part[t] = s;
  memoryBarrierShared();
  barrier();
  if (t == 0u) {
    uint run = 0u;
    for (uint j = 0u; j < HG_OCT_SCAN_LOCAL_X; ++j) {
      uint v = part[j];
      part[j] = run;
      run += v;
    }
    octScanFinish(p, next, run);
  }
  memoryBarrierShared();
  barrier();
  uint run = next + part[t];
  for (uint i = b; i < e; ++i) {
    uint nb = octNodeBase(start + i);
    uint c = tree[nb + HG_OCT_N_CHILD];
    tree[nb + HG_OCT_N_CHILD] = c != 0u ? run : 0u;
    run += c;
  }
}
#endif
