// CPU reference of the octree family, the recursive reference walk, and the registration.
#include <cstring>
#include <stdexcept>

#include "engine/kernel_registry.h"
#include "kernels/kernels.h"
#include "octree/octree.cl.h"
#include "octree/octree.h"
#include "octree/octree_core.h"
#include "octree/octree_fast.h"
#include "octree/octree_robot.h"
#if HG_HAVE_SPIRV
#include "octree/octree_check.spv.h"
#include "octree/octree_emit.spv.h"
#include "octree/octree_robot.spv.h"
#include "octree/octree_scan.spv.h"
#endif

namespace hg {
namespace {

struct Bufs {
  const uint32_t *cam, *pyr, *sta;
  uint32_t *work, *tree;
};

Bufs bufs(const CpuKernelArgs& a) {
  return {a.buffers[0].as<const uint32_t>(), a.buffers[1].as<const uint32_t>(), a.buffers[2].as<const uint32_t>(),
          a.buffers[3].as<uint32_t>(), a.buffers[4].as<uint32_t>()};
}

template <class F>
void forEachInvocation(const CpuKernelArgs& a, F&& f) {
  for (uint32_t g = a.groupBegin; g < a.groupEnd; ++g) {
    const uint32_t base = a.groupId(g)[0] * a.localSize[0];
    for (uint32_t l = 0; l < a.localSize[0]; ++l) f(base + l);
  }
}

void checkRef(const CpuKernelArgs& a) {
  const Bufs b = bufs(a);
  const auto& p = a.param<OctreeLevelParams>();
  forEachInvocation(a, [&](uint32_t i) { octCheckNode(b.cam, b.pyr, b.sta, b.work, b.tree, p, i); });
}

void emitRef(const CpuKernelArgs& a) {
  const Bufs b = bufs(a);
  const auto& p = a.param<OctreeLevelParams>();
  forEachInvocation(a, [&](uint32_t i) { octEmitNode(b.cam, b.pyr, b.sta, b.work, b.tree, p, i); });
}

// The level's actions numbered in item order, and its statistics.
void scanRef(const CpuKernelArgs& a) {
  if (a.groupBegin != 0) return;  // one workgroup does it all
  const Bufs b = bufs(a);
  const auto& p = a.param<OctreeLevelParams>();
  const uint32_t start = b.work[HG_OCT_WH_START + p.depth], next = start + b.work[HG_OCT_WH_COUNT + p.depth];
  OctScanCounts n = octScanCount(b.work, b.tree, start, next);
  n.allocs += b.work[HG_OCT_WH_ALLOCS];
  n.releases += b.work[HG_OCT_WH_RELEASES];
  octScanNumber(b.work, b.tree, start, next, next, b.work[HG_OCT_WH_ALLOCS], b.work[HG_OCT_WH_RELEASES]);
  octScanLevel(b.work, b.tree, p, next, n);
}

void robotRef(const CpuKernelArgs& a) {
  const auto* cam = a.buffers[0].as<const uint32_t>();
  const auto* robot = a.buffers[1].as<const uint32_t>();
  auto* pyr = a.buffers[2].as<uint32_t>();
  const auto& p = a.param<OctreeRobotParams>();
  forEachInvocation(a, [&](uint32_t i) { octMergeRobotWord(cam, robot, pyr, p, i); });
}

// The recursive walk: node (x, y, z) at depth d decided afresh, children in octant order.
struct Walk {
  const OctreeInputs& in;
  const OctreeStaticNodes& sta;
  std::vector<uint32_t> pyr;
  std::vector<uint8_t> out;
  void visit(uint32_t d, uint32_t x, uint32_t y, uint32_t z, uint32_t st, uint32_t pass) {
    const OctreeLevelParams p = in.params(d, 0, 0);
    const uint32_t span = 1u << (p.maxDepth - d);
    const OctDecision dec = octDecide(in.cameraTable().data(), pyr.data(), sta.data(), p, x * span, y * span,
                                      z * span, span, st, pass);
    out.push_back(uint8_t(dec.state));
    if (dec.state != HG_OCT_MIXED) return;
    const uint32_t stChild = sta[3 * st];
    for (uint32_t k = 0; k < 8; ++k)
      visit(d + 1, 2 * x + (k & 1), 2 * y + ((k >> 1) & 1), 2 * z + (k >> 2), stChild ? stChild + k : st, dec.pass);
  }
};

void preorder(std::span<const uint32_t> tree, uint32_t n, uint32_t depth, std::vector<uint8_t>& out) {
  const OctreeNodeRecord node = octreeNode(tree, n);
  out.push_back(uint8_t(node.state()));
  if (const uint32_t c = node.firstChild) {
    // Children are a block of the pool's live prefix; anything else is a corrupt tree.
    const uint32_t extent = octreeHeader(tree).extent;
    if (depth >= HG_OCT_MAX_DEPTH || c % 8 != 1 || uint64_t(c) + 8 > extent)
      throw std::runtime_error("octree: node " + std::to_string(n) + " has children at " + std::to_string(c) +
                               " in a pool of " + std::to_string(extent) + " nodes");
    for (uint32_t k = 0; k < 8; ++k) preorder(tree, c + k, depth + 1, out);
  }
}

}  // namespace

OctreeTreeHeader octreeHeader(std::span<const uint32_t> tree) {
  if (tree.size() < HG_OCT_HEADER_WORDS) throw std::invalid_argument("octree: truncated tree");
  OctreeTreeHeader h;
  std::memcpy(&h, tree.data(), sizeof h);
  return h;
}

std::vector<uint8_t> octreePreorder(std::span<const uint32_t> tree) {
  std::vector<uint8_t> out;
  const uint32_t n = octreeHeader(tree).extent;
  if (tree.size() < octreeWords(n)) throw std::runtime_error("octree: truncated tree");
  if (n > 0) preorder(tree, 0, 0, out);
  return out;
}

std::vector<uint8_t> octreeReferencePreorder(const OctreeInputs& inputs, const OctreeStaticNodes& statics) {
  Walk w{inputs, statics, inputs.packedPyramids(), {}};
  w.visit(0, 0, 0, 0, 0, HG_OCT_VOTES_NONE);
  return std::move(w.out);
}

namespace {

void registerOctreeKernels(KernelRegistry& r) {
  auto k = [&](const char* name, uint32_t local, CpuKernelFn fn, std::span<const uint32_t> spirv, const char* entry,
               CpuKernelFn fast = nullptr, uint32_t parallelFrom = 0) {
    addKernel(r, {.name = name, .buffers = 5, .paramBytes = sizeof(OctreeLevelParams), .localX = local,
                  .reference = fn, .fast = fast, .spirv = spirv, .openclSource = hg_cl_octree, .openclEntry = entry,
                  .cpuParallelFrom = parallelFrom});
  };
  // A check projects a node into every camera (about a microsecond each): two workgroups already
  // pay for a second thread, so the small top levels use both cores too.
  k("octree.check", HG_OCT_LOCAL_X, checkRef, HG_SPV(hg_spv_octree_check), "octree_check", octreeCheckFast(),
    2 * HG_OCT_LOCAL_X);
  k("octree.scan", HG_OCT_SCAN_LOCAL_X, scanRef, HG_SPV(hg_spv_octree_scan), "octree_scan");
  k("octree.emit", HG_OCT_LOCAL_X, emitRef, HG_SPV(hg_spv_octree_emit), "octree_emit");
  addKernel(r, {.name = "octree.robot", .buffers = 3, .paramBytes = sizeof(OctreeRobotParams),
                .localX = HG_OCT_ROBOT_LOCAL_X, .reference = robotRef, .spirv = HG_SPV(hg_spv_octree_robot),
                .openclSource = hg_cl_octree, .openclEntry = "octree_robot"});
}

}  // namespace

HG_KERNEL_FAMILY(octree, registerOctreeKernels);

}  // namespace hg
