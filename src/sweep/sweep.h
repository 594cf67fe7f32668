// `aobox sweep`: error against run time for every baker on one mesh.
//
// Loads the mesh once, builds the traced scene once, and bakes a high-ray
// Monte Carlo reference on a seeded random subset of the points (read from
// the on-disk reference cache when an identical one was baked before). Then
// runs the Monte Carlo baker at each ray count K and the ambient-box cache in
// each configuration, each over every point as a real bake would, timing the
// bake phase alone, and scores each on the subset against the reference with
// every metric of metrics/error_metrics.h. Load and build are timed once and
// are the same for every method, so the whole-process time of a run is
// prepare_seconds() + its bake_seconds.
//
// Lightmap sweeps (SweepOptions::lightmap.texels > 0) bake the texel samples
// `aobox bake --texels` bakes (bake/lightmap_bake.h) and score texels as
// `aobox compare` scores two lightmaps: a texel's value is the mean of its
// samples and a texel the inside test marked takes its neighbours' mean
// (fill_marked_texels). With subset_size 0 every covered texel is scored,
// filled ones included, so the metrics equal `aobox compare REF.exr RUN.exr`;
// a subset is drawn from the texels that are baked (a filled texel's value
// comes from neighbours the subset's reference does not have).
//
// The reference is itself a Monte Carlo estimate with error about
// sqrt(A(1-A)/reference_rays) per point (less: its directions are
// stratified). Its variance adds to every run's measured MSE, so a measured
// RMSE below about that floor means little; keep reference_rays at least 8x
// the largest K (a floor of 1/8 of that run's variance, +6% on its RMSE).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bake/bake_job.h"
#include "bake/lightmap_bake.h"
#include "cache/ambient_cache.h"
#include "core/progress.h"
#include "metrics/error_metrics.h"
#include "subdivision/subdivision.h"
#include "sweep/equal_error.h"

namespace aobox {

// One cache configuration of a sweep.
struct SweepCacheConfig {
  std::string label;     // "fast", "default", "accurate", "k=16", "R=12"
  std::string family;    // the curve it is drawn on: "presets", "box_size" or "buffer_resolution"
  CacheOptions options;  // seed and max_distance are set by the sweep
};

// The three presets, fast to accurate; with `variations` also the default
// preset with the box size k set to 4, 16 and 32 (the clamp range of k and
// the octaves between) and with the buffer resolution R set to 4, 6, 12 and 16
// (2 is too coarse to be a choice; 16 is `bake --buffer-res`'s maximum).
std::vector<SweepCacheConfig> default_sweep_cache_configs(bool variations = true);

// A cache configuration from text: comma-separated name=value pairs over a
// base preset, e.g. "quality=fast,k=12,R=10,rho=3". Names: quality (fast,
// default, accurate; applied first), then any CacheOptions field by its name,
// its short alias or its bake flag in snake case, within its range: the
// table in cache/cache_option_table.h (k or box_size 4..32, R or
// buffer_resolution or buffer_res 2..16, cell_rays 1..16, rho, tol, ...).
// The label is the text, the family "custom". Throws aobox::Error (usage) on
// an unknown name, a value out of range or a fraction for a whole number.
SweepCacheConfig parse_sweep_cache_config(const std::string& spec);

// Ray counts of the Monte Carlo curve: doubling from 8 (visibly noisy) to
// 256 (`aobox bake`'s default); `quick` keeps every other one.
std::vector<uint32_t> default_sweep_mc_rays(bool quick = false);

struct SweepOptions {
  std::string mesh_path;
  SubdivisionOptions subdivision;    // levels 0 = off
  DistanceSpec distance;             // unbounded by default
  int threads = 0;                   // 0 = all hardware threads
  uint32_t reference_rays = 2048;    // 8x the default largest K (see above)
  uint64_t reference_seed = 0x5eed;  // differs from every run's seed, so reference and runs are independent
  uint32_t subset_size = 2000;       // points scored; RMSE to about 1/sqrt(2 * 2000) = 1.6% relative. 0 = all
  uint64_t subset_seed = 0;          // which points: a seeded shuffle, the same on every machine
  uint64_t seed = 0;                 // seed of every Monte Carlo and cache run (as `bake --seed`)
  std::vector<uint32_t> mc_rays = default_sweep_mc_rays();
  std::vector<SweepCacheConfig> cache_configs = default_sweep_cache_configs();
  int repeats = 1;                  // bake each run this many times and keep the fastest (shared machines)
  std::string cache_dir;            // reference cache folder; "" = default_reference_cache_dir()
  bool use_reference_cache = true;  // false: always bake the reference, never read or write the cache
  ErrorMetricOptions metrics;       // threshold of over_threshold
  // texels > 0: a lightmap sweep over these texel samples (texels,
  // supersample, normals, uv_set, unwrap, inside_rays; the output options are
  // not used). texels = 0: one point per vertex.
  LightmapOptions lightmap;
  // The label of a run ("default", "K=32", ...) whose scored values are kept
  // in SweepResult::heatmap_values; "" = none. run_sweep refuses a label that
  // is not one of the runs.
  std::string heatmap_run;
  ProgressCallback progress;        // phases are prefixed with the run's label; may be empty
  // Called with one line (no newline) after loading, after the reference and
  // after each run, e.g. "K=64: bake 1.234 s, RMSE 0.01234". May be empty.
  std::function<void(const std::string& line)> log;
};

// One baked configuration.
struct SweepRun {
  std::string method;                          // "mc" or "cache"
  std::string label;                           // "K=64", "fast", "k=16", ...
  std::string family;                          // "mc", or the cache configuration's family
  uint32_t rays_per_point = 0;                 // K (Monte Carlo runs)
  CacheOptions cache;                          // the options used (cache runs)
  double bake_seconds = 0;                     // wall time of the bake phase (fastest of the repeats)
  double bake_cpu_seconds = 0;                 // CPU time of the process over that bake, all threads
  uint64_t rays_traced = 0;                    // over every point
  ErrorMetrics metrics;                        // on the subset; max_abs_index is a vertex, or an image texel (y * N + x)
  std::map<std::string, double> method_stats;  // CacheStats::as_map() for cache runs
  // This run's own build phase when it differs from the sweep's: a cache
  // lightmap run builds its texels without the inside test, which its bake
  // runs on the texels it computes (as `aobox bake --method cache` does). < 0: the sweep's.
  double build_seconds = -1;
};

struct SweepResult {
  std::string mesh_path;
  size_t vertices = 0, faces = 0, triangles = 0;  // after subdivision
  size_t points = 0;                              // points baked: one per vertex, or per sample of a baked texel
  size_t units = 0;                               // what is scored: vertices, or covered texels
  int subdivide_levels = 0;
  double diagonal = 0;      // bounding-box diagonal, world units
  double max_distance = 0;  // resolved, world units; +inf = unbounded
  int threads = 0, hardware_threads = 0;
  SweepOptions options;  // as given (progress cleared)

