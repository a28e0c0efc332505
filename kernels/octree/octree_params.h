// Parameter blocks and buffer layouts of the octree family, shared by the GLSL, OpenCL C and
// C++ implementations (see octree.h for the algorithm).
//
// Buffers of octree.check / octree.scan / octree.emit:
//   0 cameras  (words): per camera HG_OCT_CAM_WORDS words, see HG_OCT_CAM_* below.
//   1 pyramids (words): every camera's silhouette, robot and abstention quadtree pyramids
//                       (quadtree layout; the silhouette's change plane also holds the robot's
//                       and the abstention's changes).
//   2 statics  (words): the static occlusion octree, 3 words per node {firstChild, partial, full};
//                       node 0 is the root. A rig without static obstacles passes one zero node.
//   3 work     (words): the frame's work lists: header (HG_OCT_WH_WORDS words) then
//                       HG_OCT_ITEM_WORDS per item; level d's items are
//                       [levelStart[d], +levelCount[d]), level after level.
//   4 tree     (words): the persistent octree, updated in place: header (HG_OCT_HEADER_WORDS
//                       words), the node pool (HG_OCT_NODE_WORDS per node; node 0 is the root,
//                       then blocks of 8 siblings, block b at nodes 1 + 8b ..), then the ring of
//                       free blocks (capacity / 8 words).
#ifndef HG_OCTREE_PARAMS_H
#define HG_OCTREE_PARAMS_H
#include "common/hg_shared.h"

#define HG_OCT_LOCAL_X 64
#define HG_OCT_SCAN_LOCAL_X 256
#define HG_OCT_MAX_DEPTH 12
#define HG_OCT_MAX_CAMERAS 32
#define HG_OCT_MAX_LEVELS 17  // quadtree levels of a 65536-pixel image side
#define HG_OCT_MAX_NODES (1u << 25)  // the largest pool (octree.scan numbers its blocks in 22 bits)

// Camera table entry. Projection: the homogeneous image point of finest-grid point g (integer
// coordinates, 2^maxDepth cells per axis over the cell) is (u, v, w) with
// u = ((p[0]*gx + p[1]*gy) + p[2]*gz) + p[3], v likewise with p[4..7], w with p[8..11] (w is the
// camera-space depth in metres). Floats stored as their bits.
#define HG_OCT_CAM_PROJ 0
#define HG_OCT_CAM_WIDTH 12
#define HG_OCT_CAM_HEIGHT 13
#define HG_OCT_CAM_FLAGS 14  // HG_OCT_CAM_PRESENT | HG_OCT_CAM_ROBOT | HG_OCT_CAM_ABSTAIN
#define HG_OCT_CAM_LEVELS 15
#define HG_OCT_CAM_SIL 16    // word offset of the silhouette pyramid in the pyramids buffer
#define HG_OCT_CAM_ROBOT_OFF 17
#define HG_OCT_CAM_ABSTAIN_OFF 18  // the camera's own "cannot tell" pixels (never background)
#define HG_OCT_CAM_LEVEL 19  // per quadtree level: width, height, pitch, offset, plane
#define HG_OCT_CAM_WORDS (HG_OCT_CAM_LEVEL + 5 * HG_OCT_MAX_LEVELS)
#define HG_OCT_CAM_PRESENT 1u
#define HG_OCT_CAM_ROBOT 2u
#define HG_OCT_CAM_ABSTAIN 4u

// Work list header, written by the host for level 0 each frame and by octree.scan after.
#define HG_OCT_WH_START 0      // levelStart[HG_OCT_MAX_DEPTH + 2] (item index)
#define HG_OCT_WH_COUNT 14     // levelCount[...]
#define HG_OCT_WH_ARGS 28      // IndirectGroups per level (3 words each)
#define HG_OCT_WH_ALLOCS 70    // blocks allocated by the levels so far this frame
#define HG_OCT_WH_RELEASES 71  // blocks released ...
#define HG_OCT_WH_SPLIT 72     // nodes above this depth may split: the host writes maxDepth, octree.scan
                               // lowers it where the frame's node budget runs out (see octree.h)
