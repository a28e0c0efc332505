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

// Bits least significant first, through a 64-bit accumulator (the streams are long at full HD).
class BitWriter {
 public:
  void put(uint32_t value, uint32_t bits) {
    acc_ |= uint64_t(value & ((1u << bits) - 1u)) << fill_;
    fill_ += bits;
    count_ += bits;
    while (fill_ >= 8) {
      bytes_.push_back(uint8_t(acc_));
      acc_ >>= 8;
      fill_ -= 8;
    }
  }
  uint32_t count() const { return count_; }
  const std::vector<uint8_t>& finish() {
    if (fill_) bytes_.push_back(uint8_t(acc_));
    acc_ = 0;
    fill_ = 0;
    return bytes_;
  }

 private:
  std::vector<uint8_t> bytes_;
  uint64_t acc_ = 0;
  uint32_t fill_ = 0, count_ = 0;
};

class BitReader {
 public:
  BitReader(std::span<const uint8_t> bytes, uint32_t bits) : bytes_(bytes), bits_(bits) {}
  uint32_t get(uint32_t bits) {
    if (pos_ + bits > bits_) throw InputError("quadtree encoding: bit stream ends early");
    while (fill_ < bits) {
      acc_ |= uint64_t(bytes_[next_++]) << fill_;
      fill_ += 8;
    }
    const uint32_t v = uint32_t(acc_ & ((1u << bits) - 1u));
    acc_ >>= bits;
    fill_ -= bits;
    pos_ += bits;
    return v;
  }
  bool done() const { return pos_ == bits_; }

 private:
  std::span<const uint8_t> bytes_;
  uint32_t bits_;
  uint32_t pos_ = 0;
  size_t next_ = 0;
  uint64_t acc_ = 0;
  uint32_t fill_ = 0;
};

// Each of the 16 low bits of v twice: bit i to bits 2i and 2i+1 (a parent's value for both of its
// children in a row).
uint32_t spread16(uint32_t v) {
  v &= 0xffffu;
  v = (v | (v << 8)) & 0x00ff00ffu;
  v = (v | (v << 4)) & 0x0f0f0f0fu;
  v = (v | (v << 2)) & 0x33333333u;
  v = (v | (v << 1)) & 0x55555555u;
  return v | (v << 1);
}

uint32_t validBits(uint32_t width, uint32_t wx) {
  const uint32_t n = width - std::min(width, wx * 32);
  return n >= 32 ? 0xffffffffu : ((1u << n) - 1u);
}

// Calls f(px) for every set bit of the parent row's `select` words, in x order.
template <class F>
void forEachParent(const uint32_t* select, uint32_t pitch, F&& f) {
  for (uint32_t pw = 0; pw < pitch; ++pw)
    for (uint32_t m = select[pw]; m; m &= m - 1) f(pw * 32 + uint32_t(__builtin_ctz(m)));
}

void putU32(std::vector<uint8_t>& out, size_t at, uint32_t v) {
  for (int i = 0; i < 4; ++i) out[at + i] = uint8_t(v >> (8 * i));
}
uint32_t getU32(std::span<const uint8_t> in, size_t at) {
  uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= uint32_t(in[at + i]) << (8 * i);
  return v;
}


}  // namespace

std::vector<uint8_t> encodeQuadtree(const QuadtreePyramid& p) {
  const QuadtreeLayout& layout = p.layout();
  const std::vector<uint32_t>& w = p.words();
  BitWriter states, changes;
  const uint32_t top = layout.topLevel();
  states.put(uint32_t(p.state(top, 0, 0)), top == 0 ? 1 : 2);
  changes.put(p.changed(top, 0, 0), 1);
  std::vector<uint32_t> mixed;
  for (int l = int(top) - 1; l >= 0; --l) {
    const QuadtreeLevel& L = layout.level(uint32_t(l));
    const QuadtreeLevel& P = layout.level(uint32_t(l) + 1);
    mixed.resize(P.pitch);
    const uint32_t bits = l == 0 ? 1 : 2;
    for (uint32_t y = 0; y < L.height; ++y) {
      // Only the children of mixed (or changed) parents are written: skip the rest a word at a time.
      const uint32_t* any = &w[P.offset + (y / 2) * P.pitch];
      const uint32_t* all = any + P.plane;
      const uint32_t* chg = any + 2 * P.plane;
      for (uint32_t pw = 0; pw < P.pitch; ++pw) mixed[pw] = any[pw] & ~all[pw];
      forEachParent(mixed.data(), P.pitch, [&](uint32_t px) {
        for (uint32_t x = 2 * px; x < std::min(2 * px + 2, L.width); ++x) states.put(uint32_t(p.state(uint32_t(l), x, y)), bits);
      });
      forEachParent(chg, P.pitch, [&](uint32_t px) {
        for (uint32_t x = 2 * px; x < std::min(2 * px + 2, L.width); ++x) changes.put(p.changed(uint32_t(l), x, y), 1);
      });
    }
  }
  const uint32_t stateCount = states.count(), changeCount = changes.count();
  const auto& sb = states.finish();
  const auto& cb = changes.finish();
  std::vector<uint8_t> out(kHeader + sb.size() + cb.size(), 0);
  std::memcpy(out.data(), kMagic, 4);
  out[4] = kFormat;
  out[5] = 1;
  putU32(out, 8, layout.width());
  putU32(out, 12, layout.height());
  putU32(out, 16, stateCount);
  putU32(out, 20, changeCount);
  std::copy(sb.begin(), sb.end(), out.begin() + kHeader);
  std::copy(cb.begin(), cb.end(), out.begin() + kHeader + long(sb.size()));
  return out;
}

