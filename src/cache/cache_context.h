// What every stage of the cache reads and none writes: the scene, the points,
// the options resolved once (every clamp and derived value), the direction
// cells, the triangle BVH, the octree of ambient boxes and the tables built
// from the cells. Built once per bake, before the first stage
// (ambient_cache.cpp).
#pragma once

#include <cstdint>
#include <vector>

#include "cache/ambient_cache.h"
#include "cache/ambient_octree.h"
#include "cache/cube_cells.h"
#include "cache/triangle_bvh.h"
#include "points/sample_points.h"
#include "tracing/scene.h"

namespace aobox {

// The cache's options with every clamp applied and every derived value
// computed, in the units the stages use.
struct ResolvedCacheOptions {
  CacheOptions clamped;  // every option within its range (cache_option_table.h)
  uint64_t seed = 0;
  float rho = 12.0f;              // buffer rays start rho box sizes from their corner (>= 0)
  float max_distance = INFINITY;  // D in scene units; INFINITY = unbounded
  bool bounded = false;           // D is finite
  float sin_horizon = 0.0f;       // near-field geometry below this elevation (a sine) is ignored
  int cell_rays = 2;              // rays per traced buffer cell
  uint32_t fallback_rays = 256;   // Monte Carlo rays of a point no corner serves
  int record_rings = 2;           // first-level records: priority maxima within this many rings (0: no sharing)
  int record_levels = 1;          // levels of records (1 without sharing)
  int share_rings = 5;            // a point reads the records within this many rings (0: no sharing)
  int share_min_records = 2;      // ... at least this many (>= 1)
  float share_spread = 0.1f;      // ... agreeing within this
  float share_cos = 0.94f;        // ... facing within this cosine of the point's normal
  float share_turn = 0.7f;        // ... where a record's normal has turned at most this (radians)
  float share_reach = 0.5f;       // ... within this x the record's harmonic mean distance (>= 0)
  int smooth_rings = 2;           // the second gather's rings (0: off)
};

// Clamps every option to the table's range and derives what the stages use.
ResolvedCacheOptions resolve_cache_options(const CacheOptions& options);

// The octree's share of the options.
OctreeOptions octree_options_of(const CacheOptions& options);
// The same, with the build stopped as soon as its boxes' corners predict
// more buffer rays than direct_threshold allows for `points` points with
// `cell_count` cells a buffer (no limit when the threshold is off).
OctreeOptions octree_options_deciding(const ResolvedCacheOptions& options, int cell_count, size_t points);
// The buffer rays per point above which sharing cannot pay and the cache
// bakes by Monte Carlo: direct_threshold x direct_rays (0: the decision is off).
double direct_limit_rays(const CacheOptions& clamped);
// Buffer rays per point that an octree's distinct corners predict: a buffer
// at every corner, half its cells (a hemisphere) traced with cell_rays rays.
double buffer_rays_of_corners(uint64_t corners, int cell_count, int cell_rays, size_t points);

// How far CacheContext builds the octree: whole, or only until its corners
// predict more buffer rays than direct_threshold allows (the bake is then
// Monte Carlo's, and the octree unfinished: octree.stopped_early()).
enum class OctreeBuild { complete, until_decided };

class CacheContext {
 public:
  // Builds the BVH and the octree (the cache's first phase).
  CacheContext(const TracedScene& scene, const SamplePoints& points, const std::vector<uint32_t>& caller_index,
               const CacheOptions& options, const WorkShare& share = whole_work(),
               OctreeBuild build = OctreeBuild::complete);

  const TracedScene& scene;
  const SceneFrame& frame;
  const SamplePoints& points;
  const std::vector<uint32_t>& caller_index;  // the caller's index of each (spatially ordered) point
  const size_t n;                             // points
  // The processes the bake is shared among: MPI ranks split the stages that
  // say so and exchange their results; a shard splits the fallback only.
  const WorkShare& share;
  const ResolvedCacheOptions options;

  const CubeCells cells;
  const int R, W, cell_count;  // cells per face edge, words of a cell mask, cells
  // Near rays are first traced per block of span x span cells, refined where they hit.
  const int span;
  const TriangleBvh bvh;
  const AmbientOctree octree;
  const float root_size;           // the octree's root edge
  const uint32_t shallowest_leaf;  // depth of the largest box
  // Buffer rays end here: with a maximum distance, D plus two diagonals of
  // the largest box (a point reads a corner at most a gathering box's
  // diagonal away); unbounded otherwise.
  const float t_far;

  // Form factors by component, scaled so that no cell's weight exceeds 16383
  // (records read with a point's normal in 14-bit integer weights: sharing.cpp).
  std::vector<float> form_x, form_y, form_z;
  // open_fraction[k] = k / cell_rays: a cell's value when k of its rays escape.
  std::vector<float> open_fraction;

  bool has_box(size_t p) const { return octree.leaf_of(p) != UINT32_MAX; }
};

}  // namespace aobox
