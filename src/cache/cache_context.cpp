#include "cache/cache_context.h"

#include <algorithm>
#include <cmath>

#include "cache/cache_option_table.h"
#include "core/sampling.h"

namespace aobox {

OctreeOptions octree_options_of(const CacheOptions& options) {
  OctreeOptions o;
  o.box_size = options.box_size;
  o.refine_tolerance = options.refine_tolerance;
  o.refine_facing = options.refine_facing;
  return o;
}

double direct_limit_rays(const CacheOptions& clamped) {
  return clamped.direct_threshold > 0 ? double(clamped.direct_threshold) * double(clamped.direct_rays) : 0.0;
}

OctreeOptions octree_options_deciding(const ResolvedCacheOptions& options, int cell_count, size_t points) {
  OctreeOptions o = octree_options_of(options.clamped);
  const double threshold = direct_limit_rays(options.clamped);
  if (threshold <= 0) return o;
  // buffer_rays_of_corners(c) > threshold  <=>  c > limit
  const double limit = threshold * double(std::max<size_t>(points, 1)) /
                       (0.5 * double(cell_count) * double(std::max(options.cell_rays, 1)));
  if (limit < 1.8e19) o.stop_above_corners = uint64_t(limit);
  return o;
}

double buffer_rays_of_corners(uint64_t corners, int cell_count, int cell_rays, size_t points) {
  return double(corners) * 0.5 * double(cell_count) * double(cell_rays) / std::max<double>(1.0, double(points));
}

namespace {

float root_size_of(const AmbientOctree& octree) {
  return octree.leaves().empty() ? 1.0f : octree.leaf_size({0, 0, 0, 0});
}

uint32_t shallowest_leaf_of(const AmbientOctree& octree) {
  uint32_t shallowest = AmbientOctree::kMaxDepth;
  for (const auto& leaf : octree.leaves()) shallowest = std::min(shallowest, leaf.depth);
  return shallowest;
}

constexpr float kSqrt3 = 1.7320508f;

}  // namespace

ResolvedCacheOptions resolve_cache_options(const CacheOptions& options) {
  ResolvedCacheOptions r;
  const CacheOptions& o = r.clamped = clamp_cache_options(options);
  const bool sharing = o.near_share_rings > 0;
  r.seed = o.seed;
  r.rho = o.near_factor;
  r.max_distance = o.max_distance > 0 ? o.max_distance : INFINITY;
  r.bounded = std::isfinite(r.max_distance);
  r.sin_horizon = std::sin(o.horizon_degrees * kPi / 180.0f);
  r.cell_rays = o.buffer_cell_rays;
  r.fallback_rays = o.fallback_rays;
  r.share_rings = o.near_share_rings;
  r.record_rings = sharing ? o.near_record_rings : 0;
  r.record_levels = sharing ? o.near_record_levels : 1;
  r.share_min_records = o.near_share_min_records;
  r.share_spread = o.near_share_spread;
  r.share_cos = std::cos(o.near_share_degrees * kPi / 180.0f);
  r.share_turn = o.near_share_turn_degrees * kPi / 180.0f;
  r.share_reach = o.near_share_reach;
  r.smooth_rings = o.share_smooth_rings;
  return r;
}

CacheContext::CacheContext(const TracedScene& scene_, const SamplePoints& points_,
                           const std::vector<uint32_t>& caller_index_, const CacheOptions& options_,
                           const WorkShare& share_, OctreeBuild build)
    : scene(scene_),
      frame(scene_.frame()),
      points(points_),
      caller_index(caller_index_),
      n(points_.size()),
      share(share_),
      options(resolve_cache_options(options_)),
      cells(options.clamped.buffer_resolution),
      R(cells.resolution()),
      W(cells.words()),
      cell_count(cells.count()),
      span((R % 2 == 0 && R >= 4) ? 2 : 1),
      bvh(scene_.local_positions(), scene_.triangles()),
      octree(points_, &bvh,
             build == OctreeBuild::until_decided ? octree_options_deciding(options, cell_count, n)
                                                 : octree_options_of(options.clamped)),
      root_size(root_size_of(octree)),
      shallowest_leaf(shallowest_leaf_of(octree)),
      t_far(options.bounded ? options.max_distance + 2.0f * kSqrt3 * root_size / float(1u << shallowest_leaf)
                            : INFINITY) {
  float largest = 0;
  for (int c = 0; c < cell_count; ++c) largest = std::max(largest, length(cells.form_factor(c)));
  const float scale = 16383.0f / largest;
  form_x.resize(size_t(cell_count));
  form_y.resize(size_t(cell_count));
  form_z.resize(size_t(cell_count));
  for (int c = 0; c < cell_count; ++c) {
    form_x[size_t(c)] = cells.form_factor(c).x * scale;
    form_y[size_t(c)] = cells.form_factor(c).y * scale;
    form_z[size_t(c)] = cells.form_factor(c).z * scale;
  }
  open_fraction.resize(size_t(options.cell_rays) + 1);
  for (int k = 0; k <= options.cell_rays; ++k) open_fraction[size_t(k)] = float(k) / float(options.cell_rays);
}

}  // namespace aobox
