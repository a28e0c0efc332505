#pragma once
// A frame-time budget for the octree, as a node budget sized frame by frame (issue 16): the
// kernels bound a frame's work in nodes checked (OctreeGrid::nodeBudget), deterministically;
// this turns a target in milliseconds into that bound from what the last frames cost.
//
// The first budget comes from the cost of a checked node (ms per node over frames that checked
// enough nodes to say) and an assumed overshoot (the level where a budget runs out is checked
// whole: up to about 9x the budget, typically 2-3x); after that the budget follows the frames'
// times: scaled by target / time when a frame overran (at most halved), and grown the same way,
// at most doubled, when a budgeted frame came in well under (a frame has a fixed cost besides its
// nodes, so a per-node model alone would budget too tight). Before the first frame nothing is
// known and the frame runs whole; after a frame that finished inside the target without hitting
// its budget, the budget is lifted (it would only cost precision).
#include <algorithm>
#include <cstdint>

namespace hg {

class FrameBudget {
 public:
  explicit FrameBudget(double targetMs) : targetMs_(targetMs) {}

  // Nodes the next frame may check (0: no budget).
  uint32_t nodes() const { return nodes_; }

  // What the frame cost: the octree's time, the nodes it checked, and whether its budget stopped
  // its refinement.
  void observe(double octreeMs, uint64_t checked, bool coarse) {
    if (checked >= kMinNodes && octreeMs > 0) {
      const double cost = octreeMs / double(checked);
      msPerNode_ = msPerNode_ > 0 ? 0.7 * msPerNode_ + 0.3 * cost : cost;
    }
    if (!coarse && octreeMs <= targetMs_) {
      nodes_ = 0;  // inside the target without a budget's help
      return;
    }
    double n = 0;
    if (nodes_ == 0) {
      if (msPerNode_ <= 0) return;
      n = targetMs_ / (msPerNode_ * kFirstOvershoot);
    } else if (octreeMs > targetMs_) {
      n = double(nodes_) * std::max(0.5, 0.9 * targetMs_ / octreeMs);
    } else if (octreeMs < 0.8 * targetMs_) {
      n = double(nodes_) * std::min(2.0, 0.9 * targetMs_ / std::max(octreeMs, 1e-9));
    } else {
      n = double(nodes_);
    }
    nodes_ = uint32_t(std::clamp(n, double(kMinNodes), 4.0e9));
  }

  double msPerNode() const { return msPerNode_; }

  // Fewer checks than this say little about the cost per node, and a budget below it would
  // leave the tree coarser than its top levels.
  static constexpr uint32_t kMinNodes = 4096;
  static constexpr double kFirstOvershoot = 3.0;

 private:
  double targetMs_;
  double msPerNode_ = 0;
  uint32_t nodes_ = 0;
};

}  // namespace hg
