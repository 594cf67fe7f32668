#include "cache/smoothing.h"

#include <cmath>

#include "cache/records.h"
#include "core/parallel.h"
#include "core/sampling.h"

namespace aobox {

namespace {

// Neighbours facing within this many degrees are read, and a traced point
// reads only as far as its normal turns by kSmoothComputedTurnDegrees: on a
// subdivided surface every ring (1.7 M-vertex armadillo, R = 6: the computed
// points' RMSE 0.0124 -> 0.0102), on a scan less than one (its bumps would
// be smoothed away).
constexpr float kSmoothDegrees = 10.0f;
constexpr float kSmoothComputedTurnDegrees = 10.0f;
// A traced neighbour is read at most this many times its own reach away: an
// open point whose reach is large would otherwise take in a neighbour's wall
// shadow from far outside that neighbour's own reach
// (Stability.DensePatchBesideCoarseTriangle; measured in docs/cache.md).
constexpr float kSmoothNeighbourReach = 4.0f;

// How far each traced point reads and is read: where its normal has turned
// by kSmoothComputedTurnDegrees, and within share_reach of its harmonic
// distance. Unlimited for the shared points.
std::vector<float> smoothing_reach(const CacheContext& ctx, const Records& records, const NearFields& near,
                                   const Sharing& sharing, const PointSelection& needs_fallback) {
  const float computed_turn = kSmoothComputedTurnDegrees * kPi / 180.0f;
  std::vector<float> reach(ctx.n, INFINITY);
  parallel_for(ctx.n, 4096, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p) {
      if (sharing.shared[p] || needs_fallback[p]) continue;
      float rate = records.slot[p] != UINT32_MAX ? records.turn_rate[p] : normal_turn_rate(ctx, p);
      reach[p] = std::fmin(rate > 0 ? computed_turn / rate : INFINITY,
                           ctx.options.share_reach * near.harmonic_distance[p]);
    }
  });
  return reach;
}

}  // namespace

void smooth_results(const CacheContext& ctx, const Records& records, const NearFields& near,
                    const Sharing& sharing, MeshRings& rings, PointResults& results) {
  const SamplePoints& points = ctx.points;
  const std::vector<float>& value = results.value;
  const PointSelection& needs_fallback = results.needs_fallback;
  const float smooth_cos = std::cos(kSmoothDegrees * kPi / 180.0f);
  const std::vector<float> reach = smoothing_reach(ctx, records, near, sharing, needs_fallback);
  std::vector<float> gathered = value;
  parallel_for(ctx.n, 1024, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p) {
      if (needs_fallback[p] || (!sharing.shared[p] && records.slot[p] == UINT32_MAX)) continue;
      double sum = 0;
      uint32_t count = 0;
      for (uint32_t q : rings.around(p, ctx.options.smooth_rings)) {
        if (needs_fallback[q]) continue;
        if (dot(points.normal[q], points.normal[p]) < smooth_cos) continue;
        float limit = std::fmin(reach[p], kSmoothNeighbourReach * reach[q]);
        if (q != p && !(length(points.position[q] - points.position[p]) <= limit)) continue;
        if (std::fabs(value[q] - value[p]) > ctx.options.share_spread) continue;
        sum += value[q];
        ++count;
      }
      gathered[p] = float(sum / double(count));  // count >= 1: p itself
    }
  });
  results.value.swap(gathered);
}

}  // namespace aobox
