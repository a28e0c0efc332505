#pragma once
// Read-only queries over an octree as the octree kernels lay it out (kernels/octree/
// octree_params.h): node states and children, the leaf at a point, the occupied leaves, and the
// statistics octree.scan keeps in the header. What exports, scoring, previews and (later)
// distance queries read; it borrows the words, so the owner (a Reconstruction snapshot, an
// OctreeUpdate between frames) decides how long they live.
#include <cstdint>
#include <span>

#include "engine/geometry.h"
#include "kernels/octree/octree.h"

namespace hg {

// Occupied: some camera sees foreground over the node and none sees it free. Unknown: no camera
// could judge it (out of view, behind the arm or a static obstacle): not free either.
enum class OctState : uint8_t { Free = 0, Occupied = 1, Mixed = 2, Unknown = 3 };

struct OctNode {
  uint32_t firstChild = 0;  // 8 consecutive children; 0 for a leaf
  OctState state = OctState::Unknown;
};

struct OctreeStats {
  uint64_t visited = 0;     // nodes whose votes were taken this frame
  uint64_t changed = 0;     // nodes whose state changed
  uint64_t kept = 0;        // subtrees kept without a check (no changed pixel under them)
  uint64_t leaves = 0, occupiedLeaves = 0, unknownLeaves = 0, nodes = 0;
  double occupiedVolume = 0, unknownVolume = 0;  // m^3
  uint32_t coarseDepth = 0;  // the depth at which the node budget ran out (0: the tree is whole)
  double ms = 0;        // the whole update on the host's clock: uploads, levels, download
  double deviceMs = 0;  // the levels' passes on the device's clock
};

class OctreeView {
 public:
  OctreeView() = default;
  // `tree`: header and nodes; the root is `root`, split in halves along every axis.
  OctreeView(std::span<const uint32_t> tree, const Box3& root, uint32_t maxDepth, uint32_t unknownDepth)
      : tree_(tree), root_(root), maxDepth_(maxDepth), unknownDepth_(unknownDepth) {}

  // Node n (0 is the root; before the first frame the root is unknown).
  OctNode node(uint32_t n) const {
    if (tree_.empty()) return {};
    const OctreeNodeRecord r = octreeNode(tree_, n);
    return {r.firstChild, OctState(r.state())};
  }
  uint32_t maxDepth() const { return maxDepth_; }
  uint32_t unknownDepth() const { return unknownDepth_; }
  const Box3& root() const { return root_; }
  std::span<const uint32_t> words() const { return tree_; }

  // The state of the leaf holding point p (Unknown outside the cell).
  OctState stateAt(const Eigen::Vector3d& p) const;
  // The leaf holding point p inside the cell: its node index, and its box and depth if asked.
  uint32_t leafAt(const Eigen::Vector3d& p, Box3* box = nullptr, uint32_t* depth = nullptr) const;
  // Node n's vote word (cameras 0..9's votes as octree_core.h keeps them).
  uint32_t votes(uint32_t n) const { return tree_.empty() ? HG_OCT_VOTES_NONE : octreeNode(tree_, n).votes; }
  // Calls f(box, depth) for every occupied leaf, in pre-order.
  template <class F>
  void forEachOccupiedLeaf(F&& f) const {
    walk(0, 0, 0, 0, 0, [&](uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z) {
      const OctNode node = this->node(n);
      if (node.firstChild == 0 && node.state == OctState::Occupied) f(box(d, x, y, z), d);
    });
  }
  Box3 box(uint32_t depth, uint32_t x, uint32_t y, uint32_t z) const;
  // The counts octree.scan kept in the header, and the volumes they make (timings left 0).
  OctreeStats stats() const;

 private:
  template <class F>
  void walk(uint32_t n, uint32_t d, uint32_t x, uint32_t y, uint32_t z, F&& f) const {
    f(n, d, x, y, z);
    if (const uint32_t c = node(n).firstChild)
      for (uint32_t i = 0; i < 8; ++i)
        walk(c + i, d + 1, 2 * x + (i & 1), 2 * y + ((i >> 1) & 1), 2 * z + (i >> 2), f);
  }

  std::span<const uint32_t> tree_;
  Box3 root_;
  uint32_t maxDepth_ = 0, unknownDepth_ = 0;
};

}  // namespace hg
