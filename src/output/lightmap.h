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

// The PNG write_lightmap writes, in memory (a glTF output's occlusion texture).
std::vector<uint8_t> encode_lightmap_png(const Lightmap& map, const LightmapWriteOptions& options);

// True for the suffixes write_lightmap writes (.exr, .png).
bool is_lightmap_path(const std::string& path);

// One value per texel from a colour image's channels, as `aobox compare`
// takes it from other bakers' files: R when the file has R only or R = G = B
// on every texel (`source` "R"), else the Rec. 709 luminance
// 0.2126 R + 0.7152 G + 0.0722 B (`source` "luminance"). `g` and `b` are
// empty for a file with one channel. Writes `value` (resized to r.size()).
void value_from_channels(const std::vector<float>& r, const std::vector<float>& g, const std::vector<float>& b,
                         std::vector<float>& value, std::string& source);

struct LightmapFile {
  Lightmap map;                   // values linear in [0, 1]; state baked where covered (everywhere without
                                  // coverage), filled where aobox's EXR `inside` channel marks the texel
  bool has_coverage = false;      // an EXR A channel or a PNG alpha channel
  bool has_inside_marks = false;  // an aobox EXR with the `inside` channel (written with --coverage)
  std::string value_source;       // the channel the value came from: "Y", "grey", "R" or "luminance"
  std::string encoding;           // how samples became linear: "linear" (EXR, PNG gAMA 1.0), "sRGB" (PNG sRGB
                                  // chunk), "gamma G" (PNG gAMA 1/G), "linear (untagged)" (PNG without either)
};
// Reads an EXR (Y, or R, G, B: read_lightmap_exr) or a PNG of 8 or 16 bits,
// grey or colour, with or without alpha; an sRGB chunk or a gAMA other than
// 1.0 is decoded to linear. Coverage from A / alpha (> half).
LightmapFile read_lightmap(const std::string& path);

}  // namespace aobox
