// octree.robot's one function, in the common subset of C++, OpenCL C and GLSL. Kept apart from
// octree_core.h because the kernel binds other buffers (cameras, one robot pyramid, pyramids):
// GLSL declares those three before the include.
#ifndef HG_OCTREE_ROBOT_H
#define HG_OCTREE_ROBOT_H
#include "common/hg_port.h"
#include "octree/octree_params.h"

HG_CORE_BEGIN

HG_FN void octMergeRobotWord(HG_PARAM(const hg_uint* cam) HG_PARAM(const hg_uint* robot) HG_PARAM(hg_uint* pyr) OctreeRobotParams p, hg_uint i) {
  if (i >= p.words) return;
  const hg_uint e = p.camera * HG_OCT_CAM_WORDS;
  const hg_uint both = HG_OCT_CAM_PRESENT | HG_OCT_CAM_ROBOT;
  if ((cam[e + HG_OCT_CAM_FLAGS] & both) != both) return;
  const hg_uint w = robot[i];
  pyr[cam[e + HG_OCT_CAM_ROBOT_OFF] + i] = w;
  // Word i is a change word when it lies in some level's third plane.
  const hg_uint levels = cam[e + HG_OCT_CAM_LEVELS];
  for (hg_uint l = 0u; l < levels; ++l) {
    const hg_uint offset = cam[e + HG_OCT_CAM_LEVEL + 5u * l + 3u], plane = cam[e + HG_OCT_CAM_LEVEL + 5u * l + 4u];
    if (i >= offset + 2u * plane && i < offset + 3u * plane) {
      pyr[cam[e + HG_OCT_CAM_SIL] + i] |= w;
      return;
    }
  }
}

HG_CORE_END

#endif
