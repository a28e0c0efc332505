// Parameter blocks of the quadtree family, shared by the GLSL, OpenCL C and C++ implementations.
//
// Pyramid layout (one buffer of 32-bit words). Level l has ceil(W/2^l) x ceil(H/2^l) nodes; the
// top level is 1x1. Each level stores three bit planes, one bit per node, rows of `pitch` words
// (32 nodes per word, node x at bit x%32 of word x/32):
//   any: some in-image pixel under the node is set      (empty = !any)
//   all: every in-image pixel under the node is set     (full  = all, mixed = any && !all)
//   chg: some in-image pixel under the node changed since the previous frame
// Level 0 is the pixels themselves (any == all). A pixel is set when its mask byte is non-zero:
// undecided values count as foreground/robot, the conservative reading for both uses.
// Padding: nodes beyond a level's width (the tail bits of each row's last word) hold the
// neutral values any=0, all=1, chg=0, so they never change a parent's state; a border node's
// state is therefore over its in-image pixels only.
#ifndef HG_QUADTREE_PARAMS_H
#define HG_QUADTREE_PARAMS_H
#include "common/hg_shared.h"

#define HG_QUADTREE_LOCAL_X 16
#define HG_QUADTREE_LOCAL_Y 4

// quadtree.base: mask bytes (buffer 0) and the previous pyramid (buffer 1) -> levels 0 and 1
// of the pyramid (buffer 2). One invocation per level-1 word (x, y): it builds the 2x2 level-0
// words under it and reduces them in registers, so level 0 is never read back. Grid:
// ceil(pitch/2) x ceil(height/2). level1Pitch == 0 means the image has no level 1 (1x1).
HG_STRUCT(QuadtreeBaseParams) {
  hg_uint width;        // image width in pixels
  hg_uint height;       // image height in pixels
  hg_uint pitch;        // words per row of level 0
  hg_uint plane;        // words per plane of level 0 (pitch * height)
  hg_uint hasPrevious;  // 0: no previous frame, every in-image pixel counts as changed
  hg_uint level1Offset;
  hg_uint level1Pitch;
  hg_uint level1Height;
};

// quadtree.reduce: level l -> level l+1 within one pyramid buffer (buffer 0). One invocation per
// destination word. Offsets are in words, of the level's `any` plane; all = +plane, chg = +2*plane.
HG_STRUCT(QuadtreeReduceParams) {
  hg_uint srcOffset;
  hg_uint srcPitch;
  hg_uint srcHeight;
  hg_uint srcPlane;
  hg_uint dstOffset;
  hg_uint dstPitch;
  hg_uint dstHeight;
  hg_uint dstPlane;
};

#endif
