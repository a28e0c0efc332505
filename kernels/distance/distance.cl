// The distance family in OpenCL C: the entry point around distance_core.h, which holds the
// forward kinematics, the refit and the traversal shared with the GLSL version and the
// reference (distance_ref.cpp).
#include "distance/distance_core.h"

kernel void distance_poses(global const uint* robot, global const uint* obst, global const uint* poses,
                           global uint* scratch, global uint* res, const DistanceParams p) {
  dsPose(robot, obst, poses, scratch, res, p, (uint)get_global_id(0));
}
