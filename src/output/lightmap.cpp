#include "output/lightmap.h"

#include <fmt/core.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "core/error.h"
#include "mesh/mesh_io.h"
#include "output/image_png.h"
#include "output/lightmap_exr.h"

namespace aobox {

size_t Lightmap::count(TexelState s) const { return size_t(std::count(state.begin(), state.end(), s)); }

namespace {

// One wave of a breadth-first fill: every texel of `front` takes the mean of
// its valued 8-neighbours (valued[] before this wave), then becomes valued.
// Returns the next front: not yet valued texels that are `eligible` and touch
// this wave.
template <typename Eligible>
std::vector<uint32_t> fill_wave(Lightmap& map, std::vector<uint8_t>& valued, const std::vector<uint32_t>& front,
                                std::vector<uint8_t>& queued, Eligible eligible) {
  const int W = map.width, H = map.height;
  std::vector<float> result(front.size());
  for (size_t i = 0; i < front.size(); ++i) {
    int x = int(front[i] % uint32_t(W)), y = int(front[i] / uint32_t(W));
    double sum = 0;
    int n = 0;
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int xx = x + dx, yy = y + dy;
        if ((!dx && !dy) || xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
        size_t j = size_t(yy) * size_t(W) + size_t(xx);
        if (valued[j]) sum += map.value[j], ++n;
      }
    result[i] = n ? float(sum / n) : map.value[front[i]];
  }
  std::vector<uint32_t> next;
  for (size_t i = 0; i < front.size(); ++i) {
    map.value[front[i]] = result[i];
    valued[front[i]] = 1;
  }
  for (uint32_t t : front) {
    int x = int(t % uint32_t(W)), y = int(t / uint32_t(W));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        int xx = x + dx, yy = y + dy;
        if (xx < 0 || yy < 0 || xx >= W || yy >= H) continue;
        uint32_t j = uint32_t(yy * W + xx);
        if (!valued[j] && !queued[j] && eligible(j)) queued[j] = 1, next.push_back(j);
      }
  }
  std::sort(next.begin(), next.end());
  return next;
}

template <typename Eligible>
std::vector<uint32_t> first_front(const Lightmap& map, const std::vector<uint8_t>& valued, std::vector<uint8_t>& queued,
                                  Eligible eligible) {
  const int W = map.width, H = map.height;
  std::vector<uint32_t> front;
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      uint32_t i = uint32_t(y * W + x);
      if (valued[i] || !eligible(i)) continue;
      bool touches = false;
      for (int dy = -1; dy <= 1 && !touches; ++dy)
        for (int dx = -1; dx <= 1 && !touches; ++dx) {
          int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < W && yy < H && valued[size_t(yy) * size_t(W) + size_t(xx)]) touches = true;
        }
      if (touches) queued[i] = 1, front.push_back(i);
    }
  return front;
}

}  // namespace

size_t fill_marked_texels(Lightmap& map) {
  size_t n = map.state.size();
  std::vector<uint8_t> valued(n), queued(n, 0);
  for (size_t i = 0; i < n; ++i) valued[i] = map.state[i] == TexelState::baked;
  auto eligible = [&](uint32_t i) { return map.state[i] == TexelState::filled; };
  std::vector<uint32_t> front = first_front(map, valued, queued, eligible);
  while (!front.empty()) front = fill_wave(map, valued, front, queued, eligible);
  size_t left = 0;
  for (size_t i = 0; i < n; ++i) left += map.state[i] == TexelState::filled && !valued[i];
  return left;
}

size_t pad_lightmap(Lightmap& map, int passes) {
  size_t n = map.state.size();
  std::vector<uint8_t> valued(n), queued(n, 0);
  for (size_t i = 0; i < n; ++i) valued[i] = map.state[i] != TexelState::empty;
  auto eligible = [&](uint32_t i) { return map.state[i] == TexelState::empty; };
  std::vector<uint32_t> front = first_front(map, valued, queued, eligible);
  size_t padded = 0;
  for (int pass = 0; pass < passes && !front.empty(); ++pass) {
    for (uint32_t t : front) map.state[t] = TexelState::padded;
    padded += front.size();
    front = fill_wave(map, valued, front, queued, eligible);
    // fill_wave queued the next ring as "eligible" while the current one was
    // still empty; the state change above keeps it from being queued twice.
  }
  return padded;
}

int parse_padding(const std::string& text) {
  if (text == "inf") return kPaddingAll;
  errno = 0;
  char* end = nullptr;
  long v = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || v < 0 || v > 1 << 20)
    throw Error(ErrorCode::usage, "--padding '" + text + "' must be a number of texels (0 or more) or 'inf'");
  return int(v);
}

namespace {
double srgb_encode(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }
double srgb_decode(double x) { return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4); }
}  // namespace

bool is_lightmap_path(const std::string& path) {
  std::string s = file_suffix(path);
  return s == "exr" || s == "png";
}

