#include "cache/texel_border.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "reference/monte_carlo.h"

namespace aobox {

namespace {

// A texel no cell could fill, at a chart's border, is read from the texels
// around it on the mesh (its sample's neighbours: the adjacent texels of its
// chart and those across UV seams) when at least kMinNeighbours of them are
// known from this pass's start, face within normal_degrees of it, lie within
// reach x footprint and agree within the spread: their mean. Per-triangle
// charts (the cellar) leave a third of the texels on chart borders otherwise.
constexpr int kMinNeighbours = 3;

// Which known neighbours a border texel reads.
enum class NeighbourSources { computed, known };

// The mean of t's computed (or, with `known`, computed and interpolated) mesh
// neighbours when at least kMinNeighbours of them face its way, lie within
// reach and agree within the spread, else < 0. A neighbour found inside
// geometry means a contact shadow beside it, as for a cell's corner
// (texel_gather.cpp, corners_agree): no estimate then (cellar RMSE 0.00737
// -> 0.00727, house 0.00959 -> 0.00948, at the same rays).
float neighbour_mean(const SamplePoints& points, const TexelGatherOptions& options, const TexelImage& image, size_t t,
                     float cos_normal, NeighbourSources sources) {
  const uint32_t p = image.first_sample[t];
  float lo = INFINITY, hi = -INFINITY;
  double sum = 0;
  int count = 0;
  for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1]; ++i) {
    const uint32_t q = points.neighbors[i], u = image.texel_of_sample[q];
    if (image.state[u] == kFoundInside) return -1.0f;
    const bool usable = image.state[u] == kComputed || (sources == NeighbourSources::known && known(image.state[u]));
    if (u == t || !usable) continue;
    if (dot(points.normal[q], points.normal[p]) < cos_normal ||
        length(points.position[q] - points.position[p]) > options.reach * 1.5f * points.spacing[p])
      return -1.0f;
    lo = std::fmin(lo, image.value[u]);
    hi = std::fmax(hi, image.value[u]);
    sum += image.value[u];
    ++count;
  }
  return count >= kMinNeighbours && hi - lo <= options.spread ? float(sum / double(count)) : -1.0f;
}

// neighbour_mean of each of the unknown texels listed (< 0 where it has
// none), in parallel: it reads known texels only.
std::vector<float> neighbour_means(const SamplePoints& points, const TexelGatherOptions& options,
                                   const TexelImage& image, const std::vector<uint32_t>& unknown,
                                   NeighbourSources sources) {
  const float cos_normal = cos_normal_limit(options);
  std::vector<float> mean(unknown.size(), -1.0f);
  parallel_for(unknown.size(), 1024, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) mean[i] = neighbour_mean(points, options, image, unknown[i], cos_normal, sources);
  });
  return mean;
}

// Fills the listed unknown texels that their computed neighbours can read;
// returns those left unknown, in order.
std::vector<uint32_t> fill_from_neighbours(const SamplePoints& points, const TexelGatherOptions& options,
                                           const std::vector<uint32_t>& unknown, TexelImage& image) {
  const std::vector<float> mean = neighbour_means(points, options, image, unknown, NeighbourSources::computed);
  std::vector<uint32_t> left;
  for (size_t i = 0; i < unknown.size(); ++i) {
    if (!(mean[i] >= 0)) {
      left.push_back(unknown[i]);
      continue;
    }
    image.value[unknown[i]] = mean[i];
    image.state[unknown[i]] = kInterpolated;
  }
  return left;
}

// Estimates every listed unknown texel it can from its computed and
// interpolated mesh neighbours alike (they must agree), and keeps those a
// probe confirms (keep_probed_estimates).
void fill_with_probes(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                      const TexelGatherOptions& options, const std::vector<uint32_t>& unknown, TexelImage& image,
                      TexelGatherStats& stats) {
  const std::vector<float> estimate = neighbour_means(points, options, image, unknown, NeighbourSources::known);
  stats.texels_probed +=
      keep_probed_estimates(scene, points, grid, options, unknown, estimate, kInterpolated, image, stats);
}

}  // namespace

size_t keep_probed_estimates(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                             const TexelGatherOptions& options, const std::vector<uint32_t>& texels,
                             const std::vector<float>& estimate, TexelState confirmed, TexelImage& image,
                             TexelGatherStats& stats) {
  // The probe's rays are spread over the texel's samples: with
  // supersampling a texel at the edge of geometry can read 1.0 at one sample
  // and 0 at the others. The cellar at 512^2 with --supersample 2 had a
  // texel probed at its middle sample alone read 1.0 where Monte Carlo reads
  // 0.45 (docs/lightmaps.md).
  const size_t K = grid.samples_per_texel;
  const uint32_t rays_per_sample = std::max<uint32_t>(1, kProbeRays / uint32_t(K));
  std::vector<uint32_t> candidates, probe_samples;
  std::vector<float> candidate_estimate;
  for (size_t i = 0; i < texels.size(); ++i)
    if (estimate[i] >= 0) {
      candidates.push_back(texels[i]);
      candidate_estimate.push_back(estimate[i]);
      for (size_t k = 0; k < K; ++k) probe_samples.push_back(image.first_sample[texels[i]] + uint32_t(k));
    }
  if (candidates.empty()) return 0;
  MonteCarloOptions mc;
  mc.rays = rays_per_sample;
  mc.seed = options.seed ^ 0x9e3779b97f4a7c15ull;  // directions apart from the texel's own computation
  mc.max_distance = options.max_distance;
  // MPI ranks split the probes (a probe's value depends only on its
  // sample's index and the seed); a shard traces all of them, since every
  // texel's state depends on them.
  const WorkShare& share = options.share && options.share->exchanges() ? *options.share : whole_work();
  const std::vector<float> probe =
      bake_monte_carlo_subset_share(scene, scene.frame(), points, mc, probe_samples, share);
  stats.rays += uint64_t(probe_samples.size()) * rays_per_sample;
  for (size_t i = 0; i < candidates.size(); ++i) {
    double mean = 0;
    for (size_t k = 0; k < K; ++k) mean += probe[i * K + k];
    if (std::fabs(float(mean / double(K)) - candidate_estimate[i]) > kProbeTolerance) continue;
    image.value[candidates[i]] = candidate_estimate[i];
    image.state[candidates[i]] = confirmed;
  }
  return candidates.size();
}

void fill_border_texels(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                        const TexelGatherOptions& options, TexelImage& image, TexelGatherStats& stats) {
  const std::vector<uint32_t> unknown = unknown_texels(image);
  if (unknown.empty()) return;
  const std::vector<uint32_t> left = fill_from_neighbours(points, options, unknown, image);
  fill_with_probes(scene, points, grid, options, left, image, stats);
}

}  // namespace aobox
