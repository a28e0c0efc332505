#pragma once
// PNG output for previews, through libpng.
#include <cstdint>
#include <string>
#include <vector>

namespace hg {

struct RgbImage {
  uint32_t width = 0, height = 0;
  std::vector<uint8_t> rgb;  // width * height * 3, row-major
  RgbImage() = default;
  RgbImage(uint32_t w, uint32_t h) : width(w), height(h), rgb(size_t(w) * h * 3, 0) {}
  void set(uint32_t x, uint32_t y, uint8_t r, uint8_t g, uint8_t b) {
    uint8_t* p = &rgb[(size_t(y) * width + x) * 3];
    p[0] = r;
    p[1] = g;
    p[2] = b;
  }
};

// PNG writers; each throws InputError naming the file when it cannot be written. `level` is
// zlib's 0..9: bulk dataset output uses 1, where encoding time matters more than size.
void writePng(const std::string& path, const RgbImage& image, int level = 6);
void writePngGray(const std::string& path, uint32_t width, uint32_t height,
                  const std::vector<uint8_t>& pixels, int level = 6);
// 16-bit grey, e.g. depth in millimetres.
void writePngGray16(const std::string& path, uint32_t width, uint32_t height,
                    const std::vector<uint16_t>& pixels, int level = 6);

}  // namespace hg
