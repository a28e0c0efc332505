// octree.robot's one function, in the common subset of C++, OpenCL C and GLSL. Kept apart from
// octree_core.h because the kernel binds other buffers (cameras, one robot pyramid, pyramids):
// GLSL declares those three before the include.
#ifndef HG_OCTREE_ROBOT_H
#define HG_OCTREE_ROBOT_H
#include "octree/octree_params.h"

#if defined(__cplusplus)
#define HG_ORB_FN inline
#define HG_ORB_BUFS const hg_uint *cam, const hg_uint *robot, hg_uint *pyr,
namespace hg {
#elif defined(__OPENCL_VERSION__)
#define HG_ORB_FN inline
#define HG_ORB_BUFS global const uint *cam, global const uint *robot, global uint *pyr,
#else
#define HG_ORB_FN
#define HG_ORB_BUFS
#endif

HG_ORB_FN void octMergeRobotWord(HG_ORB_BUFS OctreeRobotParams p, hg_uint i) {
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

#if defined(__cplusplus)
}  // namespace hg
#endif
#undef HG_ORB_FN
#undef HG_ORB_BUFS
#endif
