#include "cache/texel_image.h"

#include <cmath>

#include "core/sampling.h"

namespace aobox {

float cos_normal_limit(const TexelGatherOptions& options) { return std::cos(options.normal_degrees * kPi / 180.0f); }

TexelImage make_texel_image(const TexelGrid& grid) {
  TexelImage image;
  image.width = grid.width;
  image.height = grid.height;
  const size_t count = size_t(grid.width) * size_t(grid.height);
  image.state.assign(count, kNotBaked);
  image.value.assign(count, 0.0f);
  image.first_sample.assign(count, UINT32_MAX);
  uint32_t next = 0;
  for (size_t g = 0; g < grid.texels->size(); ++g) {
    if ((*grid.inside)[g]) continue;
    uint32_t t = (*grid.texels)[g];
    image.state[t] = kUnknown;
    image.first_sample[t] = next;
    next += uint32_t(grid.samples_per_texel);
    image.texel_of_sample.insert(image.texel_of_sample.end(), grid.samples_per_texel, t);
  }
  return image;
}

// Whether corner texel c may be read at texel t: on one smooth patch with it.
bool corner_serves(const SamplePoints& points, const TexelImage& image, size_t c, size_t t, float texel_distance,
                   float cos_normal, float reach) {
  uint32_t pc = image.first_sample[c], pt = image.first_sample[t];
  if (dot(points.normal[pc], points.normal[pt]) < cos_normal) return false;
  float limit = reach * texel_distance * std::fmax(points.spacing[pt], points.spacing[pc]);
  return length(points.position[pc] - points.position[pt]) <= limit;
}

// The unknown texels, ascending.
std::vector<uint32_t> unknown_texels(const TexelImage& image) {
  std::vector<uint32_t> unknown;
  for (size_t t = 0; t < image.state.size(); ++t)
    if (image.state[t] == kUnknown) unknown.push_back(uint32_t(t));
  return unknown;
}

}  // namespace aobox
