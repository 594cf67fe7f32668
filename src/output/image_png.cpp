// Adapter: stb_image_write and stb_image (Sean Barrett, public domain; Debian's
// libstb-dev) behind write_png, write_grey_png, read_grey_png and read_png. The only
// file that includes them.
#include "output/image_png.h"

// stb's own code is not held to aobox's warning flags.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wunused-function"
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC  // keep stb's symbols private to this file
#include <stb_image_write.h>
#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#define STBI_ONLY_PNG  // aobox reads PNG lightmaps only
#include <stb_image.h>
#pragma GCC diagnostic pop

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>

#include "core/error.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"

namespace aobox {

void write_png(const std::string& path, const RgbImage& image) {
  if (file_suffix(path) != "png") throw file_error(ErrorCode::usage, path, "image output must end in .png");
  if (image.width <= 0 || image.height <= 0 || image.rgb.size() != size_t(image.width) * size_t(image.height) * 3)
    throw Error(ErrorCode::internal, "write_png: empty or inconsistent image");
  AtomicOutputFile out(path);
  if (!stbi_write_png(out.temp_path().c_str(), image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw file_error(ErrorCode::io, path, "write failed (disk full?)");
  out.commit();
}

namespace {

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0xffffffffu) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;  // PNG's CRC-32 polynomial
      t[i] = c;
    }
    return t;
  }();
  for (size_t i = 0; i < n; ++i) crc = table[(crc ^ data[i]) & 0xffu] ^ (crc >> 8);
  return crc;
}

void put32(std::vector<uint8_t>& b, uint32_t v) {
  for (int s = 24; s >= 0; s -= 8) b.push_back(uint8_t(v >> s));
}

void chunk(std::vector<uint8_t>& png, const char* type, const std::vector<uint8_t>& data) {
  put32(png, uint32_t(data.size()));
  size_t start = png.size();
  png.insert(png.end(), type, type + 4);
  png.insert(png.end(), data.begin(), data.end());
  put32(png, crc32(png.data() + start, png.size() - start) ^ 0xffffffffu);
}

}  // namespace

std::vector<uint8_t> encode_grey_png(const GreyImage& image,
                                     const std::vector<std::pair<std::string, std::string>>& text) {
  const size_t channels = image.alpha ? 2 : 1;
  if (image.width <= 0 || image.height <= 0 || (image.bits != 8 && image.bits != 16) ||
      image.samples.size() != size_t(image.width) * size_t(image.height) * channels)
    throw Error(ErrorCode::internal, "write_grey_png: empty or inconsistent image");
  const size_t bytes = size_t(image.bits / 8);
  const size_t row = size_t(image.width) * channels * bytes;
  std::vector<uint8_t> raw;
  raw.reserve((row + 1) * size_t(image.height));
  for (int y = 0; y < image.height; ++y) {
    raw.push_back(0);  // filter type None
    const uint16_t* s = image.samples.data() + size_t(y) * size_t(image.width) * channels;
    for (size_t i = 0; i < size_t(image.width) * channels; ++i) {
      if (bytes == 2) raw.push_back(uint8_t(s[i] >> 8));  // PNG samples are big-endian
      raw.push_back(uint8_t(s[i] & 0xffu));
    }
  }
  int zlen = 0;
  unsigned char* z = stbi_zlib_compress(raw.data(), int(raw.size()), &zlen, 8);  // 8: stb's default level
  if (!z) throw Error(ErrorCode::internal, "write_grey_png: compression failed");
  std::unique_ptr<unsigned char, void (*)(void*)> zhold(z, std::free);

  std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> ihdr;
  put32(ihdr, uint32_t(image.width));
  put32(ihdr, uint32_t(image.height));
  ihdr.push_back(uint8_t(image.bits));
  ihdr.push_back(image.alpha ? 4 : 0);                      // colour type: 0 grey, 4 grey + alpha
  ihdr.push_back(0), ihdr.push_back(0), ihdr.push_back(0);  // deflate, adaptive filtering, no interlace
  chunk(png, "IHDR", ihdr);
  if (image.srgb) {
    chunk(png, "sRGB", {0});  // rendering intent: perceptual
  } else {
    std::vector<uint8_t> gama;
    put32(gama, 100000);  // gamma 1.0 (x 100000): the samples are linear
    chunk(png, "gAMA", gama);
  }
  for (const auto& [key, value] : text) {
    std::vector<uint8_t> t(key.begin(), key.end());
    t.push_back(0);
    t.insert(t.end(), value.begin(), value.end());
    chunk(png, "tEXt", t);
  }
  chunk(png, "IDAT", std::vector<uint8_t>(z, z + zlen));
  chunk(png, "IEND", {});

  return png;
}

