// The global registry lives here rather than in engine/ so that the engine does not depend on
// the kernel families, while every program that links the kernels sees all of them.
#include "kernels/kernels.h"

namespace hg {

const KernelRegistry& KernelRegistry::global() {
  static const KernelRegistry registry = [] {
    KernelRegistry r;
    registerUtilKernels(r);
    registerQuadtreeKernels(r);
    registerRasterKernels(r);
    registerSegmentKernels(r);
    registerOctreeKernels(r);
    return r;
  }();
  return registry;
}

}  // namespace hg