QuadtreePyramid decodeQuadtree(std::span<const uint8_t> in) {
  QuadtreePyramid p;
  decodeQuadtree(in, p);
  return p;
}

void decodeQuadtree(std::span<const uint8_t> in, QuadtreePyramid& out) {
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

  if (!(out.layout() == layout) || out.words().size() != layout.words())
    out = QuadtreePyramid(layout, std::vector<uint32_t>(layout.words(), 0));
  // Every word of every level is written below: no clearing first.
  std::vector<uint32_t>& words = out.words();
  const uint32_t top = layout.topLevel();
  {
    const QuadtreeLevel& T = layout.level(top);
    const uint32_t s = states.get(top == 0 ? 1 : 2);
    if (s > 2 || (top == 0 && s == 2)) throw InputError("quadtree encoding: invalid node state");
    words[T.offset] = s != 0 ? 1u : 0u;
    words[T.offset + T.plane] = s == 1 ? 0xffffffffu : ~1u;  // padding: all = 1
    words[T.offset + 2 * T.plane] = hasChanges ? changes.get(1) : 0;
  }
  std::vector<uint32_t> mixed;
  for (int l = int(top) - 1; l >= 0; --l) {
    const QuadtreeLevel& L = layout.level(uint32_t(l));
    const QuadtreeLevel& P = layout.level(uint32_t(l) + 1);
    mixed.resize(P.pitch);
    for (uint32_t y = 0; y < L.height; ++y) {
      const uint32_t* pany = &words[P.offset + (y / 2) * P.pitch];
      const uint32_t* pall = pany + P.plane;
      const uint32_t* pchg = pany + 2 * P.plane;
      uint32_t* any = &words[L.offset + y * L.pitch];
      uint32_t* all = any + L.plane;
      uint32_t* chg = any + 2 * L.plane;
      // A coherent parent's children are as it is; a mixed parent's come from the stream.
      for (uint32_t pw = 0; pw < P.pitch; ++pw) mixed[pw] = pany[pw] & ~pall[pw];
      for (uint32_t cw = 0; cw < L.pitch; ++cw) {
        const uint32_t pw = cw / 2, shift = (cw % 2) * 16;
        const uint32_t full = spread16(((pany[pw] & pall[pw]) >> shift));
        const uint32_t valid = validBits(L.width, cw);
        any[cw] = full & valid;
        all[cw] = full | ~valid;
        chg[cw] = 0;
      }
      forEachParent(mixed.data(), P.pitch, [&](uint32_t px) {
        for (uint32_t x = 2 * px; x < std::min(2 * px + 2, L.width); ++x) {
          const uint32_t s = states.get(l == 0 ? 1 : 2);
          if (s > 2 || (l == 0 && s == 2)) throw InputError("quadtree encoding: invalid node state");
          const uint32_t bit = 1u << (x % 32);
          if (s != 0) any[x / 32] |= bit;
          if (s == 1) all[x / 32] |= bit;
        }
      });
      if (hasChanges)
        forEachParent(pchg, P.pitch, [&](uint32_t px) {
          for (uint32_t x = 2 * px; x < std::min(2 * px + 2, L.width); ++x)
            if (changes.get(1)) chg[x / 32] |= 1u << (x % 32);
        });
    }
  }
  if (!states.done() || !changes.done())
    throw InputError("quadtree encoding: trailing bits after the last node");
  // A corrupted stream can still parse; refuse a mixed parent over uniform children and a
  // changed one over unchanged children (coherent, unchanged parents are consistent by how their
  // children were filled in). Only those parents are visited: the boundary, not the image.
  for (uint32_t l = 1; l < layout.levelCount(); ++l) {
    const QuadtreeLevel& P = layout.level(l);
    const QuadtreeLevel& C = layout.level(l - 1);
    mixed.resize(P.pitch);
    auto bit = [&](uint32_t plane, uint32_t x, uint32_t y) {
      return (words[C.offset + plane * C.plane + y * C.pitch + x / 32] >> (x % 32)) & 1u;
    };
    for (uint32_t y = 0; y < P.height; ++y) {
      const uint32_t* pany = &words[P.offset + y * P.pitch];
      const uint32_t* pall = pany + P.plane;
      const uint32_t* pchg = pany + 2 * P.plane;
      for (uint32_t pw = 0; pw < P.pitch; ++pw) mixed[pw] = (pany[pw] & ~pall[pw]) | pchg[pw];
      forEachParent(mixed.data(), P.pitch, [&](uint32_t px) {
        bool someSet = false, someClear = false, someChanged = false;
        for (uint32_t cy = 2 * y; cy < std::min(2 * y + 2, C.height); ++cy)
          for (uint32_t cx = 2 * px; cx < std::min(2 * px + 2, C.width); ++cx) {
            someSet |= bit(0, cx, cy) != 0;
            someClear |= bit(1, cx, cy) == 0;
            someChanged |= bit(2, cx, cy) != 0;
          }
        const uint32_t m = 1u << (px % 32);
        if ((pany[px / 32] & ~pall[px / 32] & m) && !(someSet && someClear))
          throw InputError("quadtree encoding: mixed node with uniform children at level " + std::to_string(l));
        if ((pchg[px / 32] & m) && !someChanged)
          throw InputError("quadtree encoding: changed node with no changed child at level " + std::to_string(l));
      });
    }
  }
}

}  // namespace hg
