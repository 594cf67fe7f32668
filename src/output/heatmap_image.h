// A lightmap's error as a picture: the heatmap image of `aobox compare
// A.exr B.exr --heatmap` and `aobox sweep --texels --heatmap`.
#pragma once

#include <cstdint>

#include "output/image_png.h"

namespace aobox {

// A width x height image, one pixel per texel (row 0 = the top row, as the
// lightmap): |test - reference| on the error ramp (colour_ramp.h, `scale` =
// full red) where mask is non-zero, black elsewhere. The three arrays hold
// width * height values.
RgbImage lightmap_heatmap(int width, int height, const float* reference, const float* test, const uint8_t* mask,
                          double scale);

}  // namespace aobox
