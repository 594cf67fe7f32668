// 8-bit sRGB images and writing them as PNG (the previews of `aobox render`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aobox {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major from the top row, 3 bytes per pixel
  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(size_t(w) * size_t(h) * 3, 0) {}
  uint8_t* pixel(int x, int y) { return rgb.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
  const uint8_t* pixel(int x, int y) const { return rgb.data() + (size_t(y) * size_t(width) + size_t(x)) * 3; }
};

// Writes `image` to `path` as an 8-bit RGB PNG through AtomicOutputFile.
// Throws aobox::Error: usage unless `path` ends in .png, io when it cannot be
// written, internal when the image is empty or inconsistent.
void write_png(const std::string& path, const RgbImage& image);

}  // namespace aobox
