#include "output/colour_ramp.h"

#include <cmath>

namespace aobox {

namespace {
// ColorBrewer RdYlBu, 5 classes, reversed (see colour_ramp.h).
constexpr Rgb8 kStops[5] = {
    {0x31, 0x36, 0x95}, {0x74, 0xad, 0xd1}, {0xff, 0xff, 0xbf}, {0xf4, 0x6d, 0x43}, {0xa5, 0x00, 0x26}};
}  // namespace

Rgb8 error_ramp_colour(double error, double scale) {
  double t = scale > 0 ? std::fabs(error) / scale : 1.0;
  if (!(t < 1.0)) return kStops[4];  // also NaN
  double x = t * 4.0;                // four segments between five stops
  int i = int(x);
  double f = x - i;
  Rgb8 c;
  for (int k = 0; k < 3; ++k)
    c[k] = uint8_t(std::lround(double(kStops[i][k]) + f * (double(kStops[i + 1][k]) - double(kStops[i][k]))));
  return c;
}

}  // namespace aobox
