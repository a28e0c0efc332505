#include "host/io/png.h"

#include <png.h>

#include <cstdio>
#include <memory>

#include "engine/error.h"
#include "engine/file_io.h"

namespace hg {

namespace {

// One writer for every layout: 8-bit grey/RGB, 16-bit grey (host order in memory).
void writePngRows(const std::string& path, uint32_t width, uint32_t height, int colorType,
                  int bitDepth, const uint8_t* data, size_t rowBytes, int level) {
  OutputFile f(path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info) {
    png_destroy_write_struct(&png, &info);
    throw InputError(path + ": cannot write (out of memory)");
  }
  // libpng reports errors by longjmp; nothing with a destructor lives in this frame past here.
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    throw InputError(path + ": cannot write the PNG");
  }
  png_init_io(png, f.get());
  png_set_compression_level(png, level);
  // At the fast levels the adaptive filter search costs more than it saves on noisy camera
  // images; the cheap SUB filter keeps most of the gain.
  if (level <= 3) png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_SUB);
  png_set_IHDR(png, info, width, height, bitDepth, colorType, PNG_INTERLACE_NONE,
               PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  if (bitDepth == 16) png_set_swap(png);  // PNG stores big-endian samples
  for (uint32_t y = 0; y < height; ++y)
    png_write_row(png, const_cast<png_bytep>(data + size_t(y) * rowBytes));
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  f.commit();
}

void checkSize(const std::string& path, size_t have, size_t want) {
  if (have != want) throw InputError("cannot write PNG '" + path + "': buffer size does not match the image size");
}

}  // namespace

void writePng(const std::string& path, const RgbImage& image, int level) {
  checkSize(path, image.rgb.size(), size_t(image.width) * image.height * 3);
  writePngRows(path, image.width, image.height, PNG_COLOR_TYPE_RGB, 8, image.rgb.data(),
               size_t(image.width) * 3, level);
}

void writePngGray(const std::string& path, uint32_t width, uint32_t height,
                  const std::vector<uint8_t>& pixels, int level) {
  checkSize(path, pixels.size(), size_t(width) * height);
  writePngRows(path, width, height, PNG_COLOR_TYPE_GRAY, 8, pixels.data(), width, level);
}

void writePngGray16(const std::string& path, uint32_t width, uint32_t height,
                    const std::vector<uint16_t>& pixels, int level) {
  checkSize(path, pixels.size(), size_t(width) * height);
  writePngRows(path, width, height, PNG_COLOR_TYPE_GRAY, 16,
               reinterpret_cast<const uint8_t*>(pixels.data()), size_t(width) * 2, level);
}

}  // namespace hg