#define HG_OCT_WH_CHECKED 73   // items the levels so far checked this frame
#define HG_OCT_WH_ROOM 74      // items of level HG_OCT_WH_SPLIT the budget leaves to check; the
                               // rest are left unknown unchecked (the host writes ~0)
#define HG_OCT_WH_WORDS 75

// Work item: a node to visit this frame and what the visit decided.
#define HG_OCT_I_NODE 0    // node index in the pool
#define HG_OCT_I_XY 1      // x | y << 16 at the level's depth
#define HG_OCT_I_ZF 2      // z | HG_OCT_F_* flags
#define HG_OCT_I_STATIC 3  // static occlusion node that covers it
#define HG_OCT_I_CAND 4    // cameras (0..23) that may have a change under it, and (bits 24..31)
                           // cameras whose vote it took over from its parent is stale (octReset);
                           // after octree.check of a node whose children are checked: the same
                           // for its children
#define HG_OCT_I_NEXT 5    // before octree.check: the votes its parent passes (octPassVotes);
                           // after: the released leaves (octGone) of a release;
                           // after octree.scan: the item index of its children's first item
#define HG_OCT_I_ACT 6     // action (HG_OCT_A_*) | statistic bits << 2 (octree.check), then
                           // action | block ordinal << 2 (octree.scan)
#define HG_OCT_ITEM_WORDS 7
// Three of the item's words are reused by a later pass (above): splitting them into one word a
// meaning (10 words an item) measured 5-11 % slower full re-evaluations at depth 9 (more memory
// traffic per item), so the item stays compact.
#define HG_OCT_F_FORCE (1u << 16)    // vote afresh in every camera (a frame that checks everything)
#define HG_OCT_F_FRESH (1u << 17)    // a node allocated this frame: nothing to compare with
#define HG_OCT_F_RELEASE (1u << 18)  // in a subtree released this frame: count it out, release below
#define HG_OCT_ZF_OCC_SHIFT 24u      // after octree.check of a node that splits: its occupied votes
                                     // it may hand its children (bits 24..31, octInheritable)
// Actions on a node's children.
#define HG_OCT_A_NONE 0u
#define HG_OCT_A_CHECK 1u    // its children are checked
#define HG_OCT_A_FRESH 2u    // it splits: a block is allocated and its children checked
#define HG_OCT_A_RELEASE 3u  // its children's block is released with everything below
// Statistic bits of an item (octree.scan sums them per level).
#define HG_OCT_B_CHECKED 1u   // its projections were checked
#define HG_OCT_B_KEPT 2u      // no changed pixel under it: kept with its subtree, untouched
#define HG_OCT_B_CHANGED 4u   // its state or subdivision differs from the previous frame
#define HG_OCT_B_LEAF 8u      // a leaf after the frame (occupied, unknown)
#define HG_OCT_B_OCC 16u
#define HG_OCT_B_UNK 32u
#define HG_OCT_B_OLD_SHIFT 3u // bits 6..8: the same three before the frame
// Where a frame's work goes (item 1 of issue 16; counted per level like the bits above):
#define HG_OCT_B_NEW 512u         // checked as a child its parent split this frame
#define HG_OCT_B_SPLIT_MIXED 1024u // split for a camera's mixed vote over more than 2x2 pixels
#define HG_OCT_B_SPLIT_VIS 2048u  // split for visibility alone (an undecided vote, above unknownDepth)
#define HG_OCT_B_PRUNED 4096u     // a split the votes ask for that could free nothing (octMayFree)
#define HG_OCT_B_EARLY 8192u      // its voting settled before the last camera (octVotingDone)
#define HG_OCT_B_CAM_SHIFT 14u    // bits 14..23: checked for a change under it in camera 0..9
#define HG_OCT_STAT_CAMERAS 10u
#define HG_OCT_STAT_BITS 24u      // the bits octree.scan sums

