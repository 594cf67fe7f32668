#include "cache/texel_lines.h"

#include <cmath>

#include "cache/texel_border.h"
#include "core/parallel.h"

namespace aobox {

namespace {

constexpr float kDiagonal = 1.41421356f;  // texel distance to a diagonal neighbour

}  // namespace

float line_estimate(const SamplePoints& points, const TexelGatherOptions& options, const TexelImage& image, size_t t,
                    int h, float cos_normal) {
  const int x = int(t % size_t(image.width)), y = int(t / size_t(image.width));
  const float agree = (h == 1 ? kLineSpreadShare : kLatticeLineSpreadShare) * options.spread;
  // Half the directions: each line holds the texel's two sides.
  const int lines[4][2] = {{1, 0}, {0, 1}, {1, 1}, {1, -1}};
  float closest = INFINITY, estimate = -1.0f;
  for (const auto& d : lines) {
    const int ax = x - h * d[0], ay = y - h * d[1], bx = x + h * d[0], by = y + h * d[1];
    if (!image.inside_image(ax, ay) || !image.inside_image(bx, by)) continue;
    const size_t a = image.index(ax, ay), b = image.index(bx, by);
    if (!known(image.state[a]) || !known(image.state[b])) continue;
    const float difference = std::fabs(image.value[a] - image.value[b]);
    if (difference > agree || difference >= closest) continue;
    const float texel_distance = float(h) * (d[0] != 0 && d[1] != 0 ? kDiagonal : 1.0f);
    if (!corner_serves(points, image, a, t, texel_distance, cos_normal, options.reach) ||
        !corner_serves(points, image, b, t, texel_distance, cos_normal, options.reach))
      continue;
    closest = difference;
    estimate = 0.5f * (image.value[a] + image.value[b]);
  }
  return estimate;
}

size_t fill_along_lines(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                        const TexelGatherOptions& options, const std::vector<uint32_t>& texels, int h,
                        TexelState confirmed, TexelImage& image, TexelGatherStats& stats) {
  std::vector<uint32_t> unknown;
  for (uint32_t t : texels)
    if (image.state[t] == kUnknown) unknown.push_back(t);
  if (unknown.empty()) return 0;
  // Every estimate reads known texels only, and all are made before any is
  // kept: the result does not depend on the threads.
  const float cos_normal = cos_normal_limit(options);
  std::vector<float> estimate(unknown.size(), -1.0f);
  parallel_for(unknown.size(), 1024, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) estimate[i] = line_estimate(points, options, image, unknown[i], h, cos_normal);
  });
  return keep_probed_estimates(scene, points, grid, options, unknown, estimate, confirmed, image, stats);
}

}  // namespace aobox
