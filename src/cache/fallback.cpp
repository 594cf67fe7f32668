#include "cache/fallback.h"

#include <algorithm>

#include "core/parallel.h"
#include "reference/monte_carlo.h"

namespace aobox {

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
  parallel_for(fallback.size(), 16, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    for (size_t i = b; i < e; ++i) {
      uint32_t p = fallback[i];
      results.value[p] = monte_carlo_point(ctx.scene, ctx.frame, ctx.points.position[p], ctx.points.normal[p],
                                           ctx.caller_index[p], mc);
    }
  });
  counts.rays = uint64_t(fallback.size()) * std::max<uint32_t>(mc.rays, 1);
  return counts;
}

}  // namespace aobox
