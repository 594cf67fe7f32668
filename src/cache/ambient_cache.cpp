#include "cache/ambient_cache.h"

#include <algorithm>
#include <cmath>

#include "cache/buffers.h"
#include "cache/cache_context.h"
#include "cache/cache_option_table.h"
#include "cache/cache_stages.h"
#include "cache/corner_visibility.h"
#include "cache/evaluate.h"
#include "cache/fallback.h"
#include "cache/gather.h"
#include "cache/mesh_rings.h"
#include "cache/near_field.h"
#include "cache/records.h"
#include "cache/sharing.h"
#include "cache/smoothing.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "points/spatial_order.h"
#include "reference/monte_carlo.h"

namespace aobox {

CacheOptions cache_preset(const std::string& quality) {
  const bool fast = quality == "fast", accurate = quality == "accurate";
  if (!fast && !accurate && quality != "default" && !quality.empty())
    throw Error(ErrorCode::usage, "--quality must be fast, default or accurate, got '" + quality + "'");
  CacheOptions o;
  for (const CacheOptionSpec& spec : cache_option_table()) {
    double value = fast ? spec.fast : accurate ? spec.accurate : NAN;
    if (!std::isnan(value)) spec.set(o, value);
  }
  return o;
}

std::vector<std::pair<const char*, double>> CacheStats::phase_seconds() const {
  return {{"octree", seconds_octree},   {"records", seconds_records},     {"gather", seconds_gather},
          {"near", seconds_near},       {"buffers", seconds_buffers},     {"evaluate", seconds_evaluate},
          {"sharing", seconds_sharing}, {"smoothing", seconds_smoothing}, {"fallback", seconds_fallback},
          {"texels", seconds_texels}};
}

std::map<std::string, double> CacheStats::as_map() const {
  std::map<std::string, double> m = {
      {"boxes", double(boxes)},
      {"octree_stopped", double(octree_stopped)},
      {"max_depth", double(max_depth)},
      {"buffers", double(buffers)},
      {"buffers_inside_solid", double(buffers_inside)},
      {"cells_traced", double(cells_traced)},
      {"cells_possible", double(cells_possible)},
      {"rays_buffer", double(rays_buffer)},
      {"rays_near", double(rays_near)},
      {"rays_segment", double(rays_segment)},
      {"rays_fallback", double(rays_fallback)},
      {"box_tests", double(box_tests)},
      {"points", double(points)},
      {"points_near_empty", double(points_near_empty)},
      {"points_near_shared", double(points_near_shared)},
      {"points_records", double(points_records)},
      {"points_records_later", double(points_records_later)},
      {"points_computed_alone", double(points_computed_alone)},
      {"points_fallback", double(points_fallback)},
      {"points_without_normal", double(points_without_normal)},
      {"texels_computed", double(texels_computed)},
      {"texels_interpolated", double(texels_interpolated)},
      {"texels_probed", double(texels_probed)},
      {"texels_on_lines", double(texels_on_lines)},
      {"rays_texels", double(rays_texels)},
      {"texels_inside", double(texels_inside)},
      {"predicted_buffer_rays", predicted_buffer_rays},
      {"points_direct", double(points_direct)},
      {"rays_direct", double(rays_direct)},
  };
  for (const auto& [phase, seconds] : phase_seconds()) m[std::string("seconds_") + phase] = seconds;
  for (size_t d = 0; d < boxes_per_depth.size(); ++d)
    if (boxes_per_depth[d]) m["boxes_depth_" + std::to_string(d)] = double(boxes_per_depth[d]);
  return m;
}

namespace {

// The bake's mutable state, one member per stage's output (cache_stages.h);
// the orchestrator passes each stage the members it reads and writes.
struct CacheState {
  CornerUses uses;
  BufferStore store;
  NearFields near;
  Records records;
  Sharing sharing;
  PointResults results;
  CacheCounters counters;
};

void init_state(const CacheContext& ctx, CacheState& s) {
  const size_t n = ctx.n;
  s.uses.offsets.assign(n + 1, 0);
  s.near = make_near_fields(ctx);
  s.records.slot.assign(n, UINT32_MAX);
  s.records.open.assign(n, 1.0f);
  s.records.radius.assign(n, 0.0f);
  s.records.turn_rate.assign(n, 0.0f);
  s.records.reach.assign(n, 0.0f);
  s.sharing = make_sharing(ctx);
  s.results.value.assign(n, 0.0f);
  s.results.needs_fallback.assign(n, 0);
  for (size_t p = 0; p < n; ++p) s.results.needs_fallback[p] = !ctx.has_box(p);
}

void add_octree_stats(const AmbientOctree& octree, CacheStats& stats) {
  stats.boxes = octree.leaves().size();
  stats.octree_stopped = octree.stopped_early() ? 1 : 0;
  for (const auto& leaf : octree.leaves()) {
    if (stats.boxes_per_depth.size() <= leaf.depth) stats.boxes_per_depth.resize(leaf.depth + 1, 0);
    ++stats.boxes_per_depth[leaf.depth];
    stats.max_depth = std::max(stats.max_depth, leaf.depth);
  }
  stats.box_tests += octree.box_tests();
}

// Computes the selected points in full: gathers their corners (adding
// buffers for corners no earlier pass used), traces their near fields and
// drops the corners hidden from them, traces the buffer cells they need that
// no earlier pass traced, and evaluates them.
void compute_points(const CacheContext& ctx, const PointSelection& selected, CacheState& s, CacheStats& stats,
                    const ProgressCallback& progress) {
  Stopwatch clock;
  gather_corners(ctx, selected, s.uses, s.store);
  grow_buffer_storage(ctx, s.store);
  stats.seconds_gather += clock.seconds();
  clock.restart();
  trace_near_fields(ctx, selected, s.uses, s.store, s.near, s.counters, progress);
  drop_hidden_corners(ctx, selected, s.near, s.store, s.uses, s.counters);
  stats.seconds_near += clock.seconds();
  clock.restart();
  trace_buffers(ctx, selected, s.uses, s.near, s.store, s.counters, progress);
  stats.seconds_buffers += clock.seconds();
  clock.restart();
  evaluate_points(ctx, selected, s.uses, s.near, s.store, s.records, s.results, progress);
  stats.seconds_evaluate += clock.seconds();
}

// The points that may still share: neither records, nor shared, nor left to the fallback.
PointSelection points_trying(const CacheContext& ctx, const CacheState& s) {
  PointSelection trying(ctx.n, 0);
  for (size_t p = 0; p < ctx.n; ++p)
    trying[p] = !s.records.is_record[p] && !s.sharing.shared[p] && !s.results.needs_fallback[p];
  return trying;
}

// Records come in levels. The first is spread over record_rings rings; the
// points that cannot interpolate it (at creases, rims, where the records
// around them face away) choose the next level among themselves, one ring
// apart, and try again with every record so far.
void compute_records_and_share(const CacheContext& ctx, CacheState& s, MeshRings& rings, CacheStats& stats,
                               const ProgressCallback& progress) {
  PointSelection level_records = s.records.is_record;
  for (int level = 0; level < ctx.options.record_levels; ++level) {
    add_record_slots(ctx, level_records, s.results.needs_fallback, s.records);
    compute_points(ctx, level_records, s, stats, progress);
    Stopwatch clock;
    finish_records(ctx, level_records, s.near, s.records);  // the second gather reads them even without sharing
    stats.seconds_records += clock.seconds();
    clock.restart();
    PointSelection trying(ctx.n, 0);
    if (ctx.options.share_rings > 0) {
      trying = points_trying(ctx, s);
      share_trying_points(ctx, trying, s.records, s.results.needs_fallback, rings, s.sharing, s.counters);
    }
    stats.seconds_sharing += clock.seconds();
    if (ctx.options.share_rings <= 0 || level + 1 == ctx.options.record_levels) break;
    clock.restart();
    uint64_t chosen = choose_next_records(ctx, trying, s.sharing.shared, level_records);
    if (chosen > 0)
      for (size_t p = 0; p < ctx.n; ++p) s.records.is_record[p] |= level_records[p];
    stats.points_records_later += chosen;
    stats.seconds_records += clock.seconds();
    if (chosen == 0) break;
  }
}

void add_counters(const CacheContext& ctx, const CacheState& s, CacheStats& stats) {
  stats.buffers = s.store.size();
  stats.cells_possible = uint64_t(s.store.size()) * uint64_t(ctx.cell_count);
  stats.cells_traced = s.counters.cells_traced;
  stats.rays_buffer = s.counters.rays_buffer;
  stats.buffers_inside = s.counters.buffers_inside;
  stats.rays_near = s.counters.rays_near;
  stats.rays_segment = s.counters.rays_segment;
  stats.points_near_empty = s.counters.near_empty;
  stats.box_tests += s.counters.box_tests;
}

void fill_inspection(const CacheContext& ctx, const CacheState& s, CacheInspection& inspection) {
  inspection.boxes.clear();
  for (const auto& leaf : ctx.octree.leaves()) inspection.boxes.push_back(ctx.octree.leaf_box(leaf));
  inspection.buffer_positions.clear();
  for (const Buffer& b : s.store.buffers) inspection.buffer_positions.push_back(b.position);
  inspection.point_source.assign(ctx.n, 0);
  for (size_t p = 0; p < ctx.n; ++p)
    inspection.point_source[p] = ctx.points.normal[p] == Vec3f() ? 3
                                 : s.results.needs_fallback[p]   ? 2
                                 : s.sharing.shared[p]           ? 1
                                                                 : 0;
}

// The buffer rays per point the cache would trace: every octree corner a
// buffer, half its cells (a hemisphere) traced with cell_rays rays. It
// overstates what the lazy buffers trace (bunny 254 predicted / 191 traced,
// armadillo's scan 226 / 127) but orders the meshes as their speed-ups do
// (docs/cache.md; Cache.WhereSharingCannotPayThePointsAreBakedByMonteCarlo).
double predict_buffer_rays(const AmbientOctree& octree, int cell_count, int cell_rays, size_t points) {
  return buffer_rays_of_corners(octree.distinct_corners(), cell_count, cell_rays, points);
}

bool sharing_cannot_pay(const CacheOptions& clamped, double predicted_buffer_rays) {
  const double limit = direct_limit_rays(clamped);
  return limit > 0 && predicted_buffer_rays > limit;
}

// What the cache view shows of a direct bake: the boxes the decision saw,
// every point Monte Carlo's (2) or without a normal (3).
void fill_direct_inspection(const AmbientOctree& octree, const SamplePoints& points, CacheInspection& inspection) {
  inspection.boxes.clear();
  for (const auto& leaf : octree.leaves()) inspection.boxes.push_back(octree.leaf_box(leaf));
  inspection.buffer_positions.clear();
  inspection.point_source.assign(points.size(), 2);
  for (size_t p = 0; p < points.size(); ++p)
    if (points.normal[p] == Vec3f()) inspection.point_source[p] = 3;
}

// Every point by the fallback stage at direct_rays: what `--method mc --rays
// direct_rays` gives it. Nothing else is built.
std::vector<float> bake_directly(const CacheContext& ctx, uint32_t rays, CacheStats& stats,
                                 CacheInspection* inspection) {
  CacheState s;
  s.results.value.assign(ctx.n, 0.0f);
  s.results.needs_fallback.assign(ctx.n, 1);
  s.sharing.shared.assign(ctx.n, 0);
  FallbackCounts direct = bake_fallback_points(ctx, rays, s.results);
  stats.points_direct = ctx.n;
  stats.points_without_normal = direct.points_without_normal;
  stats.rays_direct = direct.rays;
  if (inspection) fill_inspection(ctx, s, *inspection);
  return std::move(s.results.value);
}

// The cache over points numbered in spatial order (bake_cache below), in
// run order: boxes, records, then per level of records their gather, near
// fields, buffers and evaluation and the other points' sharing; the points
// that could not share computed alone; the second gather; the fallback.
// caller_index[p]: the caller's index of point p.
std::vector<float> bake_cache_in_order(const TracedScene& scene, const SamplePoints& points,
                                       const std::vector<uint32_t>& caller_index, const CacheOptions& options,
                                       const ProgressCallback& progress, CacheStats* stats_out,
                                       CacheInspection* inspection, const WorkShare& share) {
  CacheStats stats;
  stats.points = points.size();
  Stopwatch clock;
  const CacheContext ctx(scene, points, caller_index, options, share, OctreeBuild::until_decided);
  add_octree_stats(ctx.octree, stats);
  stats.predicted_buffer_rays = predict_buffer_rays(ctx.octree, ctx.cell_count, ctx.options.cell_rays, ctx.n);
  stats.seconds_octree = clock.seconds();
  const CacheOptions& o = ctx.options.clamped;
  // A stopped octree is unfinished: only the direct bake may follow it
  // (its stop and this test agree but for the rounding of a division).
  if (ctx.octree.stopped_early() || sharing_cannot_pay(o, stats.predicted_buffer_rays)) {
    clock.restart();
    std::vector<float> values = bake_directly(ctx, o.direct_rays, stats, inspection);
    stats.seconds_fallback = clock.seconds();
    if (stats_out) *stats_out = stats;
    return values;
  }

  clock.restart();
  CacheState s;
  init_state(ctx, s);
  s.records.is_record = choose_first_records(ctx);
  stats.seconds_records = clock.seconds();
  MeshRings rings(points);
  compute_records_and_share(ctx, s, rings, stats, progress);
  for (uint8_t shared : s.sharing.shared) stats.points_near_shared += shared;

  // Points that could not share are computed on their own.
  PointSelection alone = points_trying(ctx, s);
  for (size_t p = 0; p < ctx.n; ++p) {
    stats.points_records += s.records.is_record[p];
    stats.points_computed_alone += alone[p];
  }
  compute_points(ctx, alone, s, stats, progress);
  for (size_t p = 0; p < ctx.n; ++p)
    if (s.sharing.shared[p]) s.results.value[p] = s.sharing.value[p];
  clock.restart();
  if (ctx.options.smooth_rings > 0) smooth_results(ctx, s.records, s.near, s.sharing, rings, s.results);
  stats.seconds_smoothing = clock.seconds();
  add_counters(ctx, s, stats);

  clock.restart();
  FallbackCounts fallback = bake_fallback_points(ctx, ctx.options.fallback_rays, s.results);
  stats.points_fallback = fallback.points_fallback;
  stats.points_without_normal = fallback.points_without_normal;
  stats.rays_fallback = fallback.rays;
  stats.seconds_fallback = clock.seconds();
  for (float& a : s.results.value) a = std::clamp(a, 0.0f, 1.0f);
  if (stats_out) *stats_out = stats;
  if (inspection) fill_inspection(ctx, s, *inspection);
  return std::move(s.results.value);
}

// Every point in the first look's Morton order, a spatial order, so that
// the direct bake need not sort the points again; the points without a
// normal, which no octree holds, last.
std::vector<uint32_t> every_point_in_order(const AmbientOctree& first_look, const SamplePoints& points) {
  std::vector<uint32_t> order = first_look.point_order();
  for (size_t p = 0; p < points.size(); ++p)
    if (points.normal[p] == Vec3f()) order.push_back(uint32_t(p));
  return order;
}

// The decision of direct_threshold, taken before anything is built where
// an octree of the size rule and the points' own second-surface test (no
// BVH, no box test, no reordering of the points;
// OctreeOptions::points_stand_in) already settles it. The full octree
// refines where that one does and more (the box test sees the triangles,
// not a sample of the points), and a refined box nearly always has more
// corners than it lost (each child brings corners on the box's edges, faces
// and inside), so its corners are taken as a lower bound of the full
// octree's. Not a strict one: a corner of a box may lie in none of its
// children (those without points are never made), and a smaller neighbour
// may share the new ones. A wrong call costs speed only: the bake is then
// Monte Carlo's at direct_rays, as `--method mc` gives it (every coarse
// benchmark mesh decides here: bunny, bunny00, armadillo's scan, the human
// and the CAD engine; before the stand-in, bunny, the scan and the engine
// needed the BVH and the octree's first levels, 4-7% of the scan's bake).
// Returns false, having changed nothing, otherwise.
bool bake_directly_before_building(const TracedScene& scene, const SamplePoints& points, const CacheOptions& options,
                                   const WorkShare& share, const ProgressCallback& progress, std::vector<float>& values,
                                   CacheStats& stats, CacheInspection* inspection) {
  Stopwatch clock;
  const ResolvedCacheOptions resolved = resolve_cache_options(options);  // what CacheContext would hold
  const CacheOptions& clamped = resolved.clamped;
  if (direct_limit_rays(clamped) <= 0) return false;
  const int cell_count = CubeCells(clamped.buffer_resolution).count();
  OctreeOptions deciding = octree_options_deciding(resolved, cell_count, points.size());
  deciding.points_stand_in = true;
  deciding.keep_point_order = true;
  const AmbientOctree first_look(points, nullptr, deciding);
  const double lower_bound = predict_buffer_rays(first_look, cell_count, resolved.cell_rays, points.size());
  if (!sharing_cannot_pay(clamped, lower_bound)) return false;
  stats.points = points.size();
  add_octree_stats(first_look, stats);
  stats.predicted_buffer_rays = lower_bound;
  stats.seconds_octree = clock.seconds();
  MonteCarloOptions mc;
  mc.rays = clamped.direct_rays;
  mc.seed = resolved.seed;
  mc.max_distance = resolved.max_distance;
  MonteCarloStats mc_stats;
  // A farm shard reports its range of spatial_order as its own
  // (bake_job.cpp, own_cache_share), so it bakes in that order; the values
  // are the same either way.
  values = share.is_shard()
               ? bake_monte_carlo_share(scene, scene.frame(), points, mc, share, progress, &mc_stats)
               : bake_monte_carlo_in_order(scene, scene.frame(), points, mc, every_point_in_order(first_look, points),
                                           share, progress, &mc_stats);
  stats.points_direct = points.size();
  stats.points_without_normal = mc_stats.points_without_normal;
  stats.rays_direct = mc_stats.rays_traced;
  stats.seconds_fallback = mc_stats.seconds;
  if (inspection) fill_direct_inspection(first_look, points, *inspection);
  return true;
}

}  // namespace

std::vector<float> bake_cache(const TracedScene& scene, const SamplePoints& points, const CacheOptions& options,
                              const ProgressCallback& progress, CacheStats* stats, CacheInspection* inspection,
                              const WorkShare& share) {
  // Every phase walks the points in index order and reaches their mesh
  // neighbours; numbered in spatial order, consecutive points share BVH
  // nodes, boxes and buffers in the caches (points/spatial_order.h). The
  // points are renumbered here and the results put back in the caller's order.
  CacheStats early;
  std::vector<float> direct;
  if (bake_directly_before_building(scene, points, options, share, progress, direct, early, inspection)) {
    if (stats) *stats = early;
    return direct;
  }
  const size_t n = points.size();
  const std::vector<uint32_t> order = spatial_order(points.position);
  std::vector<uint32_t> rank(n);
  SamplePoints sorted;
  sorted.position.resize(n);
  sorted.normal.resize(n);
  sorted.spacing.resize(n);
  sorted.neighbor_offsets.assign(n + 1, 0);
  sorted.neighbors.resize(points.neighbors.size());
  // The copies in parallel (random reads of 1.7 M points); the offsets' prefix sum serially.
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint32_t p = order[i];
      rank[p] = uint32_t(i);
      sorted.position[i] = points.position[p];
      sorted.normal[i] = points.normal[p];
      sorted.spacing[i] = points.spacing[p];
      sorted.neighbor_offsets[i + 1] = points.neighbor_offsets[p + 1] - points.neighbor_offsets[p];
    }
  });
  for (size_t i = 0; i < n; ++i) sorted.neighbor_offsets[i + 1] += sorted.neighbor_offsets[i];
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint32_t p = order[i], out = sorted.neighbor_offsets[i];
      for (uint32_t k = points.neighbor_offsets[p]; k < points.neighbor_offsets[p + 1]; ++k)
        sorted.neighbors[out++] = rank[points.neighbors[k]];
    }
  });
  std::vector<float> values = bake_cache_in_order(scene, sorted, order, options, progress, stats, inspection, share);
  std::vector<float> result(n);
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) result[order[i]] = values[i];
  });
  if (inspection && inspection->point_source.size() == n) {
    std::vector<uint8_t> source(n);
    for (size_t i = 0; i < n; ++i) source[order[i]] = inspection->point_source[i];
    inspection->point_source.swap(source);
  }
  return result;
}

}  // namespace aobox