// Tree header: persistent across frames.
#define HG_OCT_H_NODES 0     // nodes in use
#define HG_OCT_H_OVERFLOW 1  // HG_OCT_OVER_*: the frame ran out of room; the tree is incomplete
#define HG_OCT_OVER_POOL 1u  // ... of nodes in the pool
#define HG_OCT_OVER_WORK 2u  // ... of items in the work list
#define HG_OCT_H_EXTENT 2    // node slots ever used (1 + 8 blocks): the pool's live prefix
#define HG_OCT_H_HEAD 3      // ring position of the first free block
#define HG_OCT_H_FREE 4      // free blocks in the ring
#define HG_OCT_H_BLOCKS 5    // blocks ever allocated (the pool's bump pointer)
#define HG_OCT_H_TAKEN 6     // blocks the last frame took
#define HG_OCT_H_COARSE 7    // the depth at which the last frame's node budget ran out; 0: it did not
#define HG_OCT_H_STATS 8     // per level HG_OCT_STAT_WORDS counts, kept by octree.scan
#define HG_OCT_S_CHECKED 0   // this frame: items with HG_OCT_B_CHECKED
#define HG_OCT_S_KEPT 1      // this frame: ... HG_OCT_B_KEPT
#define HG_OCT_S_CHANGED 2   // this frame: ... HG_OCT_B_CHANGED
#define HG_OCT_S_LEAVES 3    // the tree's leaves at the level
#define HG_OCT_S_OCCUPIED 4  // ... occupied leaves
#define HG_OCT_S_UNKNOWN 5   // ... unknown leaves
#define HG_OCT_S_NEW 6       // this frame: ... HG_OCT_B_NEW
#define HG_OCT_S_SPLIT_MIXED 7
#define HG_OCT_S_SPLIT_VIS 8
#define HG_OCT_S_PRUNED 9
#define HG_OCT_S_EARLY 10
#define HG_OCT_S_CAMERA 11   // HG_OCT_STAT_CAMERAS words: ... checked for a change in camera c
#define HG_OCT_STAT_WORDS 21
#define HG_OCT_HEADER_WORDS (HG_OCT_H_STATS + HG_OCT_STAT_WORDS * (HG_OCT_MAX_DEPTH + 1))

// Node record.
#define HG_OCT_N_CHILD 0   // index of the first of 8 children, 0 for a leaf
#define HG_OCT_N_RESULT 1  // state | HG_OCT_R_FREE_CAM bits
#define HG_OCT_N_VOTES 2   // cameras 0..9's votes on it, HG_OCT_VOTE_BITS each (see octCheckNode)
#define HG_OCT_NODE_WORDS 3

// The tree buffer's records as the host reads them (octree.h: octreeHeader, octreeNode): the
// same words as the offsets above, one meaning per field; octree_passes.cpp checks that the two
// agree. The kernels address words, since GLSL cannot alias a uint[] buffer as structs.
#if defined(__cplusplus)
struct OctreeLevelStats {
  hg_uint checked;   // this frame: items whose projections were checked
  hg_uint kept;      // this frame: subtrees kept untouched (no changed pixel under them)
  hg_uint changed;   // this frame: nodes whose state or subdivision changed
  hg_uint leaves;    // the tree's leaves at the level
  hg_uint occupied;  // ... occupied leaves
  hg_uint unknown;   // ... unknown leaves
  hg_uint fresh;     // this frame: checked as children split this frame
  hg_uint splitMixed;  // this frame: split for a mixed vote (HG_OCT_B_SPLIT_MIXED)
  hg_uint splitVisibility;  // ... for visibility alone
  hg_uint pruned;    // this frame: splits asked for that could free nothing, not made
  hg_uint early;     // this frame: checks whose voting settled before the last camera
  hg_uint cameraChanged[HG_OCT_STAT_CAMERAS];  // this frame: checked for a change in camera c
};
struct OctreeTreeHeader {
  hg_uint nodes;     // nodes in use
  hg_uint overflow;  // HG_OCT_OVER_POOL | HG_OCT_OVER_WORK: the tree is incomplete
  hg_uint extent;    // node slots ever used: nodes are [0, extent)
  hg_uint ringHead;  // ring position of the first free block
  hg_uint ringFree;  // free blocks in the ring
  hg_uint blocks;    // blocks ever allocated
  hg_uint taken;     // blocks the last frame took
  hg_uint coarse;    // the depth at which the node budget ran out (0: the frame was whole)
  OctreeLevelStats levels[HG_OCT_MAX_DEPTH + 1];
};
// The work item as the host writes the root's (the fields' meanings by pass as above).
struct OctreeWorkItem {
  hg_uint node;
  hg_uint xy;
  hg_uint zf;
  hg_uint staticNode;
  hg_uint candidates;  // then the changed cameras
  hg_uint next;        // the released leaves, then the children's first item
  hg_uint action;      // action | statistic bits, then action | block ordinal
};
struct OctreeNodeRecord {
  hg_uint firstChild;  // the first of 8 children, 0 for a leaf
  hg_uint result;      // state (bits 0..1) | the camera that freed it + 1 (HG_OCT_R_FREE_CAM_SHIFT)
  hg_uint votes;       // cameras 0..9's vote codes, HG_OCT_VOTE_BITS each
  hg_uint state() const { return result & 3u; }
};
#endif

