// Parameter blocks of the util family: tiny kernels that exercise the device interface itself
// (dispatch overhead, bindings and parameters, indirect dispatch).
#ifndef HG_UTIL_PARAMS_H
#define HG_UTIL_PARAMS_H
#include "common/hg_shared.h"

#define HG_UTIL_LOCAL_X 64

// util.iota: out[i] = i * scale + offset for i < count (buffer 0, uints).
HG_STRUCT(UtilIotaParams) {
  hg_uint count;
  hg_uint scale;
  hg_uint offset;
  hg_uint pad;
};

// util.add: dst[i] += src[i] for i < count (buffer 0 src, buffer 1 dst).
// util.groups_for: reads a count from buffer 0 [0] and writes IndirectGroups {ceil(count /
// perGroup), 1, 1} to buffer 1 at word `outWord` (one invocation).
HG_STRUCT(UtilCountParams) {
  hg_uint count;
  hg_uint perGroup;
  hg_uint outWord;
  hg_uint pad;
};
#endif
