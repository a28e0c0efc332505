#version 450
// The distance family in GLSL: buffer declarations around distance_core.h, which holds the
// forward kinematics, the refit and the traversal shared with the OpenCL version and the
// reference (distance_ref.cpp).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "distance/distance_params.h"

layout(local_size_x = HG_DIST_LOCAL_X, local_size_y = 1, local_size_z = 1) in;

#if defined(KERNEL_POSES)
layout(std430, binding = 0) readonly buffer Robot { uint robot[]; };
layout(std430, binding = 1) readonly buffer Obstacles { uint obst[]; };
layout(std430, binding = 2) readonly buffer Poses { uint poses[]; };
layout(std430, binding = 3) buffer Scratch { uint scratch[]; };
layout(std430, binding = 4) writeonly buffer Results { uint res[]; };
layout(push_constant) uniform P { DistanceParams p; };
#include "distance/distance_core.h"
void main() { dsPose(p, gl_GlobalInvocationID.x); }
#endif