// Vote codes kept per node and camera, so that a node re-checked for a change in some cameras
// takes the others' votes from its previous self.
#define HG_OCT_VOTE_BITS 3u
#define HG_OCT_VOTE_CAMERAS 10u
#define HG_OCT_VOTE_NONE 7u         // not taken (or no longer valid)
#define HG_OCT_VOTES_NONE 0x3FFFFFFFu  // every camera's HG_OCT_VOTE_NONE

// States (as hg::OctState).
#define HG_OCT_FREE 0u
#define HG_OCT_OCCUPIED 1u
#define HG_OCT_MIXED 2u
#define HG_OCT_UNKNOWN 3u
#define HG_OCT_R_FREE_CAM_SHIFT 8u  // bits 8..13 of a free node: the camera that freed it, + 1
#define HG_OCT_MASK_CAMERAS 24u      // cameras with a bit in HG_OCT_I_CAND
#define HG_OCT_INHERIT_CAMERAS 8u    // cameras whose votes children may take over (octInheritable)
#define HG_OCT_RESET_SHIFT 24u       // ... and their bits in HG_OCT_I_CAND: re-vote (octReset)

// octree.check / octree.emit: one invocation per item of level `depth`, dispatched indirectly.
// octree.scan: one workgroup; numbers the level's actions (the children's items, the blocks
// allocated and released, all in item order so that every backend lays out the same tree),
// sizes level depth + 1 and keeps the level's statistics.
HG_STRUCT(OctreeLevelParams) {
  hg_uint depth;
  hg_uint maxDepth;
  hg_uint unknownDepth;  // deepest level split for visibility reasons only (see octree.h)
  hg_uint cameras;
  hg_uint capacity;      // nodes the pool holds (1 + 8 blocks)
  hg_uint items;         // items the work buffer holds
  hg_uint freeVotes;     // k: free votes a node needs (of the cameras that see it; see octree.h)
  hg_uint majority;      // 1: the free votes must also outnumber the cameras seeing foreground on it
  hg_uint budget;        // nodes a frame checks before it stops refining (0: no budget; see octree.h)
  hg_uint pad0;
};

// octree.robot: one camera's robot pyramid (buffer 1, as the quadtree family built it on the
// device) into the pyramids buffer (buffer 2) at the camera's robot offset, its change plane
// OR-ed into the silhouette's (what the host's OctreeInputs::packPyramids does for a pyramid
// it holds). Buffer 0 is the camera table; a camera whose entry lacks PRESENT or ROBOT is left
// alone. One invocation per word position of a level (its three planes' words at once).
#define HG_OCT_ROBOT_LOCAL_X 256
HG_STRUCT(OctreeRobotParams) {
  hg_uint camera;
  hg_uint words;  // word positions of the camera's pyramid: the sum of its levels' planes
  hg_uint pad0;
  hg_uint pad1;
};

#endif