void write_grey_png(const std::string& path, const GreyImage& image,
                    const std::vector<std::pair<std::string, std::string>>& text) {
  if (file_suffix(path) != "png") throw file_error(ErrorCode::usage, path, "image output must end in .png");
  const std::vector<uint8_t> png = encode_grey_png(image, text);
  AtomicOutputFile out(path);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
    f.close();
    if (!f) throw file_error(ErrorCode::io, path, "write failed (disk full?)");
  }
  out.commit();
}

GreyImage read_grey_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be opened");
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  GreyImage img;
  // Chunks before the image data: is there an sRGB chunk?
  for (size_t p = 8; p + 8 <= data.size();) {
    uint32_t len = uint32_t(data[p]) << 24 | uint32_t(data[p + 1]) << 16 | uint32_t(data[p + 2]) << 8 | data[p + 3];
    std::string type(reinterpret_cast<const char*>(data.data() + p + 4), 4);
    if (type == "sRGB") img.srgb = true;
    if (type == "IDAT" || type == "IEND") break;
    p += 12 + size_t(len);
  }
  int w = 0, h = 0, channels = 0;
  int len = int(data.size());
  bool sixteen = stbi_is_16_bit_from_memory(data.data(), len);
  if (!stbi_info_from_memory(data.data(), len, &w, &h, &channels))
    throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
  img.width = w, img.height = h, img.bits = sixteen ? 16 : 8;
  img.alpha = channels == 2 || channels == 4;
  int want = img.alpha ? 2 : 1;
  size_t n = size_t(w) * size_t(h) * size_t(want);
  img.samples.resize(n);
  if (sixteen) {
    stbi_us* p = stbi_load_16_from_memory(data.data(), len, &w, &h, &channels, want);
    if (!p) throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
    std::copy(p, p + n, img.samples.begin());
    stbi_image_free(p);
  } else {
    stbi_uc* p = stbi_load_from_memory(data.data(), len, &w, &h, &channels, want);
    if (!p) throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
    std::copy(p, p + n, img.samples.begin());
    stbi_image_free(p);
  }
  return img;
}

PngImage read_png(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be opened");
  std::vector<uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  PngImage img;
  static const uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  if (data.size() < 8 || !std::equal(kSignature, kSignature + 8, data.begin()))
    throw file_error(ErrorCode::invalid_input, path, "not a PNG file");
  // The chunks before the image data that say how samples map to linear values.
  for (size_t p = 8; p + 12 <= data.size();) {
    uint32_t len = uint32_t(data[p]) << 24 | uint32_t(data[p + 1]) << 16 | uint32_t(data[p + 2]) << 8 | data[p + 3];
    std::string type(reinterpret_cast<const char*>(data.data() + p + 4), 4);
    if (type == "sRGB") img.srgb = true;
    if (type == "gAMA" && len == 4 && p + 12 <= data.size()) {
      const uint8_t* g = data.data() + p + 8;
      img.gamma = double(uint32_t(g[0]) << 24 | uint32_t(g[1]) << 16 | uint32_t(g[2]) << 8 | g[3]) / 100000.0;
    }
    if (type == "IDAT" || type == "IEND") break;
    p += 12 + size_t(len);
  }
  int w = 0, h = 0, channels = 0;
  int len = int(data.size());
  if (!stbi_info_from_memory(data.data(), len, &w, &h, &channels))
    throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
  bool sixteen = stbi_is_16_bit_from_memory(data.data(), len);
  img.width = w, img.height = h, img.bits = sixteen ? 16 : 8;
  img.channels = channels;
  img.alpha = channels == 2 || channels == 4;
  size_t n = size_t(w) * size_t(h) * size_t(channels);
  img.samples.resize(n);
  if (sixteen) {
    stbi_us* p = stbi_load_16_from_memory(data.data(), len, &w, &h, &channels, img.channels);
    if (!p) throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
    std::copy(p, p + n, img.samples.begin());
    stbi_image_free(p);
  } else {
    stbi_uc* p = stbi_load_from_memory(data.data(), len, &w, &h, &channels, img.channels);
    if (!p) throw file_error(ErrorCode::invalid_input, path, "not a readable PNG file");
    std::copy(p, p + n, img.samples.begin());
    stbi_image_free(p);
  }
  return img;
}

}  // namespace aobox
