#include "engine/error.h"
#include "quadtree/quadtree.h"

namespace hg {

const char* nodeStateName(NodeState s) {
  switch (s) {
    case NodeState::Empty: return "empty";
    case NodeState::Full: return "full";
    case NodeState::Mixed: return "mixed";
  }
  return "?";
}

QuadtreeLayout::QuadtreeLayout(uint32_t width, uint32_t height) : width_(width), height_(height) {
  if (width == 0 || height == 0 || width > 65536 || height > 65536)
    throw InputError("quadtree: image size " + std::to_string(width) + "x" +
                     std::to_string(height) + " outside 1..65536");
  uint32_t w = width, h = height, offset = 0;
  for (;;) {
    QuadtreeLevel l;
    l.width = w;
    l.height = h;
    l.pitch = (w + 31) / 32;
    l.plane = l.pitch * h;
    l.offset = offset;
    offset += 3 * l.plane;
    levels_.push_back(l);
    if (w == 1 && h == 1) break;
    w = (w + 1) / 2;
    h = (h + 1) / 2;
  }
  words_ = offset;
}

QuadtreeBaseParams QuadtreeLayout::baseParams(bool hasPrevious) const {
  const QuadtreeLevel& l = levels_.at(0);
  QuadtreeBaseParams p{width_, height_, l.pitch, l.plane, hasPrevious ? 1u : 0u, 0, 0, 0};
  if (levels_.size() > 1) {
    p.level1Offset = levels_[1].offset;
    p.level1Pitch = levels_[1].pitch;
    p.level1Height = levels_[1].height;
  }
  return p;
}

std::array<uint32_t, 2> QuadtreeLayout::baseGrid() const {
  return {(levels_[0].pitch + 1) / 2, (height_ + 1) / 2};
}

QuadtreeReduceParams QuadtreeLayout::reduceParams(uint32_t dstLevel) const {
  const QuadtreeLevel& s = levels_.at(dstLevel - 1);
  const QuadtreeLevel& d = levels_.at(dstLevel);
  return {s.offset, s.pitch, s.height, s.plane, d.offset, d.pitch, d.height, d.plane};
}

}  // namespace hg
