// The quadtree family in OpenCL C: entry points around quadtree_core.h, which holds the per-word
// logic shared with the GLSL version and the reference (quadtree_ref.cpp).
#include "quadtree/quadtree_core.h"

__attribute__((reqd_work_group_size(HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1)))
kernel void quadtree_base(global const uint* maskWords, global const uint* prevWords,
                          global uint* outWords, const QuadtreeBaseParams p) {
  qtBase(maskWords, prevWords, outWords, p, (uint)get_global_id(0), (uint)get_global_id(1));
}

__attribute__((reqd_work_group_size(HG_QUADTREE_LOCAL_X, HG_QUADTREE_LOCAL_Y, 1)))
kernel void quadtree_reduce(global uint* pyr, const QuadtreeReduceParams p) {
  qtReduce(pyr, p, (uint)get_global_id(0), (uint)get_global_id(1));
}
