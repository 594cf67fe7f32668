// The ambient-box cache: the method of "Fast Approximate Ambient Occlusion"
// (G. Cadet, B. Lecussan, Supaero / HPC-SA, poster), adapted to meshes as
// described in docs/cache.md and ../shared/METHOD.md.
//
// Accessibility is split by distance. The far field is shared: small cube-map
// occlusion buffers at the corners of adaptive octree boxes ("ambient
// boxes"), whose rays start rho box sizes away from the corner so that they
// never see a point's own surroundings, computed lazily (only the cells some
// point's hemisphere needs, only at corners some point uses) and blended over
// the mesh neighbourhood with a partition of unity. The near field is each
// point's own: empty when the box visibility test finds nothing above the
// point's horizon within the near radius (the common case, free), otherwise
// short rays through the point's own direction cells.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "core/progress.h"
#include "distribute/work_share.h"
#include "points/sample_points.h"
#include "tracing/scene.h"

namespace aobox {

// Defaults are the "default" preset. Names, ranges (the cache clamps to
// them), the other presets and help texts: cache_option_table.h.
struct CacheOptions {
  float box_size = 16.0f;      // k: largest box edge in local point spacings
  int buffer_resolution = 10;  // R: cells per cube face edge (6 R^2 cells a buffer)
  // Rays per traced buffer cell, stratified in the cell: a buffer's value is
  // read by every point near its corner, so its sampling noise does not
  // average out between neighbours; it was most of the cache's error
  // (docs/cache.md). Cells hold the fraction of their rays that escape.
  int buffer_cell_rays = 2;
  float near_factor = 12.0f;       // rho: buffer rays start rho box sizes from their corner
  float refine_tolerance = 0.05f;  // "more than one surface": geometry above a point's plane by this x box size
  float refine_facing = 0.0f;      // ... on a surface turned against the point's (normals' dot below this)
  float horizon_degrees = 3.0f;    // near-field geometry lower than this elevation is ignored (<= sin^2 = 0.3% error)
  uint32_t fallback_rays = 256;    // Monte Carlo rays for points no corner serves
  // Shared near fields (docs/cache.md, measured on armadillo and its subdivisions):
  int near_record_rings = 2;   // records: local priority maxima within this many mesh rings
  int near_record_levels = 2;  // ... then among the points that cannot share, one ring apart, this many times in all
  int near_share_rings = 5;    // a point reads the records within this many rings (0 = no sharing)
  // ... when their accessibilities differ by at most this: 0.2 traced 3-10%
  // fewer rays than 0.1 on armadillo Loop x2 and x3 at every preset, at the
  // same RMSE within 2% (Cache.RecordsAgreeingWithinTheSpreadShareForFewerRays)
  float near_share_spread = 0.2f;
  int near_share_min_records = 2;    // ... and at least this many of them
  float near_share_degrees = 20.0f;  // ... face within this angle of the point's normal (a smooth surface)
  float near_share_turn_degrees =
      40.0f;                      // ... lie where a record's normal, turning at its rate, has turned at most this
  float near_share_reach = 0.5f;  // ... and within this x the record's harmonic mean distance to its occluders
  // Points that interpolated, and records within their reach, then take the
  // mean of the values within this many rings that face the same way and
  // agree with their own within near_share_spread: a second, wider gather
  // that spreads what is left of the buffers' noise (0 = off).
  int share_smooth_rings = 2;
  // Monte Carlo rays of what the cache traces directly: a lightmap's
  // computed texels, and every point of a vertex bake where sharing cannot
  // pay (below).
  uint32_t direct_rays = 128;
  // Lightmaps: the texel gather (texel_gather.h) computes every texel_step-th
  // texel with direct_rays rays and interpolates the cells whose corners
  // agree within texel_spread.
  int texel_step = 4;
  float texel_spread = 0.1f;
  // Vertex bakes: when the buffers' rays per point, predicted from the
  // octree's corners, exceed this x direct_rays, no buffer could pay for
  // itself and the points are baked by Monte Carlo at direct_rays, as
  // `--method mc --rays direct_rays` bakes them (0: never).
  float direct_threshold = 0.4f;
  uint64_t seed = 0;
  float max_distance = INFINITY;  // D in scene units
};

// Presets from fast to accurate (measured in docs/cache.md). Throws on an unknown name.
CacheOptions cache_preset(const std::string& quality);

struct CacheStats {
  std::vector<uint64_t> boxes_per_depth;  // leaves at each octree depth
  uint64_t boxes = 0;
  // 1 when the octree stopped before it was finished (the direct decision
  // settled): boxes and boxes_per_depth then count its leaves so far only.
  uint64_t octree_stopped = 0;
  uint64_t buffers = 0;         // buffers created (corners some point uses)
  uint64_t cells_traced = 0;    // buffer cells traced
  uint64_t cells_possible = 0;  // buffers x 6 R^2: what an eager cache would trace
  uint64_t rays_buffer = 0;     // = cells_traced x buffer_cell_rays
  uint64_t rays_near = 0;       // points' own short near-field rays
  uint64_t rays_segment = 0;    // point -> corner usability tests
  uint64_t rays_fallback = 0;   // Monte Carlo rays of fallback points
  uint64_t points = 0;
  uint64_t points_near_empty = 0;      // near field empty by the box test: no near rays
  uint64_t points_near_shared = 0;     // accessibility interpolated from neighbouring records
  uint64_t points_records = 0;         // records, computed in full and read by others (every level)
  uint64_t points_records_later = 0;   // ... of them chosen among points that could not share
  uint64_t points_computed_alone = 0;  // could not share: computed in full, read by no one
  uint64_t points_fallback = 0;        // no usable corner: traced directly
  uint64_t points_without_normal = 0;  // baked over the sphere by Monte Carlo
  // Lightmaps (the texel gather): texels computed and interpolated, and the computed texels' rays.
  // Vertex bakes baked directly by Monte Carlo (direct_threshold): the
  // buffer rays per point predicted (a lower bound where the decision came
  // before the octree was finished), and the rays traced.
  double predicted_buffer_rays = 0;
  uint64_t points_direct = 0, rays_direct = 0;
  // Texels the lazy inside test found inside geometry (their rays are in rays_texels).
  uint64_t texels_computed = 0, texels_interpolated = 0, rays_texels = 0, texels_inside = 0;
  uint64_t texels_probed = 0;    // border texels estimated from neighbours and checked by a 16-ray probe
  uint64_t texels_on_lines = 0;  // texels estimated along a line through them, checked so too
  uint64_t box_tests = 0;        // box visibility tests run (refinement + near field)
  uint64_t buffers_inside = 0;   // buffers rejected as inside a closed solid
  uint32_t max_depth = 0;
  // Wall time per phase: octree (with the BVH), records (choosing them and
  // what their readers need of them), gather (corners and new buffers), near
  // (near fields and corner tests), buffers, evaluate (the computed points),
  // sharing (the other points reading the records, probes included),
  // smoothing (the second gather) and fallback; for lightmaps, the texel gather.
  double seconds_octree = 0, seconds_records = 0, seconds_gather = 0, seconds_near = 0, seconds_buffers = 0,
         seconds_evaluate = 0, seconds_sharing = 0, seconds_smoothing = 0, seconds_fallback = 0, seconds_texels = 0;

