// 8-bit sRGB images and writing them as PNG (the previews of `aobox render`).
#pragma once

#include <cstdint>
#include <string>
#include <utility>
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

// Grey images (lightmaps): 8 or 16 bits per sample, optionally with alpha.
struct GreyImage {
  int width = 0, height = 0;
  int bits = 8;                   // 8 or 16
  bool alpha = false;             // grey + alpha (2 samples per pixel)
  bool srgb = false;              // samples are sRGB-encoded (sRGB chunk) rather than linear (gAMA 1.0)
  std::vector<uint16_t> samples;  // row-major from the top row; 1 or 2 per pixel, 0 .. 2^bits - 1
};

// Writes `image` as a PNG (colour type grey or grey + alpha) with the given
// tEXt chunks (keyword, text), through AtomicOutputFile. Throws as write_png.
void write_grey_png(const std::string& path, const GreyImage& image,
                    const std::vector<std::pair<std::string, std::string>>& text = {});

// The PNG file write_grey_png writes, in memory (a glTF's embedded image).
// Throws aobox::Error (internal) when the image is empty or inconsistent.
std::vector<uint8_t> encode_grey_png(const GreyImage& image,
                                     const std::vector<std::pair<std::string, std::string>>& text = {});

// Reads any PNG as grey (+ alpha when it has one) at its own bit depth (8 or
// 16); `srgb` is true when it has an sRGB chunk. Throws aobox::Error (io:
// unreadable; invalid_input: not a PNG).
GreyImage read_grey_png(const std::string& path);

// Any PNG at its own bit depth with all its channels, for reading other
// tools' lightmaps: grey, grey + alpha, RGB or RGBA (a palette image comes as
// RGB or RGBA).
struct PngImage {
  int width = 0, height = 0;
  int bits = 8;                   // 8 or 16 (1, 2 and 4-bit grey are scaled to 8 by the reader)
  int channels = 1;               // samples per pixel: 1 grey, 2 grey + alpha, 3 RGB, 4 RGBA
  bool alpha = false;             // the last channel is alpha
  bool srgb = false;              // an sRGB chunk
  double gamma = 0;               // the gAMA chunk's value (e.g. 0.45455 for gamma 2.2), 0 without one
  std::vector<uint16_t> samples;  // row-major from the top row, `channels` per pixel, 0 .. 2^bits - 1
};

// Reads `path`. Throws aobox::Error (io: unreadable; invalid_input: not a PNG).
PngImage read_png(const std::string& path);

}  // namespace aobox
