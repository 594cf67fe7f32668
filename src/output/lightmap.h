// A baked lightmap image and the post-processing of a lightmap bake: filling
// texels whose sample sat inside geometry from their neighbours, and padding
// (dilation) of the charts into the empty texels around them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <utility>
#include <vector>

namespace aobox {

enum class TexelState : uint8_t {
  empty = 0,   // no triangle touches it; 0 unless padding reached it
  baked = 1,   // covered and baked
  filled = 2,  // covered, but its sample was inside geometry: filled from neighbours
  padded = 3,  // empty, filled by padding
};

struct Lightmap {
  int width = 0, height = 0;
  std::vector<float> value;       // row-major from the top row (v = 1); accessibility, 0 where empty
  std::vector<TexelState> state;  // per texel
  Lightmap() = default;
  Lightmap(int w, int h)
      : width(w), height(h), value(size_t(w) * size_t(h), 0.0f), state(size_t(w) * size_t(h), TexelState::empty) {}
  bool covered(size_t i) const { return state[i] == TexelState::baked || state[i] == TexelState::filled; }
  size_t count(TexelState s) const;
};

// Padding that fills every empty texel (--padding inf).
constexpr int kPaddingAll = std::numeric_limits<int>::max();

// Texels in state `filled` take the mean of their 8 neighbours that have a
// value (baked, or filled in an earlier pass), pass after pass, so holes fill
// from their rims inwards. Returns how many stayed without a value (a chart
// whose every texel is inside geometry); those keep the value they had (0 in
// a bake: they were not baked, and read as occluded).
size_t fill_marked_texels(Lightmap& map);

// Dilation: `passes` rings of empty texels around the covered ones each take
// the mean of their already valued 8 neighbours (kPaddingAll: until no empty
// texel is left). Returns the number of texels padded.
size_t pad_lightmap(Lightmap& map, int passes);

// "16" -> 16, "inf" -> kPaddingAll. Throws aobox::Error (usage).
int parse_padding(const std::string& text);

// Metadata written with a lightmap (EXR header attributes, PNG text chunks).
using LightmapAttributes = std::vector<std::pair<std::string, std::string>>;

struct LightmapWriteOptions {
  bool half = false;      // EXR: Y as half
  bool coverage = false;  // EXR channel A / PNG alpha: 1 on covered texels, 0 elsewhere
  int png_bits = 8;       // PNG: 8 or 16 bits
  bool srgb = false;      // PNG: sRGB-encoded values (default linear, gAMA 1.0)
  LightmapAttributes attributes;
};

// .exr (lightmap_exr.h) or .png (image_png.h) by the suffix of `path`.
// Throws aobox::Error (usage for another suffix, io on write failure).
void write_lightmap(const std::string& path, const Lightmap& map, const LightmapWriteOptions& options);

// True for the suffixes write_lightmap writes (.exr, .png).
bool is_lightmap_path(const std::string& path);

struct LightmapFile {
  Lightmap map;               // values linear in [0, 1]; state baked where covered (everywhere without coverage)
  bool has_coverage = false;  // an EXR A channel or a PNG alpha channel
};
// Reads what write_lightmap writes (an sRGB PNG is decoded to linear).
LightmapFile read_lightmap(const std::string& path);

}  // namespace aobox