  uint64_t rays_total() const {
    return rays_buffer + rays_near + rays_segment + rays_fallback + rays_texels + rays_direct;
  }
  // The phases' names and seconds, in run order (what -v and sweep print).
  std::vector<std::pair<const char*, double>> phase_seconds() const;
  std::map<std::string, double> as_map() const;
};

// Where the cache put its boxes and buffers (scene-local frame), for tests
// and for debug views of what it computed and what it interpolated.
struct CacheInspection {
  std::vector<Box3f> boxes;             // every leaf (ambient box)
  std::vector<Vec3f> buffer_positions;  // every buffer's corner
  std::vector<uint8_t> point_source;    // per point: 0 cache, 1 near field shared, 2 fallback, 3 no normal
};

// Bakes every point. Deterministic for a given seed at any thread count and
// any number of MPI ranks in `share` (distribute/work_share.h; the split
// stages: docs/scaling.md). A farm shard's values are those of its range of
// the points in spatial order (points/spatial_order.h); the rest are not.
std::vector<float> bake_cache(const TracedScene& scene, const SamplePoints& points, const CacheOptions& options,
                              const ProgressCallback& progress = {}, CacheStats* stats = nullptr,
                              CacheInspection* inspection = nullptr, const WorkShare& share = whole_work());

}  // namespace aobox
