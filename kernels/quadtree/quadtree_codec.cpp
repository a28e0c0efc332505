// The compact transfer encoding of a pyramid. Layout (little endian):
//   "HGQT" | u8 format version (1) | u8 flags (bit 0: change flags present) | u16 0 |
//   u32 width | u32 height | u32 state bit count | u32 change bit count | state bits | change bits
// State bits: the root's state (2 bits), then for levels top-1 down to 0, row-major, the state
// of every node whose parent is mixed (2 bits; 1 bit at level 0 where mixed cannot occur).
// Change bits: the root's flag, then per level top-down the flag of every node whose parent
// changed. A coherent or unchanged parent implies its whole subtree.
#include <algorithm>
#include <cstring>

#include "engine/error.h"
#include "quadtree/quadtree.h"

namespace hg {
namespace {

constexpr char kMagic[4] = {'H', 'G', 'Q', 'T'};
constexpr uint8_t kFormat = 1;
constexpr size_t kHeader = 24;

class BitWriter {
 public:
  void put(uint32_t value, uint32_t bits) {
    for (uint32_t i = 0; i < bits; ++i) {
      if (count_ % 8 == 0) bytes_.push_back(0);
      if ((value >> i) & 1u) bytes_.back() |= uint8_t(1u << (count_ % 8));
      ++count_;
    }
  }
  uint32_t count() const { return count_; }
  const std::vector<uint8_t>& bytes() const { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
  uint32_t count_ = 0;
};

class BitReader {
 public:
  BitReader(std::span<const uint8_t> bytes, uint32_t bits) : bytes_(bytes), bits_(bits) {}
  uint32_t get(uint32_t bits) {
    if (pos_ + bits > bits_) throw InputError("quadtree encoding: bit stream ends early");
    uint32_t v = 0;
    for (uint32_t i = 0; i < bits; ++i, ++pos_)
      v |= uint32_t((bytes_[pos_ / 8] >> (pos_ % 8)) & 1u) << i;
    return v;
  }
  bool done() const { return pos_ == bits_; }

