// The quadtree reference against a brute-force oracle of the definitions, the host queries,
// the transfer encoding, and the graph-built pyramid on the CPU backend.
#include <gtest/gtest.h>

#include <random>

#include "engine/error.h"
#include "kernels/quadtree/quadtree.h"
#include "tests/test_support.h"

namespace hg {
namespace {

std::vector<uint8_t> randomMask(uint32_t w, uint32_t h, double density, uint32_t seed) {
  std::mt19937 rng(seed);
  std::bernoulli_distribution on(density);
  std::vector<uint8_t> m(size_t(w) * h);
  for (auto& v : m) v = on(rng) ? static_cast<uint8_t>(1 + rng() % 255) : 0;
  return m;
}

// Blobs: filled rectangles, so the pyramid has large coherent regions.
std::vector<uint8_t> blobMask(uint32_t w, uint32_t h, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<uint8_t> m(size_t(w) * h, 0);
  for (int k = 0; k < 6; ++k) {
    const uint32_t x0 = rng() % w, y0 = rng() % h;
    const uint32_t x1 = std::min<uint32_t>(w, x0 + 1 + rng() % (w / 2 + 1));
    const uint32_t y1 = std::min<uint32_t>(h, y0 + 1 + rng() % (h / 2 + 1));
    for (uint32_t y = y0; y < y1; ++y)
      for (uint32_t x = x0; x < x1; ++x) m[size_t(y) * w + x] = 255;
  }
  return m;
}

struct Oracle {
  uint32_t w, h;
  const std::vector<uint8_t>& cur;
  const std::vector<uint8_t>* prev;
  // (any, all, changed) over the in-image pixels of node (l, x, y).
  std::tuple<bool, bool, bool> node(uint32_t l, uint32_t x, uint32_t y) const {
    bool any = false, all = true, chg = false;
    for (uint32_t py = y << l; py < std::min(h, (y + 1) << l); ++py)
      for (uint32_t px = x << l; px < std::min(w, (x + 1) << l); ++px) {
        const bool s = cur[size_t(py) * w + px] != 0;
        any |= s;
        all &= s;
        chg |= prev ? (s != ((*prev)[size_t(py) * w + px] != 0)) : true;
      }
    return {any, all, chg};
  }
};

void expectMatchesOracle(const QuadtreePyramid& p, const Oracle& o) {
  const auto& layout = p.layout();
  for (uint32_t l = 0; l < layout.levelCount(); ++l) {
    const QuadtreeLevel& L = layout.level(l);
    for (uint32_t y = 0; y < L.height; ++y)
      for (uint32_t x = 0; x < L.width; ++x) {
        auto [any, all, chg] = o.node(l, x, y);
        const NodeState want = all ? NodeState::Full : any ? NodeState::Mixed : NodeState::Empty;
        ASSERT_EQ(p.state(l, x, y), want) << "level " << l << " node " << x << "," << y;
        ASSERT_EQ(p.changed(l, x, y), chg) << "level " << l << " node " << x << "," << y;
      }
    // Padding bits: any=0, all=1, chg=0.
    for (uint32_t y = 0; y < L.height; ++y) {
      const uint32_t lastWord = L.offset + y * L.pitch + L.pitch - 1;
      const uint32_t used = L.width - (L.pitch - 1) * 32;
      const uint32_t pad = used == 32 ? 0u : ~((1u << used) - 1u);
      ASSERT_EQ(p.words()[lastWord] & pad, 0u) << "any padding, level " << l;
      ASSERT_EQ(p.words()[lastWord + L.plane] & pad, pad) << "all padding, level " << l;
      ASSERT_EQ(p.words()[lastWord + 2 * L.plane] & pad, 0u) << "chg padding, level " << l;
    }
  }
}

TEST(QuadtreeLayout, LevelsReachOneRootForAnySize) {
  for (auto [w, h] : {std::pair{1u, 1u}, {2u, 1u}, {1u, 3u}, {641u, 479u}, {1920u, 1080u}}) {
    QuadtreeLayout l(w, h);
    EXPECT_EQ(l.level(l.topLevel()).width, 1u);
    EXPECT_EQ(l.level(l.topLevel()).height, 1u);
    EXPECT_EQ(l.level(0).width, w);
  }
  EXPECT_EQ(QuadtreeLayout(1920, 1080).levelCount(), 12u);
  EXPECT_EQ(QuadtreeLayout(1, 1).levelCount(), 1u);
  EXPECT_THROW(QuadtreeLayout(0, 5), InputError);
}

TEST(QuadtreeReference, MatchesTheDefinitionOnRandomAndStructuredMasks) {
  uint32_t seed = 1;
  for (auto [w, h] : {std::pair{1u, 1u}, {2u, 1u}, {1u, 2u}, {33u, 17u}, {64u, 64u},
                      {100u, 37u}, {127u, 129u}}) {
    for (int kind = 0; kind < 3; ++kind) {
      auto prevMask = kind == 2 ? blobMask(w, h, seed++) : randomMask(w, h, 0.5, seed++);
      auto curMask = kind == 0 ? randomMask(w, h, 0.3, seed++) : blobMask(w, h, seed++);
      QuadtreeLayout layout(w, h);
      const auto prevWords = quadtreeReference(layout, prevMask.data(), nullptr);
      QuadtreePyramid first(layout, prevWords);
      expectMatchesOracle(first, {w, h, prevMask, nullptr});
      QuadtreePyramid second(layout, quadtreeReference(layout, curMask.data(), prevWords.data()));
      expectMatchesOracle(second, {w, h, curMask, &prevMask});
    }
  }
}

TEST(QuadtreeQuery, AgreesWithBruteForceOnRandomRectangles) {
  const uint32_t w = 150, h = 97;
  auto prev = blobMask(w, h, 7);
  auto cur = blobMask(w, h, 8);
  QuadtreeLayout layout(w, h);
  auto pw = quadtreeReference(layout, prev.data(), nullptr);
  QuadtreePyramid p(layout, quadtreeReference(layout, cur.data(), pw.data()));
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    PixelRect r{int(rng() % 180) - 15, int(rng() % 120) - 12, 0, 0};
    r.x1 = r.x0 + int(rng() % 60);
    r.y1 = r.y0 + int(rng() % 60);
    bool any = false, all = true, chg = false, inside = false;
    for (int y = std::max(0, r.y0); y < std::min<int>(h, r.y1); ++y)
      for (int x = std::max(0, r.x0); x < std::min<int>(w, r.x1); ++x) {
        inside = true;
        const bool s = cur[size_t(y) * w + x] != 0;
        any |= s;
        all &= s;
        chg |= s != (prev[size_t(y) * w + x] != 0);
      }
    auto q = p.query(r);
    if (!inside) {
      EXPECT_FALSE(q.has_value());
      EXPECT_FALSE(p.anyChanged(r));
      continue;
    }
    ASSERT_TRUE(q.has_value());
    EXPECT_EQ(*q, all ? NodeState::Full : any ? NodeState::Mixed : NodeState::Empty);
    EXPECT_EQ(p.anyChanged(r), chg);
  }
}

TEST(QuadtreeQuery, StopsEarlyOnCoherentAndUnchangedNodes) {
  const uint32_t w = 1920, h = 1080;
  std::vector<uint8_t> empty(size_t(w) * h, 0);
  QuadtreeLayout layout(w, h);
  auto first = quadtreeReference(layout, empty.data(), nullptr);
  QuadtreePyramid p(layout, quadtreeReference(layout, empty.data(), first.data()));
  uint32_t visited = 0;
  EXPECT_EQ(p.query({0, 0, int(w), int(h)}, &visited), NodeState::Empty);
  EXPECT_EQ(visited, 1u);
  EXPECT_FALSE(p.anyChanged({100, 100, 900, 700}, &visited));
  EXPECT_EQ(visited, 1u);
  // One set pixel: a rectangle around it must still find it, without scanning its pixels.
  empty[size_t(500) * w + 700] = 255;
  QuadtreePyramid q(layout, quadtreeReference(layout, empty.data(), first.data()));
  EXPECT_EQ(q.query({600, 400, 800, 600}, &visited), NodeState::Mixed);
  EXPECT_LT(visited, 200u);
  EXPECT_TRUE(q.anyChanged({600, 400, 800, 600}, &visited));
  EXPECT_LT(visited, 200u);
  EXPECT_FALSE(q.anyChanged({0, 0, 600, 400}));
}

TEST(QuadtreeCodec, RoundTripsBitExactly) {
  uint32_t seed = 11;
  for (auto [w, h] : {std::pair{1u, 1u}, {2u, 1u}, {641u, 479u}, {320u, 240u}}) {
    for (int kind = 0; kind < 4; ++kind) {
      std::vector<uint8_t> prev = blobMask(w, h, seed++);
      std::vector<uint8_t> cur = kind == 0   ? randomMask(w, h, 0.5, seed++)
                                 : kind == 1 ? blobMask(w, h, seed++)
                                 : kind == 2 ? std::vector<uint8_t>(size_t(w) * h, 255)
                                             : prev;
      QuadtreeLayout layout(w, h);
      auto pw = quadtreeReference(layout, prev.data(), nullptr);
      QuadtreePyramid p(layout, quadtreeReference(layout, cur.data(), pw.data()));
      const auto bytes = encodeQuadtree(p);
      EXPECT_EQ(decodeQuadtree(bytes), p) << w << "x" << h << " kind " << kind;
      if (kind == 3 && w * h >= 320 * 240) {  // unchanged blobs: far below the raw pyramid
        EXPECT_LT(bytes.size(), layout.bytes() / 4);
      }
    }
  }
}

TEST(QuadtreeCodec, RejectsMalformedInput) {
  QuadtreeLayout layout(64, 48);
  auto m = blobMask(64, 48, 5);
  QuadtreePyramid p(layout, quadtreeReference(layout, m.data(), nullptr));
  const auto good = encodeQuadtree(p);
  auto truncated = good;
  truncated.pop_back();
  EXPECT_THROW(decodeQuadtree(truncated), InputError);
  auto badMagic = good;
  badMagic[0] = 'X';
  EXPECT_THROW(decodeQuadtree(badMagic), InputError);
  auto badSize = good;
  badSize[8] = 0;
  badSize[9] = 0;  // width 0
  EXPECT_THROW(decodeQuadtree(badSize), InputError);
  EXPECT_THROW(decodeQuadtree(std::span<const uint8_t>()), InputError);
  // Flipping state bits either fails to parse or yields an inconsistent tree; never a crash.
  for (size_t i = 24; i < good.size(); ++i) {
    auto flipped = good;
    flipped[i] ^= 0x5a;
    try {
      decodeQuadtree(flipped);
    } catch (const InputError&) {
    }
  }
}

TEST(QuadtreeBuilder, GraphOnCpuMatchesReferenceAcrossFrames) {
  Device* dev = test::sharedDevice(BackendKind::Cpu);
  ASSERT_NE(dev, nullptr);
  const uint32_t w = 333, h = 211;
  QuadtreeBuilder b(*dev, w, h);
  QuadtreeLayout layout(w, h);
  std::vector<uint32_t> prevWords;
  for (uint32_t f = 0; f < 3; ++f) {
    auto m = f == 2 ? blobMask(w, h, 1) : blobMask(w, h, f);  // frame 2 repeats frame 1
    const auto& got = b.build(m.data());
    auto want = quadtreeReference(layout, m.data(), f ? prevWords.data() : nullptr);
    ASSERT_EQ(got.words(), want) << "frame " << f;
    prevWords = want;
    if (f == 2) {
      EXPECT_FALSE(got.changed(layout.topLevel(), 0, 0));
    }
  }
}

}  // namespace
}  // namespace hg
