// The brute-force Monte Carlo baker: the ground truth of every accuracy claim
// and the speed baseline of every speed claim.
//
// Accessibility A(p, n) = 1/pi * integral over the hemisphere of V(p, w) (n.w) dw
// is estimated with K cosine-distributed directions per point (importance
// sampling the cosine, so each ray's weight is 1/K). Directions come from a
// K-point Hammersley set with a per-point Cranley-Patterson rotation seeded by
// (point index, seed): stratified, unbiased, and independent of threads.
#pragma once

#include <cstdint>
#include <vector>

#include "core/progress.h"
#include "distribute/work_share.h"
#include "points/sample_points.h"
#include "tracing/ray_query.h"
#include "tracing/scene.h"

namespace aobox {

struct MonteCarloOptions {
  uint32_t rays = 256;            // K per point; error ~ sqrt(A(1-A)/K) or better
  uint64_t seed = 0;              // with the point index, fixes every direction
  float max_distance = INFINITY;  // D in scene units; +inf = unbounded
};

struct MonteCarloStats {
  uint64_t rays_traced = 0;
  uint64_t points_without_normal = 0;  // traced over the whole sphere instead
  double seconds = 0.0;
};

// Accessibility of point `index` (exposed for the cache's fallback).
float monte_carlo_point(const RayQuery& scene, const SceneFrame& frame, const Vec3f& position, const Vec3f& normal,
                        uint64_t index, const MonteCarloOptions& options);

// Bakes every point of `points` (or only those listed in `subset`, when given:
// result[i] then belongs to subset[i]).
std::vector<float> bake_monte_carlo(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                    const MonteCarloOptions& options, const ProgressCallback& progress = {},
                                    MonteCarloStats* stats = nullptr, const std::vector<uint32_t>* subset = nullptr);

// Monte Carlo over this process's share of the points
// (distribute/work_share.h): a contiguous range of them in spatial order
// (every point's value depends only on its index and the seed). MPI ranks
// then exchange their values, so all hold every value; a farm shard holds
// only its own (the others 0), listed in `owned` when given. The stats' ray
// and point counts are summed over the ranks.
std::vector<float> bake_monte_carlo_share(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                          const MonteCarloOptions& options, const WorkShare& share,
                                          const ProgressCallback& progress, MonteCarloStats* stats,
                                          std::vector<uint32_t>* owned = nullptr);

// As bake_monte_carlo_share, with the points taken in `order` (a spatial
// order of every point, given by a caller that has one already) instead of
// sorted here: the values are the same, in point order; the share is a
// contiguous range of `order`.
std::vector<float> bake_monte_carlo_in_order(const RayQuery& scene, const SceneFrame& frame, const SamplePoints& points,
                                             const MonteCarloOptions& options, const std::vector<uint32_t>& order,
                                             const WorkShare& share, const ProgressCallback& progress,
                                             MonteCarloStats* stats, std::vector<uint32_t>* owned = nullptr);

// The same over the listed points only, in their order (value i is that of
// points[subset[i]]): this process bakes its contiguous range of the list,
// MPI ranks exchange, a shard holds its range (the others 0) and lists it
// in `owned`.
std::vector<float> bake_monte_carlo_subset_share(const RayQuery& scene, const SceneFrame& frame,
                                                 const SamplePoints& points, const MonteCarloOptions& options,
                                                 const std::vector<uint32_t>& subset, const WorkShare& share,
                                                 const ProgressCallback& progress = {},
                                                 MonteCarloStats* stats = nullptr,
                                                 std::vector<uint32_t>* owned = nullptr);

}  // namespace aobox
