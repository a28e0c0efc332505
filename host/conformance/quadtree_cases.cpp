// Conformance cases of the quadtree family: three frames of a mask pattern (no previous frame, a
// change, a repeat) at edge sizes up to full HD, the pyramid against quadtreeReference.
#include <random>

#include "host/conformance/conformance_cases.h"
#include "kernels/quadtree/quadtree.h"

namespace hg {
namespace {


enum class Pattern { Random, Blobs, AllEmpty, AllFull, Checkerboard, SinglePixel, EmptyToFull };
const char* patternName(Pattern p) {
  switch (p) {
    case Pattern::Random: return "random";
    case Pattern::Blobs: return "blobs";
    case Pattern::AllEmpty: return "all-empty";
    case Pattern::AllFull: return "all-full";
    case Pattern::Checkerboard: return "checkerboard";
    case Pattern::SinglePixel: return "single-pixel";
    case Pattern::EmptyToFull: return "empty-to-full";
  }
  return "?";
}

std::vector<uint8_t> makeMask(Pattern p, uint32_t w, uint32_t h, uint32_t seed) {
  std::vector<uint8_t> m(size_t(w) * h, 0);
  std::mt19937 rng(seed * 7919u + w * 31u + h);
  switch (p) {
    case Pattern::Random:
      for (auto& v : m) v = (rng() & 1) ? static_cast<uint8_t>(1 + rng() % 255) : 0;
      break;
    case Pattern::Blobs:
      for (int k = 0; k < 5; ++k) {
        const double cx = rng() % w, cy = rng() % h;
        const double rx = 1 + rng() % (w / 3 + 1), ry = 1 + rng() % (h / 3 + 1);
        for (uint32_t y = 0; y < h; ++y)
          for (uint32_t x = 0; x < w; ++x) {
            const double dx = (x - cx) / rx, dy = (y - cy) / ry;
            if (dx * dx + dy * dy <= 1) m[size_t(y) * w + x] = 255;
          }
      }
      break;
    case Pattern::AllEmpty:
      break;
    case Pattern::AllFull:
      std::fill(m.begin(), m.end(), 255);
      break;
    case Pattern::Checkerboard:
      for (uint32_t y = 0; y < h; ++y)
        for (uint32_t x = 0; x < w; ++x) m[size_t(y) * w + x] = ((x + y + seed) & 1) ? 255 : 0;
      break;
    case Pattern::SinglePixel:
      m[size_t(rng() % h) * w + rng() % w] = 255;
      break;
    case Pattern::EmptyToFull:
      if (seed > 1) std::fill(m.begin(), m.end(), 255);
      break;
  }
  return m;
}

std::string describePyramidWord(const QuadtreeLayout& layout, size_t word) {
  static const char* planes[] = {"any", "all", "chg"};
  for (uint32_t l = layout.levelCount(); l-- > 0;) {
    const QuadtreeLevel& L = layout.level(l);
    if (word >= L.offset) {
      const size_t rel = word - L.offset;
      const size_t plane = rel / L.plane, inPlane = rel % L.plane;
      return "level " + std::to_string(l) + " plane " + planes[plane] + " row " +
             std::to_string(inPlane / L.pitch) + " nodes " +
             std::to_string(inPlane % L.pitch * 32) + ".." +
             std::to_string(inPlane % L.pitch * 32 + 31);
    }
  }
  return "word " + std::to_string(word);
}

// Three frames: a first frame with no previous, a different frame, and a repeat of it.
std::string runQuadtree(Device& dev, uint32_t w, uint32_t h, Pattern pattern) {
  QuadtreeBuilder builder(dev, w, h);
  const QuadtreeLayout& layout = builder.layout();
  std::vector<uint32_t> prev;
  for (uint32_t frame = 0; frame < 3; ++frame) {
    const auto mask = makeMask(pattern, w, h, frame == 0 ? 1 : 2);
    const auto& got = builder.build(mask.data());
    const auto want = quadtreeReference(layout, mask.data(), frame ? prev.data() : nullptr);
    const std::string diff = firstMismatch(got.words(), want, [&](size_t i) {
      return describePyramidWord(layout, i);
    });
    if (!diff.empty()) return "frame " + std::to_string(frame) + ": " + diff;
    prev = want;
  }
  return {};
}

void addQuadtreeCases(const AddCase& add) {
  // Edge sizes: a single pixel, one row or column, odd word pitches and heights, an exact
  // power of two, and full HD.
  const std::pair<uint32_t, uint32_t> sizes[] = {{1, 1},   {2, 1},     {1, 77},    {97, 2},
                                                 {64, 64}, {641, 479}, {1920, 1080}};
  const Pattern patterns[] = {Pattern::Random,       Pattern::Blobs,       Pattern::AllEmpty,
                              Pattern::AllFull,      Pattern::Checkerboard, Pattern::SinglePixel,
                              Pattern::EmptyToFull};
  for (auto [w, h] : sizes)
    for (Pattern p : patterns)
      add("quadtree", std::to_string(w) + "x" + std::to_string(h) + " " + patternName(p),
          [w, h, p](Device& d) { return runQuadtree(d, w, h, p); });
}

}  // namespace

HG_CONFORMANCE_FAMILY(quadtree, addQuadtreeCases);

}  // namespace hg
