#include "reference/monte_carlo.h"

#include <algorithm>

#include "core/parallel.h"
#include "core/sampling.h"
#include "core/timer.h"
#include "points/spatial_order.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {
// Rays are generated and traced in chunks of this many: enough for four
// 16-wide packets, small enough to stay on the stack (no per-ray allocation).
constexpr uint32_t kChunk = 64;
}  // namespace

float monte_carlo_point(const RayQuery& scene, const SceneFrame& frame, const Vec3f& position, const Vec3f& normal,
                        uint64_t index, const MonteCarloOptions& options) {
  const uint32_t k = std::max<uint32_t>(options.rays, 1);
  uint64_t key = hash_combine(options.seed, index);
  HashStream rng(key);
  float shift_u = rng.next(), shift_v = rng.next();
  bool has_normal = normal != Vec3f();
  Vec3f t, b;
  if (has_normal) orthonormal_basis(normal, t, b);
  // A point with no normal is offset by nothing and traced over the sphere.
  Vec3f origin = has_normal ? offset_ray_origin(position, normal, frame.radius) : position;
  float t_near = has_normal ? 0.0f : ray_offset_distance(position, frame.radius);

  Ray rays[kChunk];
  uint8_t hit[kChunk];
  uint32_t open = 0;
  for (uint32_t begin = 0; begin < k; begin += kChunk) {
    uint32_t n = std::min(kChunk, k - begin);
    for (uint32_t i = 0; i < n; ++i) {
      float u, v;
      rotated_hammersley(begin + i, k, shift_u, shift_v, u, v);
      Vec3f d;
      if (has_normal) {
        Vec3f l = cosine_hemisphere(u, v);
        d = t * l.x + b * l.y + normal * l.z;
      } else {
        d = uniform_sphere(u, v);
      }
      rays[i].origin = origin;
      rays[i].direction = d;
      rays[i].t_near = t_near;
      rays[i].t_far = options.max_distance;
    }
    scene.occluded(rays, n, hit);
    for (uint32_t i = 0; i < n; ++i) open += hit[i] ? 0u : 1u;
  }
  return float(open) / float(k);
}

std::vector<float> bake_monte_carlo(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                    const MonteCarloOptions& options, const ProgressCallback& progress,
                                    MonteCarloStats* stats, const std::vector<uint32_t>* subset) {
  Stopwatch clock;
  size_t count = subset ? subset->size() : points.size();
  std::vector<float> result(count, 0.0f);
  ProgressCounter counter(progress, "bake", count);
  // Points are traced in spatial order (points/spatial_order.h), so that
  // consecutive points reuse the same BVH nodes in the caches; each point's
  // result depends only on its index, so the output is the same in any order.
  const std::vector<uint32_t> order = subset ? *subset : spatial_order(points.position);
  parallel_for(count, 64, [&](size_t begin, size_t end) {
    enable_fast_float_mode();
    for (size_t i = begin; i < end; ++i) {
      size_t p = order[i];
      size_t slot = subset ? i : p;
      result[slot] = monte_carlo_point(scene, frame, points.position[p], points.normal[p], p, options);
    }
    counter.add(end - begin);
  });
  if (stats) {
    stats->rays_traced = uint64_t(count) * std::max<uint32_t>(options.rays, 1);
    stats->points_without_normal = 0;
    for (size_t i = 0; i < count; ++i)
      if (points.normal[subset ? (*subset)[i] : i] == Vec3f()) ++stats->points_without_normal;
    stats->seconds = clock.seconds();
  }
  return result;
}

std::vector<float> bake_monte_carlo_subset_share(const RayQuery& scene, const SceneFrame& frame,
                                                 const SamplePoints& points, const MonteCarloOptions& options,
                                                 const std::vector<uint32_t>& subset, const WorkShare& share,
                                                 const ProgressCallback& progress, MonteCarloStats* stats,
                                                 std::vector<uint32_t>* owned) {
  const auto [begin, end] = share.range(subset.size());
  const std::vector<uint32_t> mine(subset.begin() + long(begin), subset.begin() + long(end));
  MonteCarloStats own;
  const std::vector<float> values = bake_monte_carlo(scene, frame, points, options, progress, &own, &mine);
  std::vector<float> result(subset.size(), 0.0f);
  std::copy(values.begin(), values.end(), result.begin() + long(begin));
  exchange_slices(share, result, begin, end);
  if (stats) {
    *stats = own;
    stats->rays_traced = sum_over_ranks(share, own.rays_traced);
    stats->points_without_normal = sum_over_ranks(share, own.points_without_normal);
  }
  if (owned) *owned = mine;
  return result;
}

std::vector<float> bake_monte_carlo_share(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                          const MonteCarloOptions& options, const WorkShare& share,
                                          const ProgressCallback& progress, MonteCarloStats* stats,
                                          std::vector<uint32_t>* owned) {
  if (share.count() == 1) return bake_monte_carlo(scene, frame, points, options, progress, stats);
  return bake_monte_carlo_in_order(scene, frame, points, options, spatial_order(points.position), share, progress,
                                   stats, owned);
}

std::vector<float> bake_monte_carlo_in_order(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                             const MonteCarloOptions& options, const std::vector<uint32_t>& order,
                                             const WorkShare& share, const ProgressCallback& progress,
                                             MonteCarloStats* stats, std::vector<uint32_t>* owned) {
  const std::vector<float> ordered =
      bake_monte_carlo_subset_share(scene, frame, points, options, order, share, progress, stats, owned);
  std::vector<float> result(order.size(), 0.0f);
  for (size_t i = 0; i < order.size(); ++i) result[order[i]] = ordered[i];
  return result;
}

}  // namespace aobox
