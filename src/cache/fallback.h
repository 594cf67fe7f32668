// The fallback (METHOD.md step 7): the points no usable corner serves, and
// those without a normal, traced by the Monte Carlo baker itself, seeded by
// the caller's index of the point, so that a fallback point reads exactly
// what `--method mc` gives it.
//
// The same stage bakes every point when the cache decides that sharing
// cannot pay (direct_threshold), at direct_rays instead of fallback_rays.
//
// Reads: the context, PointResults' needs_fallback.
// Writes: PointResults' values of those points. Returns the rays traced.
//
// Shared (ctx.share): MPI ranks split the list of fallback points and
// exchange the values; a farm shard traces those of its range of the points.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"

namespace aobox {

struct FallbackCounts {
  uint64_t points_fallback = 0;        // no usable corner
  uint64_t points_without_normal = 0;  // baked over the sphere
  uint64_t rays = 0;
};

FallbackCounts bake_fallback_points(const CacheContext& ctx, uint32_t rays, PointResults& results);

}  // namespace aobox
