#include <algorithm>
#include <cstring>
#include <stdexcept>

#include "engine/error.h"
#include "quadtree/quadtree.h"
#include "quadtree/quadtree_core.h"

namespace hg {

QuadtreePyramid::QuadtreePyramid(QuadtreeLayout layout, std::vector<uint32_t> words)
    : layout_(std::move(layout)), words_(std::move(words)) {
  if (words_.size() != layout_.words())
    throw std::invalid_argument("quadtree pyramid: " + std::to_string(words_.size()) +
                                " words for a layout of " + std::to_string(layout_.words()));
}

bool QuadtreePyramid::bit(uint32_t level, uint32_t planeIndex, uint32_t x, uint32_t y) const {
  const QuadtreeLevel& l = layout_.level(level);
  const uint32_t w = words_[l.offset + planeIndex * l.plane + y * l.pitch + x / 32];
  return (w >> (x % 32)) & 1u;
}

NodeState QuadtreePyramid::state(uint32_t level, uint32_t x, uint32_t y) const {
  if (bit(level, 1, x, y)) return NodeState::Full;
  return bit(level, 0, x, y) ? NodeState::Mixed : NodeState::Empty;
}

bool QuadtreePyramid::changed(uint32_t level, uint32_t x, uint32_t y) const {
  return bit(level, 2, x, y);
}

void QuadtreePyramid::rebaseChanges(const QuadtreePyramid* previous) {
  if (previous && !(previous->layout_ == layout_))
    throw std::invalid_argument("quadtree pyramid: rebased on a pyramid of another size");
  const QuadtreeLevel& l0 = layout_.level(0);
  for (uint32_t y = 0; y < l0.height; ++y)
    for (uint32_t wx = 0; wx < l0.pitch; ++wx) {
      const uint32_t n = std::min(32u, layout_.width() - wx * 32);
      const uint32_t valid = n >= 32 ? 0xffffffffu : ((1u << n) - 1u);
      const uint32_t i = y * l0.pitch + wx;
      words_[2 * l0.plane + i] = previous ? (words_[i] ^ previous->words_[i]) & valid : valid;
    }
  for (uint32_t l = 1; l < layout_.levelCount(); ++l) {
    const QuadtreeReduceParams p = layout_.reduceParams(l);
    for (uint32_t y = 0; y < p.dstHeight; ++y)
      for (uint32_t wx = 0; wx < p.dstPitch; ++wx) qtReduce(words_.data(), p, wx, y);
  }
}

QuadtreePyramid QuadtreePyramid::coarsened(uint32_t level, const QuadtreePyramid* previous) const {
  level = std::min(level, layout_.topLevel());
  const QuadtreeLevel& L = layout_.level(level);
  std::vector<uint8_t> m(size_t(layout_.width()) * layout_.height(), 0);
  for (uint32_t by = 0; by < L.height; ++by)
    for (uint32_t bx = 0; bx < L.width; ++bx) {
      if (!((words_[L.offset + by * L.pitch + bx / 32] >> (bx % 32)) & 1u)) continue;
      const uint32_t x0 = bx << level, y0 = by << level;
      const uint32_t x1 = std::min(layout_.width(), x0 + (1u << level)), y1 = std::min(layout_.height(), y0 + (1u << level));
      for (uint32_t y = y0; y < y1; ++y) std::memset(&m[size_t(y) * layout_.width() + x0], 255, x1 - x0);
    }
  if (previous && !(previous->layout_ == layout_)) previous = nullptr;
  return QuadtreePyramid(layout_, quadtreeReference(layout_, m.data(), previous ? previous->words_.data() : nullptr));
}

void QuadtreePyramid::clearChanges() {
  for (uint32_t l = 0; l < layout_.levelCount(); ++l) {
    const QuadtreeLevel& lv = layout_.level(l);
    std::fill_n(words_.begin() + lv.offset + 2 * lv.plane, lv.plane, 0u);
  }
}

std::vector<uint8_t> QuadtreePyramid::mask() const {
  std::vector<uint8_t> m;
  mask(m);
  return m;
}

void QuadtreePyramid::mask(std::vector<uint8_t>& m) const {
  const uint32_t w = layout_.width();
  m.resize(size_t(w) * layout_.height());
  const QuadtreeLevel& l0 = layout_.level(0);
  for (uint32_t y = 0; y < layout_.height(); ++y) {
    uint8_t* row = m.data() + size_t(y) * w;
    for (uint32_t wx = 0; wx < l0.pitch; ++wx) {
      const uint32_t bits = words_[y * l0.pitch + wx];
      const uint32_t x0 = wx * 32, n = std::min(32u, w - x0);
      if (bits == 0 || bits == 0xffffffffu) {
        std::memset(row + x0, bits ? 255 : 0, n);
        continue;
      }
      for (uint32_t i = 0; i < n; ++i) row[x0 + i] = ((bits >> i) & 1u) ? 255 : 0;
    }
  }
}

namespace {

struct Clipped {
  int x0, y0, x1, y1;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
};

Clipped clip(PixelRect r, const QuadtreeLayout& l) {
  return {std::max(r.x0, 0), std::max(r.y0, 0), std::min(r.x1, int(l.width())),
          std::min(r.y1, int(l.height()))};
}

// Calls visit(level, x, y, fullyInside) top-down over the nodes overlapping `r`; visit returns
// whether to descend into the node's children.
template <class Visit>
bool descend(const QuadtreeLayout& layout, const Clipped& r, uint32_t level, uint32_t x,
             uint32_t y, Visit& visit) {
  const QuadtreeLevel& L = layout.level(level);
  if (x >= L.width || y >= L.height) return true;
  const int s = 1 << level;
  const int nx0 = int(x) * s, ny0 = int(y) * s;
  const int nx1 = std::min(nx0 + s, int(layout.width())), ny1 = std::min(ny0 + s, int(layout.height()));
  if (nx1 <= r.x0 || nx0 >= r.x1 || ny1 <= r.y0 || ny0 >= r.y1) return true;
  const bool inside = nx0 >= r.x0 && nx1 <= r.x1 && ny0 >= r.y0 && ny1 <= r.y1;
  int verdict = visit(level, x, y, inside);  // <0 stop everything, 0 skip children, >0 descend
  if (verdict < 0) return false;
  if (verdict == 0 || level == 0) return true;
  for (uint32_t cy = 0; cy < 2; ++cy)
    for (uint32_t cx = 0; cx < 2; ++cx)
      if (!descend(layout, r, level - 1, 2 * x + cx, 2 * y + cy, visit)) return false;
  return true;
}

}  // namespace

std::optional<NodeState> QuadtreePyramid::query(PixelRect rect, uint32_t* visited) const {
  const Clipped r = clip(rect, layout_);
  if (r.empty()) return std::nullopt;
  bool seenEmpty = false, seenFull = false;
  uint32_t count = 0;
  auto visit = [&](uint32_t l, uint32_t x, uint32_t y, bool inside) -> int {
    ++count;
    const NodeState s = state(l, x, y);
    if (s == NodeState::Mixed) {
      if (inside) {  // every pixel of it counts, and it has both kinds
        seenEmpty = seenFull = true;
        return -1;
      }
      return 1;
    }
    (s == NodeState::Full ? seenFull : seenEmpty) = true;
    return (seenEmpty && seenFull) ? -1 : 0;
  };
  descend(layout_, r, layout_.topLevel(), 0, 0, visit);
  if (visited) *visited = count;
  if (seenEmpty && seenFull) return NodeState::Mixed;
  return seenFull ? NodeState::Full : NodeState::Empty;
}

bool QuadtreePyramid::anyChanged(PixelRect rect, uint32_t* visited) const {
  const Clipped r = clip(rect, layout_);
  bool found = false;
  uint32_t count = 0;
  if (!r.empty()) {
    auto visit = [&](uint32_t l, uint32_t x, uint32_t y, bool inside) -> int {
      ++count;
      if (!changed(l, x, y)) return 0;
      if (inside || l == 0) {
        found = true;
        return -1;
      }
      return 1;
    };
    descend(layout_, r, layout_.topLevel(), 0, 0, visit);
  }
  if (visited) *visited = count;
  return found;
}

}  // namespace hg
