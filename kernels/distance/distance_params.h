// Parameter block and buffer layouts of the distance family (batched robot-obstacle distance
// queries, paper 000 section 2.3), shared by the GLSL, OpenCL C and C++ implementations.
//
// distance.poses: one invocation per pose. It runs the arm's forward kinematics, refits the
// robot's hierarchy at that pose into its own scratch, and traverses the robot's hierarchy against
// the obstacles' depth-first, nearest pair first, pruning with the best distance found. Buffers:
//  0 robot (words): joints, base, vertices, triangles and the robot's tree (offsets below)
//    joint j at jointsOff + 5j: a, d, cos alpha, sin alpha, theta offset (floats; the standard
//      Denavit-Hartenberg step Rz(theta offset + q) Tz(d) Tx(a) Rx(alpha))
//    base at baseOff: the world pose of frame 0, 3x4 row-major floats
//    vertex v at vertsOff + 4v: x, y, z in its link's frame (floats), the link (1..dof)
//    triangle t at trisOff + 3t: three vertex indices
//    node n at nodesOff + 2n: inner: first child, child count (children consecutive, after the
//      parent); leaf: first triangle, HG_DIST_LEAF | triangle count (the triangles consecutive)
//  1 obstacles (words): node n at 8n: lo xyz, hi xyz (floats, rounded outwards), then
//      inner: first child, child count; octree leaf (the box is the obstacle): 0, HG_DIST_LEAF;
//      B-Rep leaf: first triangle, HG_DIST_LEAF | HG_DIST_BREP | triangle count.
//    Triangle t of the B-Reps at brepTrisOff + 9t: three vertices (floats). Two roots: node 0
//    (octree, its distances reported less octreeOffset) and node brepRoot (B-Reps); a root with
//    no obstacles is absent (octreeRoots / brepRoots 0).
//  2 poses: poseCount x dof joint values (floats), pose-major
//  3 scratch (words), HG_DIST_SCRATCH_WORDS(dof, nodes, vertices, triangles) per invocation of a
//    dispatch: the link frames (12 floats each, frame 0 = base), the robot nodes' boxes (6 floats
//    each), the vertices in the world (3 floats each), per triangle its unit normal and offset
//    and its edges' unit outward normals with the triangle's reach along each
//    (HG_DIST_PLANE_WORDS floats), all at the invocation's pose
//  4 results: HG_DIST_RESULT_WORDS per pose, at pose poseBase + invocation:
//    [0] the distance (float bits): never above the true distance between the robot's mesh and
//        the obstacles (octree boxes less octreeOffset, B-Rep triangles), rounded down by
//        slack; cutoff when nothing is closer than cutoff (pair words then HG_DIST_NONE)
//    [1] the robot triangle of the closest pair, [2] its obstacle: an octree node index, or
//        HG_DIST_BREP | a B-Rep triangle index; HG_DIST_NONE when none is closer than cutoff or
//        the stack overflowed (then [0] is a lower bound of the overflowed pairs: still safe)
//    [3] node pairs compared (low 30 bits; statistics, not part of the conformance contract),
//        HG_DIST_CUT_SHORT where the work budget ended the traversal ([0] then the least bound
//        of the best pair and every unexplored pair: still safe, maybe loose), HG_DIST_LOOPS_CUT
//        where the driver ended loops early ([0] then 0)
#ifndef HG_DISTANCE_PARAMS_H
#define HG_DISTANCE_PARAMS_H
#include "common/hg_shared.h"

#define HG_DIST_LOCAL_X 32
#define HG_DIST_STACK 96
#define HG_DIST_MAX_DOF 8
#define HG_DIST_MAX_CHILDREN 8u  // of an obstacle node
#define HG_DIST_MAX_LEAF_TRIANGLES 4u  // of a robot leaf
#define HG_DIST_LEAF 0x80000000u
#define HG_DIST_BREP 0x40000000u
#define HG_DIST_COUNT_MASK 0x3fffffffu
#define HG_DIST_NONE 0xffffffffu
#define HG_DIST_RESULT_WORDS 4
#define HG_DIST_CUT_SHORT 0x80000000u
#define HG_DIST_LOOPS_CUT 0x40000000u
#define HG_DIST_PAIRS_MASK 0x3fffffffu
// The SIMD lanes whose inner loops a driver may run one after another (llvmpipe: 8 of 32 bits).
#define HG_DIST_LANES 8u
#define HG_DIST_PLANE_WORDS 16u
#define HG_DIST_SCRATCH_WORDS(dof, nodes, vertices, triangles) \
  (12u * ((dof) + 1u) + 6u * (nodes) + 3u * (vertices) + HG_DIST_PLANE_WORDS * (triangles))

HG_STRUCT(DistanceParams) {
  hg_uint poseBase;   // the dispatch's first pose
  hg_uint poseCount;  // poses in this dispatch
  hg_uint dof;        // joints (<= HG_DIST_MAX_DOF); links 0..dof
  hg_uint jointsOff;
  hg_uint baseOff;
  hg_uint vertsOff;
  hg_uint trisOff;
  hg_uint nodesOff;
  hg_uint robotNodes;  // 0: no robot geometry (every result is cutoff)
  hg_uint robotVertices;
  hg_uint robotTriangles;
  hg_uint octreeRoots;  // 1 when node 0 is the octree's root, else 0
  hg_uint brepRoots;    // 1 when node brepRoot is the B-Reps' root, else 0
  hg_uint brepRoot;
  hg_uint brepTrisOff;
  hg_uint scratchWords;  // per invocation
  float cutoff;          // metres, > 0 (a large value for the exact distance)
  float octreeOffset;    // metres, >= 0: the self-filter's margin
  float slack;           // metres: what every distance is rounded down by (see distance.h)
  hg_uint budget;      // work after which the traversal stops (0: none; see distance_core.h)
  hg_uint probeLoops;  // iterations of the probe loop (2): fewer run tells the driver cut loops
  hg_uint pad0;
  hg_uint pad1;
  hg_uint pad2;
  hg_uint pad3;
};

#endif
