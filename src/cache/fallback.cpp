#include "cache/fallback.h"

#include <algorithm>

#include "core/parallel.h"
#include "reference/monte_carlo.h"

namespace aobox {

namespace {

// A farm shard traces the fallback of its own range of the points only: no
// later stage reads a fallback value.
std::vector<uint32_t> points_of_shard(const CacheContext& ctx, std::vector<uint32_t> listed) {
  // Plain names, not a structured binding: C++17 lambdas cannot capture those (clang refuses).
  const std::pair<size_t, size_t> range = ctx.share.range(ctx.n);
  const size_t begin = range.first, end = range.second;
  listed.erase(std::remove_if(listed.begin(), listed.end(), [&](uint32_t p) { return p < begin || p >= end; }),
               listed.end());
  return listed;
}

}  // namespace

FallbackCounts bake_fallback_points(const CacheContext& ctx, uint32_t rays, PointResults& results) {
  FallbackCounts counts;
  std::vector<uint32_t> fallback;
  for (size_t p = 0; p < ctx.n; ++p)
    if (results.needs_fallback[p]) {
      fallback.push_back(uint32_t(p));
      if (ctx.points.normal[p] == Vec3f())
        ++counts.points_without_normal;
      else
        ++counts.points_fallback;
    }
  if (fallback.empty()) return counts;
  MonteCarloOptions mc;
  mc.rays = rays;
  mc.seed = ctx.options.seed;
  mc.max_distance = ctx.options.max_distance;
  if (ctx.share.is_shard()) fallback = points_of_shard(ctx, std::move(fallback));
  const std::pair<size_t, size_t> range =
      ctx.share.exchanges() ? ctx.share.range(fallback.size()) : std::make_pair(size_t(0), fallback.size());
  const size_t begin = range.first, end = range.second;
  std::vector<float> values(fallback.size(), 0.0f);
  parallel_for(end - begin, 16, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    for (size_t i = begin + b; i < begin + e; ++i) {
      uint32_t p = fallback[i];
      values[i] = monte_carlo_point(ctx.scene, ctx.frame, ctx.points.position[p], ctx.points.normal[p],
                                    ctx.caller_index[p], mc);
    }
  });
  exchange_slices(ctx.share, values, begin, end);
  for (size_t i = 0; i < fallback.size(); ++i) results.value[fallback[i]] = values[i];
  counts.rays = uint64_t(fallback.size()) * std::max<uint32_t>(mc.rays, 1);
  return counts;
}

}  // namespace aobox
