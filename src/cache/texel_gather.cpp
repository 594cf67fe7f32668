#include "cache/texel_gather.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "cache/texel_border.h"
#include "cache/texel_image.h"
#include "cache/texel_lines.h"
#include "core/parallel.h"
#include "reference/monte_carlo.h"

namespace aobox {

namespace {

// A cell of kCentreCheckFrom or more texels a side is interpolated only
// when its computed centre texel is within kCentreShare of the spread of
// what its corners predict there: corners alone miss a shadow or a feature
// inside the cell (cellar at step 8: max error 0.19 without the check).
// Cells of 4 are not checked: their centres were 54 k of the house's 394 k
// computed texels, and without them the error over all of its texels fell
// (RMSE 0.00977 -> 0.00966 against 512 rays; 2040 -> 2109 texels over
// 0.05, same max), as on the cellar (0.00772 -> 0.00778) and the human
// (0.00673 -> 0.00671), at 11%, 7% and 15% fewer rays (docs/lightmaps.md).
constexpr int kCentreCheckFrom = 8;
constexpr float kCentreShare = 0.5f;

// A chart interpolates cells of s texels a side only when it has room for
// kCellsPerChart of them (s^2 kCellsPerChart texels): in a small chart
// nearly every larger cell touches its border, and those that do not still
// interpolate over a span its geometry changes within. The cellar's charts
// are its triangles, about 330 texels each: with step 4 nearly all of its
// 4-cells are refined anyway, and step 2 measured 2.37x against 2.08x at
// equal error, while the unwrapped human, with larger charts, lost at step
// 2 (2.38x against 2.83x): docs/lightmaps.md.
constexpr uint64_t kCellsPerChart = 64;

void chart_cell_limits(const TexelGrid& grid, int step, TexelImage& image) {
  image.largest_cell.assign(image.state.size(), uint8_t(step));
  if (!grid.chart) return;
  std::vector<uint64_t> texels_of_chart;
  for (uint32_t c : *grid.chart) {
    if (c >= texels_of_chart.size()) texels_of_chart.resize(size_t(c) + 1, 0);
    ++texels_of_chart[c];
  }
  for (size_t g = 0; g < grid.texels->size(); ++g) {
    int s = step;
    while (s > 2 && texels_of_chart[(*grid.chart)[g]] < kCellsPerChart * uint64_t(s) * uint64_t(s)) s /= 2;
    image.largest_cell[(*grid.texels)[g]] = uint8_t(s);
  }
}

// Whether the cell [x0, x0 + s]^2 is larger than one of its corners' charts interpolates.
bool cell_too_large(int x0, int y0, int s, const TexelImage& image) {
  const int xs[2] = {x0, std::min(x0 + s, image.width - 1)}, ys[2] = {y0, std::min(y0 + s, image.height - 1)};
  for (int k = 0; k < 4; ++k) {
    const size_t c = image.index(xs[k & 1], ys[k >> 1]);
    if (!not_baked(image.state[c]) && s > image.largest_cell[c]) return true;
  }
  return false;
}

// Which texels to compute go through the inside test first: all of them
// (the first lattice), or only those near a texel it found inside.
enum class InsideTests { every_texel, near_found_inside };

// A texel is tested before its bake, after the first lattice, only within
// the lattice's step of one found inside; the others are tested after it,
// and only when they read below kInsideBelow: a texel inside geometry has
// most of its rays hit its back faces. So geometry narrower than the
// lattice, with no lattice texel under it, still has its texels found
// inside, after a bake. On the house this leaves out the tests of most
// computed texels, about a third of its bake (docs/lightmaps.md).
constexpr float kInsideBelow = 0.1f;

// The first lattice's spacing: the largest power of 2 up to options.step.
int lattice_step(const TexelGatherOptions& options) {
  int step = 1;
  while (step * 2 <= std::max(1, options.step)) step *= 2;
  return step;
}

bool near_found_inside(const TexelImage& image, uint32_t t, int reach) {
  const int x = int(t % uint32_t(image.width)), y = int(t / uint32_t(image.width));
  for (int yy = std::max(0, y - reach); yy <= std::min(image.height - 1, y + reach); ++yy)
    for (int xx = std::max(0, x - reach); xx <= std::min(image.width - 1, x + reach); ++xx)
      if (image.state[image.index(xx, yy)] == kFoundInside) return true;
  return false;
}

// Runs the grid's inside test on texels[i] for the i listed in `tested`:
// marks those inside kFoundInside and adds the rays to test_rays[i].
// Returns per texel whether it was found inside.
std::vector<uint8_t> test_inside(const TexelGrid& grid, const std::vector<uint32_t>& texels,
                                 const std::vector<size_t>& tested, TexelImage& image, std::vector<uint16_t>& test_rays,
                                 TexelGatherStats& stats) {
  std::vector<uint8_t> inside(texels.size(), 0);
  if (tested.empty()) return inside;
  std::vector<uint32_t> covered(tested.size());
  for (size_t j = 0; j < tested.size(); ++j) covered[j] = uint32_t((*grid.slot)[texels[tested[j]]]);
  const InsideTestResult test = grid.inside_test(covered);
  for (size_t j = 0; j < tested.size(); ++j) {
    test_rays[tested[j]] = uint16_t(test_rays[tested[j]] + test.rays[j]);
    stats.rays += test.rays[j];
    if (!test.inside[j]) continue;
    inside[tested[j]] = 1;
    image.state[texels[tested[j]]] = kFoundInside;
  }
  return inside;
}

// The inside test before the bake: marks kFoundInside those of `texels` it
// finds inside geometry; test_rays[i]: the rays it traced at texels[i];
// untested[i]: 1 where the test was left for after the bake.
void test_inside_before_bake(const TexelGrid& grid, const std::vector<uint32_t>& texels, InsideTests tests, int reach,
                             TexelImage& image, std::vector<uint16_t>& test_rays, std::vector<uint8_t>& untested,
                             TexelGatherStats& stats) {
  test_rays.assign(texels.size(), 0);
  untested.assign(texels.size(), 0);
  if (!grid.inside_test) return;
  std::vector<size_t> tested;  // indices into texels
  for (size_t i = 0; i < texels.size(); ++i) {
    if (tests == InsideTests::every_texel || near_found_inside(image, texels[i], reach))
      tested.push_back(i);
    else
      untested[i] = 1;
  }
  test_inside(grid, texels, tested, image, test_rays, stats);
}

// The rays traced at each requested texel: its inside tests', and its
// samples' Monte Carlo rays unless the test before its bake found it inside.
std::vector<uint32_t> rays_at_texels(const std::vector<uint32_t>& requested, const std::vector<uint16_t>& test_rays,
                                     const std::vector<uint8_t>& baked, uint64_t rays_per_texel) {
  std::vector<uint32_t> rays(requested.size());
  for (size_t i = 0; i < requested.size(); ++i) rays[i] = test_rays[i] + (baked[i] ? uint32_t(rays_per_texel) : 0u);
  return rays;
}

// Computes the listed texels (all their samples) with the Monte Carlo baker,
// but those inside geometry. Returns the rays traced at each.
std::vector<uint32_t> compute_texels_here(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                                          const TexelGatherOptions& options, const std::vector<uint32_t>& requested,
                                          InsideTests tests, TexelImage& image, std::vector<float>& sample_values,
                                          TexelGatherStats& stats) {
  std::vector<uint16_t> test_rays;
  std::vector<uint8_t> untested;
  test_inside_before_bake(grid, requested, tests, lattice_step(options), image, test_rays, untested, stats);
  const size_t K = grid.samples_per_texel;
  std::vector<uint8_t> baked(requested.size());
  std::vector<uint32_t> texels;  // those baked
  for (size_t i = 0; i < requested.size(); ++i) {
    baked[i] = image.state[requested[i]] != kFoundInside;
    if (baked[i]) texels.push_back(requested[i]);
  }
  const uint64_t rays_per_texel = uint64_t(K) * std::max<uint32_t>(options.rays, 1);
  if (texels.empty()) return rays_at_texels(requested, test_rays, baked, rays_per_texel);
  std::vector<uint32_t> subset;
  subset.reserve(texels.size() * K);
  for (uint32_t t : texels)
    for (size_t k = 0; k < K; ++k) subset.push_back(image.first_sample[t] + uint32_t(k));
  MonteCarloOptions mc;
  mc.rays = options.rays;
  mc.seed = options.seed;
  mc.max_distance = options.max_distance;
  MonteCarloStats mc_stats;
  std::vector<float> values = bake_monte_carlo(scene, scene.frame(), points, mc, {}, &mc_stats, &subset);
  stats.rays += mc_stats.rays_traced;
  for (size_t i = 0; i < texels.size(); ++i) {
    double sum = 0;
    for (size_t k = 0; k < K; ++k) {
      sample_values[subset[i * K + k]] = values[i * K + k];
      sum += values[i * K + k];
    }
    image.value[texels[i]] = float(sum / double(K));
    image.state[texels[i]] = kComputed;
  }
  std::vector<size_t> dark_untested;
  for (size_t i = 0; i < requested.size(); ++i)
    if (untested[i] && image.state[requested[i]] == kComputed && image.value[requested[i]] < kInsideBelow)
      dark_untested.push_back(i);
  const std::vector<uint8_t> inside = test_inside(grid, requested, dark_untested, image, test_rays, stats);
  // What such a texel read is dropped, so that every MPI rank holds the same.
  for (size_t i = 0; i < requested.size(); ++i) {
    if (!inside[i]) continue;
    image.value[requested[i]] = 0.0f;
    for (size_t k = 0; k < K; ++k) sample_values[image.first_sample[requested[i]] + k] = 0.0f;
  }
  return rays_at_texels(requested, test_rays, baked, rays_per_texel);
}

// A rank's slice [begin, end) of `requested`, exchanged: per texel 1 when
// computed (0: found inside geometry), the rays traced at it (its bits in a
// float's place: MPI moves them unchanged), and its samples' values.
constexpr size_t kTexelHeader = 2;

std::vector<float> pack_texel_slice(const std::vector<uint32_t>& requested, size_t begin, size_t end,
                                    const std::vector<uint32_t>& rays_at, const TexelImage& image,
                                    const std::vector<float>& sample_values, size_t K) {
  const size_t width = K + kTexelHeader;
  std::vector<float> packed(requested.size() * width, 0.0f);
  for (size_t i = begin; i < end; ++i) {
    const uint32_t t = requested[i];
    const bool computed = image.state[t] == kComputed;
    packed[i * width] = computed ? 1.0f : 0.0f;
    std::memcpy(&packed[i * width + 1], &rays_at[i - begin], sizeof(float));
    if (computed)
      for (size_t k = 0; k < K; ++k) packed[i * width + kTexelHeader + k] = sample_values[image.first_sample[t] + k];
  }
  return packed;
}

// The texels of `requested` as compute_texels_here leaves them on one process,
// from every rank's packed slice: the same states, values and rays.
void unpack_texels(const TexelGrid& grid, const std::vector<uint32_t>& requested, const std::vector<float>& packed,
                   TexelImage& image, std::vector<float>& sample_values, TexelGatherStats& stats) {
  const size_t K = grid.samples_per_texel, width = K + kTexelHeader;
  for (size_t i = 0; i < requested.size(); ++i) {
    const uint32_t t = requested[i];
    uint32_t rays = 0;
    std::memcpy(&rays, &packed[i * width + 1], sizeof rays);
    stats.rays += rays;
    if (packed[i * width] == 0.0f) {
      image.state[t] = kFoundInside;
      continue;
    }
    double sum = 0;
    for (size_t k = 0; k < K; ++k) {
      sample_values[image.first_sample[t] + k] = packed[i * width + kTexelHeader + k];
      sum += packed[i * width + kTexelHeader + k];
    }
    image.value[t] = float(sum / double(K));
    image.state[t] = kComputed;
  }
}

// Computes the listed texels: split among MPI ranks (each texel's value
// depends only on its samples' indices and the seed) and exchanged.
void compute_texels(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                    const TexelGatherOptions& options, const std::vector<uint32_t>& requested, InsideTests tests,
                    TexelImage& image, std::vector<float>& sample_values, TexelGatherStats& stats) {
  const WorkShare& share = options.share ? *options.share : whole_work();
  if (!share.exchanges()) {
    compute_texels_here(scene, points, grid, options, requested, tests, image, sample_values, stats);
    return;
  }
  const auto [begin, end] = share.range(requested.size());
  const std::vector<uint32_t> mine(requested.begin() + long(begin), requested.begin() + long(end));
  TexelGatherStats mine_stats;
  const std::vector<uint32_t> rays_at =
      compute_texels_here(scene, points, grid, options, mine, tests, image, sample_values, mine_stats);
  const size_t K = grid.samples_per_texel;
  std::vector<float> packed = pack_texel_slice(requested, begin, end, rays_at, image, sample_values, K);
  exchange_slices(share, packed, begin * (K + kTexelHeader), end * (K + kTexelHeader));
  unpack_texels(grid, requested, packed, image, sample_values, stats);
}

// A shard's final pass: only the texels of its range of the covered texels.
std::vector<uint32_t> texels_of_shard(const TexelGrid& grid, const TexelGatherOptions& options,
                                      std::vector<uint32_t> texels) {
  if (!options.share || !options.share->is_shard()) return texels;
  // Plain names, not a structured binding: C++17 lambdas cannot capture those (clang refuses).
  const std::pair<size_t, size_t> range = options.share->range(grid.texels->size());
  const size_t begin = range.first, end = range.second;
  texels.erase(std::remove_if(texels.begin(), texels.end(),
                              [&](uint32_t t) {
                                const size_t g = size_t((*grid.slot)[t]);
                                return g < begin || g >= end;
                              }),
               texels.end());
  return texels;
}

// Whether the four corners of the cell [x0, x0 + s] x [y0, y0 + s] (clamped
// to the image) are computed (or read along a line at a coarser level:
// serves_as_corner) and agree within the spread.
// A corner outside every chart (an empty texel) is left out: at a chart's
// border the cells that straddle it are read from the three corners inside
// (MinCorners), and the border texels need not all be computed. A corner
// found inside geometry fails the cell instead: the geometry standing there
// casts a contact shadow along its foot, which the other three corners do
// not see. Until 2026-12-18 it was left out as an empty one. Against Monte
// Carlo over every texel, the cellar 1024^2 (1024 rays) then went from max
// error 0.254 to 0.114 and RMSE 0.00790 to 0.00737, and the FZK house
// 2048^2 (512 rays) from 0.586 to 0.352 and 0.00969 to 0.00959, at 1% more
// rays (docs/lightmaps.md).
constexpr int kMinCorners = 3;

bool corners_agree(const TexelGatherOptions& options, int x0, int y0, int s, const TexelImage& image) {
  const int xs[2] = {x0, std::min(x0 + s, image.width - 1)}, ys[2] = {y0, std::min(y0 + s, image.height - 1)};
  float lo = INFINITY, hi = -INFINITY;
  int computed = 0;
  for (int k = 0; k < 4; ++k) {
    size_t c = image.index(xs[k & 1], ys[k >> 1]);
    if (image.state[c] == kFoundInside) return false;
    if (not_baked(image.state[c])) continue;
    if (!serves_as_corner(image.state[c])) return false;
    ++computed;
    lo = std::fmin(lo, image.value[c]);
    hi = std::fmax(hi, image.value[c]);
  }
  return computed >= kMinCorners && hi - lo <= options.spread;
}

// Bilinear weights of the point (fx, fy) over the computed corners, renormalised.
float blend_corners(const TexelImage& image, const size_t corner[4], float fx, float fy) {
  const float w[4] = {(1 - fx) * (1 - fy), fx * (1 - fy), (1 - fx) * fy, fx * fy};
  float sum = 0, total = 0;
  for (int k = 0; k < 4; ++k) {
    if (!serves_as_corner(image.state[corner[k]])) continue;
    sum += w[k] * image.value[corner[k]];
    total += w[k];
  }
  return total > 0 ? sum / total : -1.0f;
}

// The centre texel of a cell large enough to be checked at it.
bool cell_centre(int x0, int y0, int s, const TexelImage& image, size_t& centre) {
  if (s < kCentreCheckFrom) return false;
  int x = x0 + s / 2, y = y0 + s / 2;
  if (!image.inside_image(x, y)) return false;
  centre = image.index(x, y);
  return true;
}

// The cell [x0, x0 + s] x [y0, y0 + s]: interpolates its unknown texels and
// returns true when its corners allow it (all four serving, agreeing, on one
// smooth patch with every texel to fill, and a computed centre texel close
// to what they predict there); else leaves it unchanged.
bool interpolate_cell(const SamplePoints& points, const TexelGatherOptions& options, int x0, int y0, int s,
                      TexelImage& image, std::vector<float>& cell_values) {
  if (!corners_agree(options, x0, y0, s, image)) return false;
  const int xs[2] = {x0, std::min(x0 + s, image.width - 1)}, ys[2] = {y0, std::min(y0 + s, image.height - 1)};
  size_t corner[4];
  for (int k = 0; k < 4; ++k) corner[k] = image.index(xs[k & 1], ys[k >> 1]);
  const float cos_normal = cos_normal_limit(options);
  const int x_end = xs[1], y_end = ys[1];
  cell_values.assign(size_t(s + 1) * size_t(s + 1), -1.0f);
  for (int y = y0; y <= y_end; ++y)
    for (int x = x0; x <= x_end; ++x) {
      size_t t = image.index(x, y);
      if (image.state[t] != kUnknown) continue;
      float fx = xs[1] > xs[0] ? float(x - xs[0]) / float(xs[1] - xs[0]) : 0.0f;
      float fy = ys[1] > ys[0] ? float(y - ys[0]) / float(ys[1] - ys[0]) : 0.0f;
      for (int k = 0; k < 4; ++k) {
        if (!serves_as_corner(image.state[corner[k]])) continue;
        float dx = float(x - xs[k & 1]), dy = float(y - ys[k >> 1]);
        if (!corner_serves(points, image, corner[k], t, std::sqrt(dx * dx + dy * dy), cos_normal, options.reach))
          return false;
      }
      float v = blend_corners(image, corner, fx, fy);
      if (v < 0) return false;
      cell_values[size_t(y - y0) * size_t(s + 1) + size_t(x - x0)] = v;
    }
  size_t centre;
  if (cell_centre(x0, y0, s, image, centre) && image.state[centre] == kComputed) {
    float fx = float(s / 2) / float(std::max(1, xs[1] - xs[0])), fy = float(s / 2) / float(std::max(1, ys[1] - ys[0]));
    float predicted = blend_corners(image, corner, fx, fy);
    if (std::fabs(predicted - image.value[centre]) > kCentreShare * options.spread) return false;
  }
  for (int y = y0; y <= y_end; ++y)
    for (int x = x0; x <= x_end; ++x) {
      float v = cell_values[size_t(y - y0) * size_t(s + 1) + size_t(x - x0)];
      if (v < 0) continue;
      size_t t = image.index(x, y);
      image.value[t] = v;
      image.state[t] = kInterpolated;
    }
  return true;
}

// The unknown texels on the lattice of spacing s within the cells to refine
// (cells of spacing 2 s, listed by their lower corner).
std::vector<uint32_t> lattice_texels(const TexelImage& image, const std::vector<std::pair<int, int>>& cells, int s) {
  std::vector<uint32_t> out;
  for (const auto& [x0, y0] : cells)
    for (int y = y0; y <= y0 + 2 * s; y += s)
      for (int x = x0; x <= x0 + 2 * s; x += s) {
        if (!image.inside_image(x, y)) continue;
        size_t t = image.index(x, y);
        if (image.state[t] == kUnknown) out.push_back(uint32_t(t));
      }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

bool any_unknown(int x0, int y0, int s, const TexelImage& image) {
  for (int y = y0; y <= std::min(y0 + s, image.height - 1); ++y)
    for (int x = x0; x <= std::min(x0 + s, image.width - 1); ++x)
      if (image.state[image.index(x, y)] == kUnknown) return true;
  return false;
}

// The centres still unknown of the cells whose corners agree: computed
// before those cells are judged.
std::vector<uint32_t> centres_to_check(const TexelGatherOptions& options, const std::vector<std::pair<int, int>>& cells,
                                       int s, const TexelImage& image) {
  std::vector<uint32_t> out;
  for (const auto& [x0, y0] : cells) {
    size_t centre;
    if (cell_centre(x0, y0, s, image, centre) && image.state[centre] == kUnknown && any_unknown(x0, y0, s, image) &&
        !cell_too_large(x0, y0, s, image) && corners_agree(options, x0, y0, s, image))
      out.push_back(uint32_t(centre));
  }
  return out;
}

// Tries to interpolate the cells; returns those that must be split (in the
// order of `cells`). Cells of one level touch only along their edges and at
// corners, so they go in four passes, one per parity of their lattice column
// and row: the cells of one pass share no texel and run in parallel, and the
// result does not depend on the thread count.
std::vector<std::pair<int, int>> interpolate_cells(const SamplePoints& points, const TexelGatherOptions& options,
                                                   const std::vector<std::pair<int, int>>& cells, int s,
                                                   TexelImage& image) {
  std::vector<uint8_t> split(cells.size(), 0);
  for (int parity = 0; parity < 4; ++parity)
    parallel_for(cells.size(), 256, [&](size_t b, size_t e) {
      std::vector<float> scratch;
      for (size_t i = b; i < e; ++i) {
        const auto& [x0, y0] = cells[i];
        if (((x0 / s) & 1) + 2 * ((y0 / s) & 1) != parity || !any_unknown(x0, y0, s, image)) continue;
        split[i] = cell_too_large(x0, y0, s, image) || !interpolate_cell(points, options, x0, y0, s, image, scratch);
      }
    });
  std::vector<std::pair<int, int>> out;
  for (size_t i = 0; i < cells.size(); ++i)
    if (split[i]) out.push_back(cells[i]);
  return out;
}

// The four children of each cell of spacing 2 s.
std::vector<std::pair<int, int>> child_cells(const std::vector<std::pair<int, int>>& cells, int s,
                                             const TexelImage& image) {
  std::vector<std::pair<int, int>> children;
  for (const auto& [x0, y0] : cells)
    for (int dy = 0; dy < 2; ++dy)
      for (int dx = 0; dx < 2; ++dx) {
        int x = x0 + dx * s, y = y0 + dy * s;
        if (image.inside_image(x, y)) children.push_back({x, y});
      }
  return children;
}

// The new lattice texels of the split cells of spacing 2 h, their edges'
// middles and their centres, read along lines where they can be
// (texel_lines.h), then computed: first any of them between two known
// texels h away; then the edge texels left are computed; then the centres
// again, now also between two edge texels just computed (across a contact
// line the edges are computed, and the centre is read along it); the
// centres left are computed. The last level (h = 1) also reads every other
// unknown texel in its first round, as interpolated; a coarser level's
// texels read so serve as corners below. Returns the texels computed.
size_t compute_level_along_lines(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                                 const TexelGatherOptions& options, const std::vector<std::pair<int, int>>& split,
                                 int h, TexelImage& image, std::vector<float>& sample_values, TexelGatherStats& stats) {
  const TexelState read = h == 1 ? kInterpolated : kReadAlongLine;
  const std::vector<uint32_t> level = lattice_texels(image, split, h);
  const std::vector<uint32_t> first = h == 1 ? unknown_texels(image) : level;
  stats.texels_on_lines += fill_along_lines(scene, points, grid, options, first, h, read, image, stats);
  // The cells start at multiples of 2 h: their centres are h past one in both axes.
  std::vector<uint32_t> edges, centres;
  for (uint32_t t : level) {
    if (image.state[t] != kUnknown) continue;
    const uint32_t x = t % uint32_t(image.width), y = t / uint32_t(image.width);
    (x % uint32_t(2 * h) == uint32_t(h) && y % uint32_t(2 * h) == uint32_t(h) ? centres : edges).push_back(t);
  }
  compute_texels(scene, points, grid, options, edges, InsideTests::near_found_inside, image, sample_values, stats);
  stats.texels_on_lines += fill_along_lines(scene, points, grid, options, centres, h, read, image, stats);
  std::vector<uint32_t> left;
  for (uint32_t t : centres)
    if (image.state[t] == kUnknown) left.push_back(t);
  compute_texels(scene, points, grid, options, left, InsideTests::near_found_inside, image, sample_values, stats);
  return edges.size() + left.size();
}

}  // namespace

std::vector<float> bake_texels_adaptively(const TracedScene& scene, const TexelGrid& grid, const SamplePoints& points,
                                          const TexelGatherOptions& options, const ProgressCallback& progress,
                                          TexelGatherStats* stats_out) {
  TexelGatherStats stats;
  TexelImage image = make_texel_image(grid);
  std::vector<float> sample_values(points.size(), 0.0f);
  const int step = lattice_step(options);
  chart_cell_limits(grid, step, image);
  // The first lattice: every cell of spacing `step` over the image.
  std::vector<std::pair<int, int>> cells;
  for (int y = 0; y < image.height; y += step)
    for (int x = 0; x < image.width; x += step) cells.push_back({x, y});
  std::vector<uint32_t> first;
  for (int y = 0; y < image.height; y += step)
    for (int x = 0; x < image.width; x += step)
      if (image.state[image.index(x, y)] == kUnknown) first.push_back(uint32_t(image.index(x, y)));
  // Cells at the image's right and bottom edges end at the last column or row.
  for (int y = 0; y < image.height; y += step)
    if (image.state[image.index(image.width - 1, y)] == kUnknown)
      first.push_back(uint32_t(image.index(image.width - 1, y)));
  for (int x = 0; x < image.width; x += step)
    if (image.state[image.index(x, image.height - 1)] == kUnknown)
      first.push_back(uint32_t(image.index(x, image.height - 1)));
  std::sort(first.begin(), first.end());
  first.erase(std::unique(first.begin(), first.end()), first.end());
  ProgressCounter counter(progress, "texels", size_t(std::log2(double(step))) + 2);
  compute_texels(scene, points, grid, options, first, InsideTests::every_texel, image, sample_values, stats);
  stats.computed_per_step.push_back(first.size());
  for (int s = step; s >= 2; s /= 2) {
    std::vector<uint32_t> centres = centres_to_check(options, cells, s, image);
    compute_texels(scene, points, grid, options, centres, InsideTests::near_found_inside, image, sample_values, stats);
    std::vector<std::pair<int, int>> split = interpolate_cells(points, options, cells, s, image);
    // Before the last level computes its texels, the chart borders try their mesh neighbours.
    if (s == 2) fill_border_texels(scene, points, grid, options, image, stats);
    const size_t computed =
        compute_level_along_lines(scene, points, grid, options, split, s / 2, image, sample_values, stats);
    stats.computed_per_step.push_back(centres.size() + computed);
    cells = child_cells(split, s / 2, image);
    counter.add(1);
  }
  // What no cell could fill (cells of spacing 1 have no texel inside).
  fill_border_texels(scene, points, grid, options, image, stats);
  const std::vector<uint32_t> rest = texels_of_shard(grid, options, unknown_texels(image));
  compute_texels(scene, points, grid, options, rest, InsideTests::near_found_inside, image, sample_values, stats);
  stats.computed_per_step.back() += rest.size();
  counter.add(1);
  for (size_t t = 0; t < image.state.size(); ++t) {
    if (image.state[t] == kInterpolated || image.state[t] == kReadAlongLine) {
      for (size_t k = 0; k < grid.samples_per_texel; ++k) sample_values[image.first_sample[t] + k] = image.value[t];
      ++stats.texels_interpolated;
    }
    if (image.state[t] == kComputed) ++stats.texels_computed;
  }
  stats.texels = stats.texels_computed + stats.texels_interpolated;
  stats.inside.clear();
  for (size_t g = 0; g < grid.texels->size(); ++g)
    if (image.state[(*grid.texels)[g]] == kFoundInside) stats.inside.push_back(uint32_t(g));
  if (stats_out) *stats_out = std::move(stats);
  return sample_values;
}

}  // namespace aobox