 private:
  std::span<const uint8_t> bytes_;
  uint32_t bits_;
  uint32_t pos_ = 0;
};

void putU32(std::vector<uint8_t>& out, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = uint8_t(v >> (8 * i));
}
uint32_t getU32(std::span<const uint8_t> in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(in[at + i]) << (8 * i);
  return v;
}

void setBit(std::vector<uint32_t>& words, const QuadtreeLevel& l, uint32_t plane, uint32_t x,
            uint32_t y, bool value) {
  uint32_t& w = words[l.offset + plane * l.plane + y * l.pitch + x / 32];
  const uint32_t m = 1u << (x % 32);
  w = value ? (w | m) : (w & ~m);
}

}  // namespace

std::vector<uint8_t> encodeQuadtree(const QuadtreePyramid& p) {
  const QuadtreeLayout& layout = p.layout();
  BitWriter states, changes;
  const uint32_t top = layout.topLevel();
  states.put(uint32_t(p.state(top, 0, 0)), top == 0 ? 1 : 2);
  changes.put(p.changed(top, 0, 0), 1);
  for (int l = int(top) - 1; l >= 0; --l) {
    const QuadtreeLevel& L = layout.level(l);
    for (uint32_t y = 0; y < L.height; ++y)
      for (uint32_t x = 0; x < L.width; ++x) {
        if (p.state(l + 1, x / 2, y / 2) == NodeState::Mixed)
          states.put(uint32_t(p.state(l, x, y)), l == 0 ? 1 : 2);
        if (p.changed(l + 1, x / 2, y / 2)) changes.put(p.changed(l, x, y), 1);
      }
  }
  const auto& sb = states.bytes();
  const auto& cb = changes.bytes();
  std::vector<uint8_t> out(kHeader + sb.size() + cb.size(), 0);
  std::memcpy(out.data(), kMagic, 4);
  out[4] = kFormat;
  out[5] = 1;
  putU32(out, 8, layout.width());
  putU32(out, 12, layout.height());
  putU32(out, 16, states.count());
  putU32(out, 20, changes.count());
  std::copy(sb.begin(), sb.end(), out.begin() + kHeader);
  std::copy(cb.begin(), cb.end(), out.begin() + kHeader + long(sb.size()));
  return out;
}

QuadtreePyramid decodeQuadtree(std::span<const uint8_t> in) {
  if (in.size() < kHeader || std::memcmp(in.data(), kMagic, 4) != 0)
    throw InputError("quadtree encoding: missing HGQT header");
  if (in[4] != kFormat)
    throw InputError("quadtree encoding: format version " + std::to_string(in[4]) +
                     " (this build reads " + std::to_string(kFormat) + ")");
  const bool hasChanges = in[5] & 1;
  const QuadtreeLayout layout(getU32(in, 8), getU32(in, 12));  // validates the size
  const uint32_t stateBits = getU32(in, 16), changeBits = getU32(in, 20);
  const size_t stateBytes = (size_t(stateBits) + 7) / 8, changeBytes = (size_t(changeBits) + 7) / 8;
  if (in.size() != kHeader + stateBytes + changeBytes)
    throw InputError("quadtree encoding: " + std::to_string(in.size()) + " bytes, header says " +
                     std::to_string(kHeader + stateBytes + changeBytes));
  BitReader states(in.subspan(kHeader, stateBytes), stateBits);
  BitReader changes(in.subspan(kHeader + stateBytes, changeBytes), changeBits);

  // Start from all-padding-neutral words, then write every in-image node.
  std::vector<uint32_t> words(layout.words(), 0);
  for (uint32_t l = 0; l < layout.levelCount(); ++l) {
    const QuadtreeLevel& L = layout.level(l);
    std::fill(words.begin() + L.offset + L.plane, words.begin() + L.offset + 2 * L.plane,
              0xffffffffu);
  }
  auto setState = [&](uint32_t l, uint32_t x, uint32_t y, uint32_t s) {
    if (s > 2 || (l == 0 && s == 2)) throw InputError("quadtree encoding: invalid node state");
    const QuadtreeLevel& L = layout.level(l);
    setBit(words, L, 0, x, y, s != 0);
    setBit(words, L, 1, x, y, s == 1);
  };
  const uint32_t top = layout.topLevel();
  auto stateOf = [&](uint32_t l, uint32_t x, uint32_t y) {
    const QuadtreeLevel& L = layout.level(l);
    const auto at = [&](uint32_t plane) {
      return (words[L.offset + plane * L.plane + y * L.pitch + x / 32] >> (x % 32)) & 1u;
    };
    return at(1) ? 1u : (at(0) ? 2u : 0u);
  };
  auto changedOf = [&](uint32_t l, uint32_t x, uint32_t y) {
    const QuadtreeLevel& L = layout.level(l);
    return (words[L.offset + 2 * L.plane + y * L.pitch + x / 32] >> (x % 32)) & 1u;
  };
  setState(top, 0, 0, states.get(top == 0 ? 1 : 2));
  setBit(words, layout.level(top), 2, 0, 0, hasChanges ? changes.get(1) : 0);
  for (int l = int(top) - 1; l >= 0; --l) {
    const QuadtreeLevel& L = layout.level(l);
    for (uint32_t y = 0; y < L.height; ++y)
      for (uint32_t x = 0; x < L.width; ++x) {
        const uint32_t parent = stateOf(l + 1, x / 2, y / 2);
        setState(l, x, y, parent == 2 ? states.get(l == 0 ? 1 : 2) : parent);
        const bool chg = changedOf(l + 1, x / 2, y / 2) ? changes.get(1) != 0 : false;
        setBit(words, L, 2, x, y, chg);
      }
  }
  if (!states.done() || !changes.done())
    throw InputError("quadtree encoding: trailing bits after the last node");
  QuadtreePyramid result(layout, std::move(words));
  // A corrupted stream can still parse; refuse parents that disagree with their children.
  for (uint32_t l = 1; l < layout.levelCount(); ++l) {
    const QuadtreeLevel& L = layout.level(l);
    const QuadtreeLevel& C = layout.level(l - 1);
    for (uint32_t y = 0; y < L.height; ++y)
      for (uint32_t x = 0; x < L.width; ++x) {
        if (result.state(l, x, y) != NodeState::Mixed && !result.changed(l, x, y)) continue;
        bool someSet = false, someClear = false, someChanged = false;
        for (uint32_t cy = 2 * y; cy < std::min(2 * y + 2, C.height); ++cy)
          for (uint32_t cx = 2 * x; cx < std::min(2 * x + 2, C.width); ++cx) {
            const NodeState c = result.state(l - 1, cx, cy);
            someSet |= c != NodeState::Empty;
            someClear |= c != NodeState::Full;
            someChanged |= result.changed(l - 1, cx, cy);
          }
        if (result.state(l, x, y) == NodeState::Mixed && !(someSet && someClear))
          throw InputError("quadtree encoding: mixed node with uniform children at level " +
                           std::to_string(l));
        if (result.changed(l, x, y) && !someChanged)
          throw InputError("quadtree encoding: changed node with no changed child at level " +
                           std::to_string(l));
      }
  }
  return result;
}

}  // namespace hg
