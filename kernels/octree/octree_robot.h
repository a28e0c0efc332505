// octree.robot's one function, in the common subset of C++, OpenCL C and GLSL. Kept apart from
// octree_core.h because the kernel binds other buffers (cameras, one robot pyramid, pyramids):
// GLSL declares those three before the include.
#ifndef HG_OCTREE_ROBOT_H
#define HG_OCTREE_ROBOT_H
#include "common/hg_port.h"
#include "octree/octree_params.h"

HG_CORE_BEGIN

// Invocation i covers one word position of one level (its any, all and chg words): positions
// run level by level, so most invocations find their level at once (level 0 holds 3/4 of them).
HG_FN void octMergeRobotWord(HG_PARAM(const hg_uint* cam) HG_PARAM(const hg_uint* robot) HG_PARAM(hg_uint* pyr)
                                 OctreeRobotParams p, hg_uint i) {
  if (i >= p.words) return;
  const hg_uint e = p.camera * HG_OCT_CAM_WORDS;
  const hg_uint both = HG_OCT_CAM_PRESENT | HG_OCT_CAM_ROBOT;
  if ((cam[e + HG_OCT_CAM_FLAGS] & both) != both) return;
  const hg_uint levels = cam[e + HG_OCT_CAM_LEVELS];
  hg_uint base = 0u, l = 0u, plane = 0u;
  for (; l < levels; ++l) {
    plane = cam[e + HG_OCT_CAM_LEVEL + 5u * l + 4u];
    if (i < base + plane) break;
    base += plane;
  }
  if (l == levels) return;
  const hg_uint at = cam[e + HG_OCT_CAM_LEVEL + 5u * l + 3u] + (i - base);
  const hg_uint to = cam[e + HG_OCT_CAM_ROBOT_OFF] + at;
  const hg_uint chg = robot[at + 2u * plane];
  pyr[to] = robot[at];
  pyr[to + plane] = robot[at + plane];
  pyr[to + 2u * plane] = chg;
  pyr[cam[e + HG_OCT_CAM_SIL] + at + 2u * plane] |= chg;
}

HG_CORE_END

#endif
