// Parameter blocks and buffer layouts of the octree family, shared by the GLSL, OpenCL C and
// C++ implementations (see octree.h for the algorithm).
//
// Buffers of octree.check / octree.scan / octree.emit:
//   0 cameras  (words): per camera HG_OCT_CAM_WORDS words, see HG_OCT_CAM_* below.
//   1 pyramids (words): every camera's silhouette and robot quadtree pyramids (quadtree layout;
//                       the silhouette's change plane also holds the robot's changes).
//   2 statics  (words): the static occlusion octree, 3 words per node {firstChild, partial, full};
//                       node 0 is the root. A rig without static obstacles passes one zero node.
//   3 previous tree, 4 tree: header (HG_OCT_HEADER_WORDS words) then HG_OCT_NODE_WORDS per node.
//     Nodes are stored level after level; level d's nodes are [levelStart[d], +levelCount[d]).
#ifndef HG_OCTREE_PARAMS_H
#define HG_OCTREE_PARAMS_H
#include "common/hg_shared.h"

#define HG_OCT_LOCAL_X 64
#define HG_OCT_SCAN_LOCAL_X 256
#define HG_OCT_MAX_DEPTH 12
#define HG_OCT_MAX_CAMERAS 32
#define HG_OCT_MAX_LEVELS 17  // quadtree levels of a 65536-pixel image side
#define HG_OCT_NONE 0xFFFFFFFFu

// Camera table entry. Projection: the homogeneous image point of finest-grid point g (integer
// coordinates, 2^maxDepth cells per axis over the cell) is (u, v, w) with
// u = ((p[0]*gx + p[1]*gy) + p[2]*gz) + p[3], v likewise with p[4..7], w with p[8..11] (w is the
// camera-space depth in metres). Floats stored as their bits.
#define HG_OCT_CAM_PROJ 0
#define HG_OCT_CAM_WIDTH 12
#define HG_OCT_CAM_HEIGHT 13
#define HG_OCT_CAM_FLAGS 14  // HG_OCT_CAM_PRESENT | HG_OCT_CAM_ROBOT
#define HG_OCT_CAM_LEVELS 15
#define HG_OCT_CAM_SIL 16    // word offset of the silhouette pyramid in the pyramids buffer
#define HG_OCT_CAM_ROBOT_OFF 17
#define HG_OCT_CAM_LEVEL 18  // per quadtree level: width, height, pitch, offset, plane
#define HG_OCT_CAM_WORDS (HG_OCT_CAM_LEVEL + 5 * HG_OCT_MAX_LEVELS)
#define HG_OCT_CAM_PRESENT 1u
#define HG_OCT_CAM_ROBOT 2u

// Tree header. Levels run to HG_OCT_MAX_DEPTH + 1: the scan of the deepest level sizes an empty one.
#define HG_OCT_H_NODES 0        // nodes in use
#define HG_OCT_H_OVERFLOW 1     // 1: the node capacity was exceeded; the tree is incomplete
#define HG_OCT_H_START 4        // levelStart[HG_OCT_MAX_DEPTH + 2]
#define HG_OCT_H_COUNT 18       // levelCount[...]
#define HG_OCT_H_ARGS 32        // IndirectGroups per level (3 words each)
#define HG_OCT_H_STATS 74       // per level HG_OCT_STAT_WORDS counts, summed by octree.scan
#define HG_OCT_S_CHECKED 0      // nodes with HG_OCT_R_CHECKED
#define HG_OCT_S_KEPT 1         // ... HG_OCT_R_KEPT
#define HG_OCT_S_CHANGED 2      // ... HG_OCT_R_CHANGED
#define HG_OCT_S_LEAVES 3
#define HG_OCT_S_OCCUPIED 4     // occupied leaves
#define HG_OCT_S_UNKNOWN 5      // unknown leaves
#define HG_OCT_STAT_WORDS 6
#define HG_OCT_HEADER_WORDS (HG_OCT_H_STATS + HG_OCT_STAT_WORDS * (HG_OCT_MAX_DEPTH + 1))

// Node record.
#define HG_OCT_N_XY 0     // x | y << 16 at the node's depth
#define HG_OCT_N_ZF 1     // z | flags (HG_OCT_F_*)
#define HG_OCT_N_STATIC 2 // static occlusion node that covers this node
#define HG_OCT_N_OLD 3    // the same node in the previous tree, or HG_OCT_NONE
#define HG_OCT_N_CHILD 4  // index of the first of 8 children, 0 for a leaf (child count 0/8 until the scan)
#define HG_OCT_N_RESULT 5 // state | child mode << 2 | HG_OCT_R_* bits
#define HG_OCT_N_VOTES 6  // cameras 0..9's votes on it, HG_OCT_VOTE_BITS each (see octCheckNode)
#define HG_OCT_NODE_WORDS 7

// Vote codes kept per node and camera, so that a node re-checked for a change in some cameras
// takes the others' votes from its previous self.
#define HG_OCT_VOTE_BITS 3u
#define HG_OCT_VOTE_CAMERAS 10u
#define HG_OCT_VOTE_NONE 7u         // not taken (or no longer valid)
#define HG_OCT_VOTES_NONE 0x3FFFFFFFu  // every camera's HG_OCT_VOTE_NONE

#define HG_OCT_F_FORCE (1u << 16)  // check regardless of change flags
#define HG_OCT_F_COPY (1u << 17)   // inside a subtree kept unchanged: copy the previous node

// States (as hg::OctState).
#define HG_OCT_FREE 0u
#define HG_OCT_OCCUPIED 1u
#define HG_OCT_MIXED 2u
#define HG_OCT_UNKNOWN 3u
// Child modes.
#define HG_OCT_CHILD_NONE 0u
#define HG_OCT_CHILD_CHECK 1u  // check the children (against their previous nodes)
#define HG_OCT_CHILD_FRESH 2u  // new children: check them all
#define HG_OCT_CHILD_COPY 3u   // unchanged subtree: copy the previous children
#define HG_OCT_R_CHECKED 16u   // the node's projections were checked this frame
#define HG_OCT_R_KEPT 32u      // no changed pixel under it: kept with its subtree
#define HG_OCT_R_CHANGED 64u   // its state or its subdivision differs from the previous frame
#define HG_OCT_R_FREE_CAM_SHIFT 8u  // bits 8..13 of a free node: the camera that freed it, + 1
// Bits 8..31 of a node whose children are checked: the cameras (0..23) with a change near it
// (see octCheckNode); octree.emit hands them to the children, whose result word holds them
// until they are checked. The root's come from the frame's header node.
#define HG_OCT_R_MASK_SHIFT 8u
#define HG_OCT_MASK_CAMERAS 24u

// octree.check / octree.emit: one invocation per node of `depth`, dispatched indirectly.
// octree.scan: one workgroup; turns child counts of level `depth` into child indices, sizes
// level depth + 1 and counts the level's statistics (HG_OCT_H_STATS, zero before the frame).
HG_STRUCT(OctreeLevelParams) {
  hg_uint depth;
  hg_uint maxDepth;
  hg_uint unknownDepth;  // deepest level split for visibility reasons only (see octree.h)
  hg_uint cameras;
  hg_uint capacity;      // nodes the tree buffer holds
  hg_uint pad0;
  hg_uint pad1;
  hg_uint pad2;
};

#endif
