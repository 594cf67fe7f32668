// The error colour ramp shared by `aobox compare --heatmap` and
// `aobox render --heatmap`: |error| from 0 to `scale` runs through the five
// stops of ColorBrewer's RdYlBu (Brewer 2002), reversed so that small is blue:
//
//   t = min(|error| / scale, 1)   0      0.25     0.5      0.75     1
//   colour (sRGB)                 313695 74add1   ffffbf   f46d43   a50026
//                                 dark   light    pale     orange   dark
//                                 blue   blue     yellow            red
//
// linearly interpolated in 8-bit sRGB between stops; errors above `scale` are
// all dark red. Blue is good, red is bad, and the pale yellow in the middle
// marks half the scale, so the scale can be read off the picture.
#pragma once

#include <array>
#include <cstdint>

namespace aobox {

using Rgb8 = std::array<uint8_t, 3>;

// Colour of an error on the ramp above. `scale` > 0 is the |error| shown as
// full red; a NaN error or a scale <= 0 gives the t = 1 colour.
Rgb8 error_ramp_colour(double error, double scale);

}  // namespace aobox
