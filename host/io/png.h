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

// Throws InputError naming the file when it cannot be written.
void writePng(const std::string& path, const RgbImage& image);

}  // namespace hg
