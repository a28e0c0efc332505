#pragma once
// The CPU backend's paths of the segment family: the same bytes as the reference, sixteen
// pixels per AVX2 instruction (16-bit lanes), chosen at run time; without AVX2 they run the
// reference arithmetic.
#include "engine/kernel_registry.h"

namespace hg {

void segmentBnnFast(const CpuKernelArgs& a);
void segmentSpatialFast(const CpuKernelArgs& a);
void segmentAbstainFast(const CpuKernelArgs& a);
void segmentCompensateFast(const CpuKernelArgs& a);

}  // namespace hg