namespace {
// The PNG's samples: values clamped to [0, 1], linear or sRGB-encoded, at
// options.png_bits; alpha = coverage with options.coverage.
GreyImage lightmap_grey_image(const Lightmap& map, const LightmapWriteOptions& options) {
  GreyImage img;
  img.width = map.width, img.height = map.height, img.bits = options.png_bits, img.alpha = options.coverage;
  img.srgb = options.srgb;
  const double top = options.png_bits == 16 ? 65535.0 : 255.0;
  const size_t n = size_t(map.width) * size_t(map.height), ch = img.alpha ? 2 : 1;
  img.samples.resize(n * ch);
  for (size_t i = 0; i < n; ++i) {
    double v = std::clamp(double(map.value[i]), 0.0, 1.0);
    if (options.srgb) v = srgb_encode(v);
    img.samples[i * ch] = uint16_t(std::lround(v * top));
    if (img.alpha) img.samples[i * ch + 1] = map.covered(i) ? uint16_t(top) : 0;
  }
  return img;
}
}  // namespace

void write_lightmap(const std::string& path, const Lightmap& map, const LightmapWriteOptions& options) {
  std::string suffix = file_suffix(path);
  if (suffix == "exr") {
    ExrWriteOptions exr;
    exr.half = options.half;
    exr.coverage = options.coverage;
    exr.attributes = options.attributes;
    write_lightmap_exr(path, map, exr);
    return;
  }
  if (suffix != "png") throw file_error(ErrorCode::usage, path, "unknown lightmap format (aobox writes .exr and .png)");
  write_grey_png(path, lightmap_grey_image(map, options), options.attributes);
}

std::vector<uint8_t> encode_lightmap_png(const Lightmap& map, const LightmapWriteOptions& options) {
  return encode_grey_png(lightmap_grey_image(map, options), options.attributes);
}

void value_from_channels(const std::vector<float>& r, const std::vector<float>& g, const std::vector<float>& b,
                         std::vector<float>& value, std::string& source) {
  const size_t n = r.size();
  bool grey = g.size() != n || b.size() != n;
  if (!grey) {
    grey = true;
    for (size_t i = 0; i < n && grey; ++i) grey = r[i] == g[i] && r[i] == b[i];
  }
  value.resize(n);
  if (grey) {
    std::copy(r.begin(), r.end(), value.begin());
    source = "R";
    return;
  }
  // ITU-R BT.709 luminance weights of linear R, G, B (sRGB has the same primaries).
  for (size_t i = 0; i < n; ++i) value[i] = float(0.2126 * r[i] + 0.7152 * g[i] + 0.0722 * b[i]);
  source = "luminance";
}

LightmapFile read_lightmap(const std::string& path) {
  std::string suffix = file_suffix(path);
  LightmapFile f;
  if (suffix == "exr") {
    ExrLightmap e = read_lightmap_exr(path);
    f.map = std::move(e.map);
    f.has_coverage = e.has_coverage;
    f.has_inside_marks = e.has_inside_marks;
    f.value_source = e.value_source;
    f.encoding = "linear";
    return f;
  }
  if (suffix != "png") throw file_error(ErrorCode::usage, path, "not a lightmap (.exr or .png)");
  PngImage img = read_png(path);
  f.map = Lightmap(img.width, img.height);
  f.has_coverage = img.alpha;
  const double top = img.bits == 16 ? 65535.0 : 255.0;
  const size_t n = size_t(img.width) * size_t(img.height), ch = size_t(img.channels);
  const size_t colours = img.alpha ? ch - 1 : ch;
  // The file's gamma: sRGB chunk, else gAMA (1/G), else none (taken as linear,
  // which is what aobox's own PNGs without sRGB say with gAMA 1.0).
  // |1/G - 1| below 1e-3: gAMA 1.0 within the chunk's 5 digits.
  const bool power = !img.srgb && img.gamma > 0 && std::fabs(img.gamma - 1.0) > 1e-3;
  if (img.srgb)
    f.encoding = "sRGB";
  else if (power)
    f.encoding = fmt::format("gamma {:.4g}", 1.0 / img.gamma);
  else
    f.encoding = img.gamma > 0 ? "linear" : "linear (untagged)";
  std::vector<float> c[3];
  for (size_t k = 0; k < colours; ++k) c[k].resize(n);
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < colours; ++k) {
      double v = img.samples[i * ch + k] / top;
      // PNG gAMA: sample = linear^gamma, so linear = sample^(1/gamma).
      c[k][i] = float(img.srgb ? srgb_decode(v) : power ? std::pow(v, 1.0 / img.gamma) : v);
    }
    f.map.state[i] = (!img.alpha || img.samples[i * ch + ch - 1] > top / 2) ? TexelState::baked : TexelState::empty;
  }
  value_from_channels(c[0], c[1], c[2], f.map.value, f.value_source);
  if (colours == 1) f.value_source = "grey";
  return f;
}

}  // namespace aobox
