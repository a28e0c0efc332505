// Lets one struct definition serve C++, OpenCL C and GLSL alike, so a parameter block has a
// single definition that all three implementations of a kernel include. Only 32-bit scalar
// fields are used: their layout is identical under std430, push constants, OpenCL and C++.
#ifndef HG_SHARED_H
#define HG_SHARED_H

#if defined(__cplusplus)
#include <cstdint>
typedef uint32_t hg_uint;
typedef int32_t hg_int;
#define HG_STRUCT(name) struct name
#elif defined(__OPENCL_VERSION__)
typedef uint hg_uint;
typedef int hg_int;
#define HG_STRUCT(name) \
  typedef struct name name; \
  struct name
#else  // GLSL
#define hg_uint uint
#define hg_int int
#define HG_STRUCT(name) struct name
#endif

#endif
