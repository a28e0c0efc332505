#include "host/cli/quadtree_preview.h"

#include <algorithm>

#include "host/io/png.h"

namespace hg {

void writeQuadtreePreview(const std::string& path, const QuadtreePyramid& p, uint32_t panelWidth,
                          uint32_t coarseLevel) {
  const QuadtreeLayout& layout = p.layout();
  const uint32_t w = layout.width(), h = layout.height();
  const uint32_t pw = std::max(1u, std::min(panelWidth, w));
  const uint32_t ph = std::max(1u, uint32_t(uint64_t(h) * pw / w));
  const uint32_t gap = 8;
  RgbImage img(3 * pw + 2 * gap, ph);
  std::fill(img.rgb.begin(), img.rgb.end(), uint8_t(64));
  coarseLevel = std::min(coarseLevel, layout.topLevel());
  for (uint32_t y = 0; y < ph; ++y)
    for (uint32_t x = 0; x < pw; ++x) {
      // The source pixels this preview pixel stands for.
      const PixelRect r{int(uint64_t(x) * w / pw), int(uint64_t(y) * h / ph),
                        int(std::max<uint64_t>(uint64_t(x + 1) * w / pw, uint64_t(x) * w / pw + 1)),
                        int(std::max<uint64_t>(uint64_t(y + 1) * h / ph, uint64_t(y) * h / ph + 1))};
      const NodeState s = p.query(r).value_or(NodeState::Empty);
      const uint8_t v = s == NodeState::Empty ? 0 : 255;
      img.set(x, y, v, v, v);
      if (p.anyChanged(r)) {
        if (s == NodeState::Empty)
          img.set(pw + gap + x, y, 220, 40, 40);
        else
          img.set(pw + gap + x, y, 40, 200, 60);
      } else {
        img.set(pw + gap + x, y, v / 3, v / 3, v / 3);
      }
      const uint32_t sx = uint32_t(uint64_t(x) * w / pw) >> coarseLevel;
      const uint32_t sy = uint32_t(uint64_t(y) * h / ph) >> coarseLevel;
      const NodeState c = p.state(coarseLevel, sx, sy);
      const uint8_t cv = c == NodeState::Empty ? 0 : c == NodeState::Full ? 255 : 128;
      img.set(2 * (pw + gap) + x, y, cv, cv, cv);
    }
  writePng(path, img);
}

}  // namespace hg
