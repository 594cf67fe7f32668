#include "output/heatmap_image.h"

#include <algorithm>

#include "output/colour_ramp.h"

namespace aobox {

RgbImage lightmap_heatmap(int width, int height, const float* reference, const float* test, const uint8_t* mask,
                          double scale) {
  RgbImage img(width, height);
  const size_t n = size_t(width) * size_t(height);
  for (size_t i = 0; i < n; ++i) {
    Rgb8 c = mask[i] ? error_ramp_colour(double(test[i]) - double(reference[i]), scale) : Rgb8{0, 0, 0};
    std::copy(c.begin(), c.end(), img.rgb.begin() + long(3 * i));
  }
  return img;
}

}  // namespace aobox
