// The util family in OpenCL C.
#include "util/util_params.h"

__attribute__((reqd_work_group_size(HG_UTIL_LOCAL_X, 1, 1)))
kernel void util_empty(void) {}

__attribute__((reqd_work_group_size(HG_UTIL_LOCAL_X, 1, 1)))
kernel void util_iota(global uint* outv, const UtilIotaParams p) {
  uint i = get_global_id(0);
  if (i < p.count) outv[i] = i * p.scale + p.offset;
}

__attribute__((reqd_work_group_size(HG_UTIL_LOCAL_X, 1, 1)))
kernel void util_add(global const uint* src, global uint* dst, const UtilCountParams p) {
  uint i = get_global_id(0);
  if (i < p.count) dst[i] += src[i];
}

__attribute__((reqd_work_group_size(HG_UTIL_LOCAL_X, 1, 1)))
kernel void util_groups_for(global const uint* countv, global uint* args, const UtilCountParams p) {
  if (get_global_id(0) != 0) return;
  uint n = countv[0];
  args[p.outWord + 0] = (n + p.perGroup - 1) / p.perGroup;
  args[p.outWord + 1] = 1;
  args[p.outWord + 2] = 1;
}
