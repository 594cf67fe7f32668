// The texel gather's working image (texel_gather.cpp and its stages in
// texel_border.cpp and texel_lines.cpp): per image texel a state, a value and a first sample,
// and the tests every stage shares. Internal to the gather.
#pragma once

#include <cstdint>
#include <vector>

#include "cache/texel_gather.h"

namespace aobox {

// kNotBaked: outside every chart; kFoundInside: inside geometry (no cell
// reads it; filled by the lightmap from its neighbours, whether or not its
// rays were traced before it was found so).
// kReadAlongLine: a lattice texel of a coarser level read along a line
// (texel_lines.h), which serves as a corner of the cells below as a
// computed one does.
enum TexelState : uint8_t {
  kNotBaked = 0,
  kUnknown = 1,
  kComputed = 2,
  kInterpolated = 3,
  kFoundInside = 4,
  kReadAlongLine = 5
};

inline bool not_baked(uint8_t state) { return state == kNotBaked || state == kFoundInside; }
inline bool serves_as_corner(uint8_t state) { return state == kComputed || state == kReadAlongLine; }
inline bool known(uint8_t state) { return state == kComputed || state == kInterpolated || state == kReadAlongLine; }

// Per image texel: its state, value, first sample, position and normal.
struct TexelImage {
  int width = 0, height = 0;
  std::vector<uint8_t> state;
  std::vector<float> value;
  std::vector<uint32_t> first_sample;  // UINT32_MAX: not baked
  std::vector<uint32_t> texel_of_sample;
  std::vector<uint8_t> largest_cell;  // per texel: the largest cell its chart interpolates (chart_cell_limits)

  size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
  bool inside_image(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
};

// cos(options.normal_degrees): how far two texels' normals may turn for
// one to be read at the other (cells, border neighbours, lines).
float cos_normal_limit(const TexelGatherOptions& options);

// Every covered texel not inside geometry unknown, the others not baked.
TexelImage make_texel_image(const TexelGrid& grid);

// Whether corner texel c may be read at texel t: on one smooth patch with it.
bool corner_serves(const SamplePoints& points, const TexelImage& image, size_t c, size_t t, float texel_distance,
                   float cos_normal, float reach);

// The unknown texels, ascending.
std::vector<uint32_t> unknown_texels(const TexelImage& image);

}  // namespace aobox
