// The one dialect every family's _core.h is written in: the common subset of C++, OpenCL C and
// GLSL, so that a family's CPU reference and both GPU kernels compute from one text.
//
//   HG_FN            before a core function (inline where the language has it)
//   HG_U/HG_I/HG_F   conversions to hg_uint, hg_int, float
//   HG_AS_FLOAT(u)   the float whose bits are u;  HG_FLOORF(x) floor
//   HG_PRECISE       before a float variable whose operations must not be contracted (GLSL
//                    `precise`; C++ builds with -ffp-contract=off, OpenCL with FP_CONTRACT OFF)
//   HG_PARAM(decl)   a buffer parameter, `decl,` in C++ and OpenCL C (a global pointer there),
//                    nothing in GLSL, where the kernel declares the buffer under that name
//   HG_ARG(name)     the matching argument
//   HG_UNROLL        before a loop of a small constant trip count that must be unrolled
//   HG_CORE_BEGIN / HG_CORE_END   around a core's functions (namespace hg in C++)
//   HG_GLSL          defined in GLSL, where each kernel declares only its own buffers: a core
//                    guards functions that touch one kernel's buffers with that KERNEL_* define
// Buffer declarations, workgroup plumbing and entry points stay in the .comp / .cl / _ref.cpp.
#ifndef HG_PORT_H
#define HG_PORT_H
#include "common/hg_shared.h"

#if defined(__cplusplus)
#include <bit>
#include <cmath>
#define HG_FN inline
#define HG_U(x) static_cast<hg_uint>(x)
#define HG_I(x) static_cast<hg_int>(x)
#define HG_F(x) static_cast<float>(x)
#define HG_AS_FLOAT(u) std::bit_cast<float>(static_cast<hg_uint>(u))
#define HG_AS_UINT(f) std::bit_cast<hg_uint>(static_cast<float>(f))
#define HG_FLOORF(x) std::floor(x)
#define HG_SQRTF(x) std::sqrt(static_cast<float>(x))
// Comparisons rather than std::fmin/fmax, which are library calls where NaN must be honoured:
// no core feeds them a NaN.
inline float hg_minf(float a, float b) { return b < a ? b : a; }
inline float hg_maxf(float a, float b) { return a < b ? b : a; }
#define HG_MINF(a, b) hg_minf(static_cast<float>(a), static_cast<float>(b))
#define HG_MAXF(a, b) hg_maxf(static_cast<float>(a), static_cast<float>(b))
#define HG_ABSF(x) std::fabs(static_cast<float>(x))
#define HG_POPCOUNT(x) static_cast<hg_uint>(std::popcount(static_cast<hg_uint>(x)))
#define HG_PRECISE
#define HG_UNROLL _Pragma("GCC unroll 16")
#define HG_PARAM(decl) [[maybe_unused]] decl,
#define HG_ARG(name) name,
#define HG_CORE_BEGIN namespace hg {
#define HG_CORE_END }
#elif defined(__OPENCL_VERSION__)
#pragma OPENCL FP_CONTRACT OFF
#define HG_FN inline
#define HG_U(x) ((hg_uint)(x))
#define HG_I(x) ((hg_int)(x))
#define HG_F(x) ((float)(x))
#define HG_AS_FLOAT(u) as_float((uint)(u))
#define HG_AS_UINT(f) as_uint((float)(f))
#define HG_FLOORF(x) floor(x)
#define HG_SQRTF(x) sqrt((float)(x))
#define HG_MINF(a, b) fmin((float)(a), (float)(b))
#define HG_MAXF(a, b) fmax((float)(a), (float)(b))
#define HG_ABSF(x) fabs((float)(x))
#define HG_POPCOUNT(x) popcount((uint)(x))
#define HG_PRECISE
#define HG_UNROLL __attribute__((opencl_unroll_hint))
#define HG_PARAM(decl) global decl,
#define HG_ARG(name) name,
#define HG_CORE_BEGIN
#define HG_CORE_END
#else  // GLSL
#define HG_GLSL 1
#define HG_FN
#define HG_U(x) uint(x)
#define HG_I(x) int(x)
#define HG_F(x) float(x)
#define HG_AS_FLOAT(u) uintBitsToFloat(uint(u))
#define HG_AS_UINT(f) floatBitsToUint(float(f))
#define HG_FLOORF(x) floor(x)
#define HG_SQRTF(x) sqrt(float(x))
#define HG_MINF(a, b) min(float(a), float(b))
#define HG_MAXF(a, b) max(float(a), float(b))
#define HG_ABSF(x) abs(float(x))
#define HG_POPCOUNT(x) uint(bitCount(uint(x)))
#define HG_PRECISE precise
#define HG_UNROLL [[unroll]]  // the kernel enables GL_EXT_control_flow_attributes
#define HG_PARAM(decl)
#define HG_ARG(name)
#define HG_CORE_BEGIN
#define HG_CORE_END
#endif

#endif