  std::vector<uint32_t> subset;   // scored units (vertex, or covered texel in image order), increasing
  std::vector<float> reference;   // reference accessibility of subset[i]
  bool reference_cached = false;  // read from the cache, not baked in this run
  std::string reference_path;     // cache file; "" when caching is off or unavailable
  std::string reference_key;      // 16 hex digits
  double reference_seconds = 0;   // wall time of the reference bake (when it was made)
  int reference_threads = 0;      // threads of that bake

  double load_seconds = 0, subdivide_seconds = 0, build_seconds = 0;
  double prepare_seconds() const { return load_seconds + subdivide_seconds + build_seconds; }
  double whole_seconds(const SweepRun& run) const {
    return run.build_seconds < 0 ? prepare_seconds() + run.bake_seconds
                                 : load_seconds + subdivide_seconds + run.build_seconds + run.bake_seconds;
  }

  // Lightmap sweeps only: the texel counts and the seconds of the layout,
  // texel and inside steps (part of load and build); the image texel
  // (y * N + x) of each subset entry; the rays of the inside test (build).
  LightmapStats lightmap;
  std::vector<uint32_t> scored_texels;
  uint64_t inside_rays_traced = 0;
  bool texels() const { return options.lightmap.texels > 0; }

  std::vector<float> heatmap_values;  // options.heatmap_run's value of subset[i]; empty without it

  std::vector<SweepRun> runs;         // Monte Carlo runs by K, then cache runs in the given order
  std::vector<std::string> warnings;  // e.g. the reference cache could not be written
};

// Runs the sweep. Throws aobox::Error: usage for empty ray lists, values out
// of range (rays 1..2^20, repeats 1..100, the lightmap options as `bake`) or
// an unknown heatmap_run, and what read_mesh, subdivide, the lightmap layout
// (a mesh without UVs and without unwrap) and the bakers throw. A reference cache that cannot be read or written is a
// warning, never an error.
SweepResult run_sweep(const SweepOptions& options);

// The key description of a sweep's reference (everything it depends on):
// aobox version, mesh content hash, subdivision, distance, reference rays and
// seed, subset size and seed, and for lightmaps the texel samples.
std::string reference_key_description(const SweepOptions& options, uint64_t mesh_hash);

// Speed-up at equal RMSE of one cache run against the Monte Carlo curve.
struct SweepSpeedup {
  size_t run = 0;                // index into SweepResult::runs
  EqualErrorCost mc_bake;        // Monte Carlo bake seconds at this run's RMSE
  double mc_rays_per_point = 0;  // the K of that point of the curve (NaN outside)
  double mc_whole_seconds = 0;   // prepare + mc_bake.cost
  double speedup_bake = 0;       // mc_bake.cost / run.bake_seconds (NaN outside)
  double speedup_whole = 0;      // mc_whole_seconds / whole_seconds(run)
};
// One entry per cache run, in run order.
std::vector<SweepSpeedup> sweep_speedups(const SweepResult& result);

}  // namespace aobox
