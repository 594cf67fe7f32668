// `aobox sweep`: the speed-up interpolation on synthetic curves with known
// answers, the reference cache (round trip, keys, corrupt files), the sweep's
// scores against an independent bake and metric computation, and the real
// binary on the bunny: CSV, JSON and SVG well formed and agreeing, the
// reference read back from the cache on a rerun, bad input refused. Lightmap
// sweeps (--texels): exact on an open plane, equal to `aobox compare` of the
// baked lightmaps, subsets of baked texels, bad input refused as `bake` does.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "output/mesh_writer.h"
#include "metrics/error_metrics.h"
#include "points/sample_points.h"
#include "reference/monte_carlo.h"
#include "cli_support.h"
#include "scenes.h"
#include "sweep/equal_error.h"
#include "sweep/reference_cache.h"
#include "sweep/sweep.h"
#include "sweep/sweep_report.h"
#include "tracing/scene.h"

namespace {

using aobox::CostRmsePoint;
using aobox::EqualErrorKind;

using aobox::test::slurp;
bool exists(const std::string& path) { return aobox::test::file_exists(path); }

const std::string kBunny = std::string(AOBOX_MESHES) + "/bunny.obj";

// `mesh` as an OBJ with its UVs, for lightmap sweeps.
std::string write_uv_mesh(const std::string& dir, const std::string& name, const aobox::Mesh& mesh) {
  std::string path = dir + "/" + name;
  aobox::write_mesh(path, mesh, aobox::vertex_normals(mesh));
  return path;
}

// A floor 2 x 2 with its own UV chart and a closed box without UVs standing
// on its middle, as in Lightmap.InsideGeometryTexelsAreMarkedAndFilled: the
// floor texels under the box are inside geometry (filled, not baked).
aobox::Mesh floor_under_box() { return aobox::test::uv_floor_with_box({0.75, 0.75, -0.25}, {1.25, 1.25, 0.25}); }

// --- speed-up at equal RMSE ----------------------------------------------------

// Monte Carlo's law exactly: cost K, RMSE 1/sqrt(K).
std::vector<CostRmsePoint> ideal_curve() {
  std::vector<CostRmsePoint> c;
  for (double k : {8.0, 16.0, 32.0, 64.0, 128.0, 256.0}) c.push_back({k, 1 / std::sqrt(k)});
  return c;
}

TEST(EqualError, OnTheIdealCurveInterpolationIsExact) {
  // Log-log linear interpolation of a power law is the power law itself.
  for (double k : {8.0, 10.0, 50.0, 100.0, 200.0, 256.0}) {
    aobox::EqualErrorCost e = aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(k));
    EXPECT_EQ(e.kind, EqualErrorKind::interpolated) << k;
    EXPECT_NEAR(e.cost, k, 1e-9 * k) << k;
  }
}

TEST(EqualError, ExtrapolatesByTheLawUpToTheFactorThenSaysOutside) {
  // 1.5x below the best RMSE: cost 256 * 1.5^2.
  aobox::EqualErrorCost below = aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(256.0) / 1.5);
  EXPECT_EQ(below.kind, EqualErrorKind::extrapolated);
  EXPECT_NEAR(below.cost, 256 * 2.25, 1e-9);
  // 1.5x above the worst: cost 8 / 1.5^2.
  aobox::EqualErrorCost above = aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(8.0) * 1.5);
  EXPECT_EQ(above.kind, EqualErrorKind::extrapolated);
  EXPECT_NEAR(above.cost, 8 / 2.25, 1e-12);
  // Exactly the allowed factor 2 is still extrapolated; 2.5 is outside.
  EXPECT_EQ(aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(256.0) / 2).kind, EqualErrorKind::extrapolated);
  aobox::EqualErrorCost far = aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(256.0) / 2.5);
  EXPECT_EQ(far.kind, EqualErrorKind::outside);
  EXPECT_TRUE(std::isnan(far.cost));
  EXPECT_EQ(aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(8.0) * 2.5).kind, EqualErrorKind::outside);
  // The end segment's slope is continued: here -1.5 (RMSE ~ K^-2/3, stratified).
  std::vector<CostRmsePoint> fast = {{8, std::pow(8.0, -2.0 / 3)}, {64, std::pow(64.0, -2.0 / 3)}};
  aobox::EqualErrorCost e = aobox::cost_at_equal_rmse(fast, std::pow(64.0, -2.0 / 3) / 1.5);
  EXPECT_EQ(e.kind, EqualErrorKind::extrapolated);
  EXPECT_NEAR(e.cost, 64 * std::pow(1.5, 1.5), 1e-9);
  // ... clamped: a nearly flat end (reference noise) extrapolates at -2, not -10;
  std::vector<CostRmsePoint> flat = {{128, 0.0110}, {256, 0.0103}};
  EXPECT_NEAR(aobox::cost_at_equal_rmse(flat, 0.0103 / 1.5).cost, 256 * 2.25, 1e-9);
  // a too-steep one (RMSE ~ 1/K) at -4/3.
  std::vector<CostRmsePoint> steep = {{10, 0.1}, {100, 0.01}};
  EXPECT_NEAR(aobox::cost_at_equal_rmse(steep, 0.005).cost, 100 * std::pow(2.0, 4.0 / 3), 1e-9);
  EXPECT_NEAR(aobox::cost_at_equal_rmse(steep, 0.2).cost, 10 * std::pow(2.0, -4.0 / 3), 1e-9);
  // A tighter factor.
  EXPECT_EQ(aobox::cost_at_equal_rmse(ideal_curve(), 1 / std::sqrt(256.0) / 1.5, 1.2).kind, EqualErrorKind::outside);
}

TEST(EqualError, AnyCurveIsInterpolatedLogLogBetweenItsPoints) {
  // Not the law: (1, 0.1) and (100, 0.01); the geometric mean of the RMSEs is
  // halfway in log, so the cost is the geometric mean of the costs.
  std::vector<CostRmsePoint> c = {{100, 0.01}, {1, 0.1}};  // any order
  aobox::EqualErrorCost e = aobox::cost_at_equal_rmse(c, std::sqrt(0.1 * 0.01));
  EXPECT_EQ(e.kind, EqualErrorKind::interpolated);
  EXPECT_NEAR(e.cost, 10, 1e-9);
  // A quarter of the way in log RMSE is a quarter of the way in log cost.
  e = aobox::cost_at_equal_rmse(c, std::pow(10.0, -1.25));
  EXPECT_NEAR(e.cost, std::pow(10.0, 0.5), 1e-9);
}

TEST(EqualError, NoisyPointsThatGotWorseAreIgnored) {
  // K=64 came out worse than K=32 (noise): the envelope skips it, so the
  // answer at RMSE 0.1 is interpolated between 32 and 128.
  std::vector<CostRmsePoint> c = {{32, 0.2}, {64, 0.25}, {128, 0.05}};
  aobox::EqualErrorCost e = aobox::cost_at_equal_rmse(c, 0.1);
  EXPECT_EQ(e.kind, EqualErrorKind::interpolated);
  EXPECT_NEAR(e.cost, 64, 1e-9);  // halfway in log between (32, 0.2) and (128, 0.05)
}

TEST(EqualError, UnusableInputIsOutside) {
  EXPECT_EQ(aobox::cost_at_equal_rmse({}, 0.1).kind, EqualErrorKind::outside);
  EXPECT_EQ(aobox::cost_at_equal_rmse(ideal_curve(), 0.0).kind, EqualErrorKind::outside);
  EXPECT_EQ(aobox::cost_at_equal_rmse(ideal_curve(), NAN).kind, EqualErrorKind::outside);
  // Points with zero cost or zero RMSE cannot sit on log axes; one usable point left.
  std::vector<CostRmsePoint> c = {{0, 0.1}, {10, 0}, {4, 0.1}};
  aobox::EqualErrorCost e = aobox::cost_at_equal_rmse(c, 0.1);
  EXPECT_EQ(e.kind, EqualErrorKind::interpolated);
  EXPECT_EQ(e.cost, 4);
  e = aobox::cost_at_equal_rmse(c, 0.05);
  EXPECT_EQ(e.kind, EqualErrorKind::extrapolated);
  EXPECT_NEAR(e.cost, 16, 1e-12);
}

TEST(EqualError, SweepSpeedupsUseTheMonteCarloCurveAndPreparationTime) {
  aobox::SweepResult r;
  r.load_seconds = 0.5;
  r.build_seconds = 0.5;  // prepare = 1 s
  for (uint32_t k : {16u, 64u, 256u}) {
    aobox::SweepRun run;
    run.method = "mc";
    run.family = "mc";
    run.rays_per_point = k;
    run.bake_seconds = double(k) / 16;  // 1, 4, 16 s
    run.metrics.rmse = 1 / std::sqrt(double(k));
    r.runs.push_back(run);
  }
  aobox::SweepRun cache;
  cache.method = "cache";
  cache.family = "presets";
  cache.bake_seconds = 0.5;
  cache.metrics.rmse = 1 / std::sqrt(128.0);  // Monte Carlo needs K=128: 8 s
  r.runs.push_back(cache);
  std::vector<aobox::SweepSpeedup> s = aobox::sweep_speedups(r);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].run, 3u);
  EXPECT_EQ(s[0].mc_bake.kind, EqualErrorKind::interpolated);
  EXPECT_NEAR(s[0].mc_bake.cost, 8, 1e-9);
  EXPECT_NEAR(s[0].mc_rays_per_point, 128, 1e-9);
  EXPECT_NEAR(s[0].speedup_bake, 16, 1e-9);
  EXPECT_NEAR(s[0].mc_whole_seconds, 9, 1e-9);
  EXPECT_NEAR(s[0].speedup_whole, 9 / 1.5, 1e-9);
}

// --- cache configurations ------------------------------------------------------

TEST(SweepCacheConfig, ParsesOverAPresetAndRefusesNonsense) {
  aobox::SweepCacheConfig c = aobox::parse_sweep_cache_config("quality=fast,k=12,R=10,rho=3,rings=0");
  aobox::CacheOptions fast = aobox::cache_preset("fast");
  EXPECT_EQ(c.label, "quality=fast,k=12,R=10,rho=3,rings=0");
  EXPECT_EQ(c.family, "custom");
  EXPECT_EQ(c.options.box_size, 12.0f);
  EXPECT_EQ(c.options.buffer_resolution, 10);
  EXPECT_EQ(c.options.near_factor, 3.0f);
  EXPECT_EQ(c.options.near_share_rings, 0);
  aobox::SweepCacheConfig rays = aobox::parse_sweep_cache_config("cell_rays=3,smooth=0");
  EXPECT_EQ(rays.options.buffer_cell_rays, 3);
  EXPECT_EQ(rays.options.share_smooth_rings, 0);
  aobox::SweepCacheConfig reach = aobox::parse_sweep_cache_config("record_levels=1,share_turn=30,share_reach=0.25");
  EXPECT_EQ(reach.options.near_record_levels, 1);
  EXPECT_EQ(reach.options.near_share_turn_degrees, 30.0f);
  EXPECT_EQ(reach.options.near_share_reach, 0.25f);
  aobox::SweepCacheConfig near = aobox::parse_sweep_cache_config("record_rings=2,min_records=3,share_degrees=20");
  EXPECT_EQ(near.options.near_record_rings, 2);
  EXPECT_EQ(near.options.near_share_min_records, 3);
  EXPECT_EQ(near.options.near_share_degrees, 20.0f);
  EXPECT_EQ(c.options.refine_tolerance, fast.refine_tolerance);
  // quality applies first wherever it is written.
  EXPECT_EQ(aobox::parse_sweep_cache_config("k=20,quality=accurate").options.box_size, 20.0f);
  for (const char* bad : {"", "k", "k=", "=3", "k=3", "k=33", "R=1", "R=x", "quality=best", "colour=red", "k=8,,R=8",
                          "cell_rays=0", "cell_rays=17", "record_levels=0", "record_levels=9", "share_turn=181",
                          "share_reach=-1"})
    EXPECT_THROW(aobox::parse_sweep_cache_config(bad), aobox::Error) << bad;
  // The defaults: three presets; with variations, k and R families.
  EXPECT_EQ(aobox::default_sweep_cache_configs(false).size(), 3u);
  std::map<std::string, int> families;
  for (const auto& config : aobox::default_sweep_cache_configs(true)) ++families[config.family];
  EXPECT_EQ(families["presets"], 3);
  EXPECT_EQ(families["box_size"], 3);
  EXPECT_EQ(families["buffer_resolution"], 4);
  EXPECT_EQ(families["buffer_cell_rays"], 2);
}

// --- reference cache -----------------------------------------------------------

TEST(ReferenceCache, RoundTripAndRefusals) {
  std::string dir = aobox::test::temp_dir("refcache");
  std::string path = dir + "/nested/folder/ref.bin";  // folders are created
  aobox::CachedReference ref;
  ref.point_count = 10;
  ref.subset = {1, 4, 7};
  ref.values = {0.25f, 1.0f, 0.125f};
  ref.bake_seconds = 1.5;
  ref.threads = 3;
  aobox::write_cached_reference(path, "key A\n", ref);

  aobox::CachedReference back;
  std::string problem;
  ASSERT_TRUE(aobox::read_cached_reference(path, "key A\n", 10, back, &problem)) << problem;
  EXPECT_EQ(back.subset, ref.subset);
  EXPECT_EQ(back.values, ref.values);
  EXPECT_EQ(back.bake_seconds, 1.5);
  EXPECT_EQ(back.threads, 3);
  EXPECT_EQ(back.point_count, 10u);

  EXPECT_FALSE(aobox::read_cached_reference(path, "key B\n", 10, back, &problem));
  EXPECT_NE(problem.find("key"), std::string::npos) << problem;
  EXPECT_FALSE(aobox::read_cached_reference(path, "key A\n", 11, back, &problem));
  EXPECT_FALSE(aobox::read_cached_reference(dir + "/missing.bin", "key A\n", 10, back, &problem));
  EXPECT_EQ(problem, "");  // a missing file is not a problem, just a miss

  std::string bytes = slurp(path);
  aobox::test::write_text(dir + "/truncated.bin", bytes.substr(0, bytes.size() - 2));
  EXPECT_FALSE(aobox::read_cached_reference(dir + "/truncated.bin", "key A\n", 10, back, &problem));
  EXPECT_EQ(problem, "truncated");
  aobox::test::write_text(dir + "/long.bin", bytes + "x");
  EXPECT_FALSE(aobox::read_cached_reference(dir + "/long.bin", "key A\n", 10, back, &problem));
  aobox::test::write_text(dir + "/junk.bin", "not a reference at all");
  EXPECT_FALSE(aobox::read_cached_reference(dir + "/junk.bin", "key A\n", 10, back, &problem));
}

TEST(ReferenceCache, ContentHashFollowsTheBytes) {
  std::string dir = aobox::test::temp_dir("hash");
  aobox::test::write_text(dir + "/a", "v 0 0 0\n");
  aobox::test::write_text(dir + "/b", "v 0 0 0\n");
  aobox::test::write_text(dir + "/c", "v 0 0 1\n");
  aobox::test::write_text(dir + "/d", "v 0 0 0\n ");
  EXPECT_EQ(aobox::hash_file_content(dir + "/a"), aobox::hash_file_content(dir + "/b"));
  EXPECT_NE(aobox::hash_file_content(dir + "/a"), aobox::hash_file_content(dir + "/c"));
  EXPECT_NE(aobox::hash_file_content(dir + "/a"), aobox::hash_file_content(dir + "/d"));
  // Larger than one read chunk (1 MiB): the same content, the same hash.
  std::string big(3 << 20, 'x');
  aobox::test::write_text(dir + "/big1", big);
  aobox::test::write_text(dir + "/big2", big);
  big[2 << 20] = 'y';
  aobox::test::write_text(dir + "/big3", big);
  EXPECT_EQ(aobox::hash_file_content(dir + "/big1"), aobox::hash_file_content(dir + "/big2"));
  EXPECT_NE(aobox::hash_file_content(dir + "/big1"), aobox::hash_file_content(dir + "/big3"));
  EXPECT_THROW(aobox::hash_file_content(dir + "/missing"), aobox::Error);

  // The key description changes with every input it depends on.
  aobox::SweepOptions o;
  std::string base = aobox::reference_key_description(o, 1);
  EXPECT_NE(base, aobox::reference_key_description(o, 2));
  auto changed = [&](auto&& edit) {
    aobox::SweepOptions e;
    edit(e);
    return aobox::reference_key_description(e, 1) != base;
  };
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.reference_rays = 1024; }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.reference_seed = 1; }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.subset_size = 10; }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.subset_seed = 10; }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.subdivision.levels = 1; }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.distance = aobox::parse_distance("5%"); }));
  EXPECT_TRUE(changed([](aobox::SweepOptions& e) { e.distance = aobox::parse_distance("0.05"); }));
  // ... and not with what the reference does not depend on.
  EXPECT_FALSE(changed([](aobox::SweepOptions& e) { e.mc_rays = {4}; }));
  EXPECT_FALSE(changed([](aobox::SweepOptions& e) { e.threads = 1; }));
  EXPECT_FALSE(changed([](aobox::SweepOptions& e) { e.seed = 9; }));
}

// --- the library against an independent computation ---------------------------

TEST(Sweep, ScoresEqualAnIndependentBakeAndMetricsOnTheSubset) {
  std::string dir = aobox::test::temp_dir("sweeplib");
  aobox::SweepOptions o;
  o.mesh_path = kBunny;
  o.reference_rays = 128;
  o.subset_size = 300;
  o.mc_rays = {16};
  o.cache_configs = {};
  o.cache_dir = dir;
  o.threads = 2;
  aobox::SweepResult r = aobox::run_sweep(o);
  ASSERT_EQ(r.runs.size(), 1u);
  ASSERT_EQ(r.subset.size(), 300u);
  EXPECT_EQ(r.points, 1839u);
  EXPECT_FALSE(r.reference_cached);
  EXPECT_TRUE(std::is_sorted(r.subset.begin(), r.subset.end()));
  EXPECT_EQ(r.runs[0].rays_traced, 1839u * 16u);

  // The same bakes done by hand, over every point.
  aobox::Mesh mesh = aobox::read_mesh(kBunny);
  auto scene = aobox::TracedScene::build(mesh, aobox::triangulate(mesh));
  aobox::SamplePoints pts = aobox::vertex_points(mesh, aobox::vertex_normals(mesh), scene->frame());
  aobox::MonteCarloOptions ref;
  ref.rays = 128;
  ref.seed = o.reference_seed;
  std::vector<float> reference = aobox::bake_monte_carlo(*scene, scene->frame(), pts, ref);
  aobox::MonteCarloOptions test;
  test.rays = 16;
  test.seed = o.seed;
  std::vector<float> values = aobox::bake_monte_carlo(*scene, scene->frame(), pts, test);
  std::vector<uint8_t> mask(pts.size(), 0);
  for (size_t i = 0; i < r.subset.size(); ++i) {
    mask[r.subset[i]] = 1;
    EXPECT_EQ(r.reference[i], reference[r.subset[i]]) << i;
  }
  aobox::ErrorMetrics m = aobox::compute_error_metrics(reference, values, mask);
  const aobox::ErrorMetrics& s = r.runs[0].metrics;
  EXPECT_EQ(s.count, 300u);
  EXPECT_NEAR(s.rmse, m.rmse, 1e-12);
  EXPECT_NEAR(s.mae, m.mae, 1e-12);
  EXPECT_NEAR(s.mean_signed, m.mean_signed, 1e-12);
  EXPECT_EQ(s.p95_abs, m.p95_abs);
  EXPECT_EQ(s.p99_abs, m.p99_abs);
  EXPECT_EQ(s.max_abs, m.max_abs);
  EXPECT_EQ(s.max_abs_index, m.max_abs_index);  // a vertex index, as compare reports it
  EXPECT_EQ(s.over_threshold, m.over_threshold);

  // Rerun: the reference comes from the cache, and so do identical scores.
  aobox::SweepResult again = aobox::run_sweep(o);
  EXPECT_TRUE(again.reference_cached);
  EXPECT_EQ(again.reference, r.reference);
  EXPECT_EQ(again.subset, r.subset);
  EXPECT_EQ(again.runs[0].metrics.rmse, s.rmse);
  // Without the cache it is baked again.
  o.use_reference_cache = false;
  EXPECT_FALSE(aobox::run_sweep(o).reference_cached);
}

TEST(Sweep, RefusesEmptyAndOutOfRangeOptions) {
  aobox::SweepOptions o;
  o.mesh_path = kBunny;
  o.use_reference_cache = false;
  o.mc_rays = {};
  o.cache_configs = {};
  EXPECT_THROW(aobox::run_sweep(o), aobox::Error);
  o.mc_rays = {0};
  EXPECT_THROW(aobox::run_sweep(o), aobox::Error);
  o.mc_rays = {8};
  o.repeats = 0;
  EXPECT_THROW(aobox::run_sweep(o), aobox::Error);
}

// --- lightmap sweeps -----------------------------------------------------------

TEST(SweepLightmap, OpenPlaneScoresEveryCoveredTexelAtRmseZero) {
  // Nothing occludes a plane: every bake of every texel is exactly 1.
  std::string dir = aobox::test::temp_dir("sweep-plane");
  aobox::SweepOptions o;
  o.mesh_path = write_uv_mesh(dir, "plane.obj", aobox::test::uv_plane(4));
  o.lightmap.texels = 32;
  o.subset_size = 0;
  o.reference_rays = 64;
  o.mc_rays = {8, 32};
  o.cache_configs = aobox::default_sweep_cache_configs(false);
  o.use_reference_cache = false;
  o.threads = 2;
  for (int supersample : {1, 2}) {
    o.lightmap.supersample = supersample;
    aobox::SweepResult r = aobox::run_sweep(o);
    EXPECT_TRUE(r.texels());
    EXPECT_EQ(r.units, 32u * 32u);  // the linear UV map covers every texel
    EXPECT_EQ(r.units, r.lightmap.texels.covered_texels);
    EXPECT_EQ(r.lightmap.texels.inside_texels, 0u);
    EXPECT_EQ(r.points, r.units * size_t(supersample * supersample));
    EXPECT_EQ(r.subset.size(), r.units);
    ASSERT_EQ(r.runs.size(), 5u);
    std::vector<std::string> labels;
    for (const aobox::SweepRun& run : r.runs) {
      labels.push_back(run.method + " " + run.label);
      const aobox::ErrorMetrics& m = run.metrics;
      EXPECT_EQ(m.count, r.units) << run.label;
      EXPECT_EQ(m.non_finite, 0u) << run.label;
      EXPECT_EQ(m.rmse, 0.0) << run.label;
      EXPECT_EQ(m.max_abs, 0.0) << run.label;
      EXPECT_EQ(m.mean_signed, 0.0) << run.label;
      EXPECT_TRUE(std::isfinite(run.bake_seconds) && run.bake_seconds > 0) << run.label;
      EXPECT_GT(run.rays_traced, 0u) << run.label;
    }
    EXPECT_EQ(labels, (std::vector<std::string>{"mc K=8", "mc K=32", "cache fast", "cache default", "cache accurate"}));
    for (float v : r.reference) ASSERT_EQ(v, 1.0f);
  }
}

TEST(SweepLightmap, SubsetIsOfBakedTexelsAndTheReferenceIsCachedPerLayout) {
  std::string dir = aobox::test::temp_dir("sweep-subset");
  aobox::SweepOptions o;
  o.mesh_path = write_uv_mesh(dir, "floor.obj", floor_under_box());
  o.lightmap.texels = 32;
  o.distance = aobox::parse_distance("0.5");
  o.reference_rays = 128;
  o.mc_rays = {16};
  o.cache_configs = {};
  o.cache_dir = dir + "/cache";
  o.threads = 2;
  o.subset_size = 0;
  aobox::SweepResult all = aobox::run_sweep(o);
  ASSERT_GT(all.lightmap.texels.inside_texels, 0u) << "the scene must have texels inside the box";
  EXPECT_EQ(all.runs[0].metrics.count, all.units) << "every covered texel, filled ones too";
  o.subset_size = 100;
  aobox::SweepResult some = aobox::run_sweep(o);
  ASSERT_EQ(some.subset.size(), 100u);
  EXPECT_EQ(some.runs[0].metrics.count, 100u);
  EXPECT_FALSE(some.reference_cached);

  // The same texel samples the sweep bakes, made independently: no scored
  // texel is one the inside test marked, and the subset's reference is the
  // full one's at those texels (a texel is the mean of its samples either way).
  aobox::Mesh mesh = aobox::read_mesh(o.mesh_path);
  aobox::LightmapStats stats;
  aobox::LightmapSamples samples = aobox::build_lightmap_samples(mesh, aobox::vertex_normals(mesh), o.lightmap, stats);
  ASSERT_EQ(samples.texels.texels.size(), all.units);
  for (size_t i = 0; i < some.subset.size(); ++i) {
    uint32_t g = some.subset[i];
    EXPECT_EQ(samples.inside[g], 0) << "texel " << g;
    EXPECT_EQ(some.scored_texels[i], samples.texels.texels[g]);
    EXPECT_EQ(some.reference[i], all.reference[g]) << "texel " << g;
  }

  // Rerun: read from the cache; another resolution or supersampling is
  // another reference.
  EXPECT_TRUE(aobox::run_sweep(o).reference_cached);
  o.lightmap.supersample = 2;
  EXPECT_FALSE(aobox::run_sweep(o).reference_cached);
  o.lightmap.supersample = 1;
  o.lightmap.texels = 16;
  EXPECT_FALSE(aobox::run_sweep(o).reference_cached);
  aobox::SweepOptions vertex = o;
  vertex.lightmap.texels = 0;
  EXPECT_NE(aobox::reference_key_description(vertex, 1), aobox::reference_key_description(o, 1));
  aobox::SweepOptions unwrapped = o;
  unwrapped.lightmap.unwrap = true;
  EXPECT_NE(aobox::reference_key_description(unwrapped, 1), aobox::reference_key_description(o, 1));

  // A heatmap run keeps its scored values; an unknown label is refused first.
  o.heatmap_run = "K=16";
  aobox::SweepResult kept = aobox::run_sweep(o);
  ASSERT_EQ(kept.heatmap_values.size(), kept.subset.size());
  o.heatmap_run = "default";  // no cache run in this sweep
  EXPECT_THROW(aobox::run_sweep(o), aobox::Error);
}

// --- the real binary -----------------------------------------------------------

using aobox::test::CliRun;

// Minimal XML well-formedness: every tag closed in order, one root element,
// attribute values quoted, no stray '<' or '&' in text.
std::string xml_problem(const std::string& s) {
  std::vector<std::string> open;
  size_t roots = 0, i = 0;
  static const std::regex entity("^&(amp|lt|gt|quot|apos|#[0-9]+);");
  while (i < s.size()) {
    if (s[i] == '&') {
      if (!std::regex_search(s.substr(i, 8), entity)) return "bad entity at " + std::to_string(i);
      ++i;
      continue;
    }
    if (s[i] != '<') {
      ++i;
      continue;
    }
    size_t end = s.find('>', i);
    if (end == std::string::npos) return "unterminated tag";
    std::string tag = s.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.size() >= 2 && tag.front() == '?' && tag.back() == '?') continue;
    if (tag.empty()) return "empty tag";
    if (tag.find('<') != std::string::npos) return "'<' inside a tag";
    size_t quotes = std::count(tag.begin(), tag.end(), '"');
    if (quotes % 2) return "unbalanced quotes in <" + tag + ">";
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) return "mismatched </" + tag.substr(1) + ">";
      open.pop_back();
      continue;
    }
    bool self_closing = tag.back() == '/';
    std::string name = tag.substr(0, tag.find_first_of(" \t\n/"));
    if (open.empty()) ++roots;
    if (!self_closing) open.push_back(name);
  }
  if (!open.empty()) return "unclosed <" + open.back() + ">";
  if (roots != 1) return "expected one root element, got " + std::to_string(roots);
  return {};
}

std::vector<std::vector<std::string>> read_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> fields;
    std::string field;
    bool quoted = false;
    for (size_t i = 0; i < line.size(); ++i) {
      char c = line[i];
      if (quoted) {
        if (c == '"' && i + 1 < line.size() && line[i + 1] == '"')
          field += '"', ++i;
        else if (c == '"')
          quoted = false;
        else
          field += c;
      } else if (c == '"') {
        quoted = true;
      } else if (c == ',') {
        fields.push_back(field);
        field.clear();
      } else {
        field += c;
      }
    }
    fields.push_back(field);
    rows.push_back(fields);
  }
  return rows;
}

// A CSV number against a JSON value: equal bit for bit (both are written in
// shortest round-trip form), empty = null.
void expect_same(const std::string& csv, const nlohmann::json& json, const std::string& what) {
  if (csv.empty()) {
    EXPECT_TRUE(json.is_null()) << what << ": CSV empty, JSON " << json.dump();
    return;
  }
  ASSERT_TRUE(json.is_number()) << what << ": CSV " << csv << ", JSON " << json.dump();
  EXPECT_EQ(std::strtod(csv.c_str(), nullptr), json.get<double>()) << what;
}

class SweepCli : public ::testing::Test {
 protected:
  std::string dir = aobox::test::temp_dir("sweep");
  std::string cache = dir + "/cache";

  CliRun run(const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }
  // A quick sweep of `mesh` into dir/PREFIX.*, with the JSON it printed.
  nlohmann::json sweep(const std::string& mesh, const std::string& prefix, int ref_rays = 256) {
    CliRun r = run("sweep " + mesh + " -o " + dir + "/" + prefix + " --quick --ref-rays " + std::to_string(ref_rays) +
                   " --subset 300 --threads 2 --format json --cache-dir " + cache);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    try {
      return nlohmann::json::parse(r.out);
    } catch (const std::exception& e) {
      ADD_FAILURE() << "not JSON: " << e.what() << "\n" << r.out;
      return {};
    }
  }
};

TEST_F(SweepCli, CsvJsonAndSvgAreWellFormedAndAgree) {
  nlohmann::json printed = sweep(kBunny, "bunny");
  ASSERT_TRUE(printed.is_object());
  const std::string csv_text = slurp(dir + "/bunny.csv"), svg = slurp(dir + "/bunny.svg");
  nlohmann::json j = nlohmann::json::parse(slurp(dir + "/bunny.json"));
  EXPECT_EQ(j, printed) << "--format json prints the JSON file";

  // JSON: what was asked for.
  EXPECT_EQ(j["aobox_version"], AOBOX_VERSION);
  EXPECT_EQ(j["mesh"]["points"], 1839);
  EXPECT_EQ(j["reference"]["rays_per_point"], 256);
  EXPECT_EQ(j["reference"]["points"], 300);
  EXPECT_EQ(j["reference_cached"], false);
  EXPECT_EQ(j["options"]["threads"], 2);
  EXPECT_TRUE(j["options"]["max_distance_world"].is_null());
  const nlohmann::json& runs = j["runs"];
  ASSERT_EQ(runs.size(), 6u);  // --quick: K = 8, 32, 128 and the three presets
  std::vector<std::string> labels;
  for (const auto& run : runs)
    labels.push_back(run["method"].get<std::string>() + " " + run["label"].get<std::string>());
  EXPECT_EQ(labels, (std::vector<std::string>{"mc K=8", "mc K=32", "mc K=128", "cache fast", "cache default",
                                              "cache accurate"}));
  double prepare = j["seconds"]["prepare"].get<double>();
  EXPECT_EQ(prepare, j["seconds"]["load"].get<double>() + j["seconds"]["subdivide"].get<double>() +
                         j["seconds"]["build"].get<double>());
  for (const auto& run : runs) {
    const auto& m = run["metrics"];
    EXPECT_EQ(m["count"], 300);
    EXPECT_GT(m["rmse"].get<double>(), 0);
    EXPECT_LE(m["mae"].get<double>(), m["rmse"].get<double>());
    EXPECT_LE(m["p95_abs"].get<double>(), m["p99_abs"].get<double>());
    EXPECT_LE(m["p99_abs"].get<double>(), m["max_abs"].get<double>());
    EXPECT_GT(run["bake_seconds"].get<double>(), 0);
    EXPECT_EQ(run["whole_seconds"].get<double>(), prepare + run["bake_seconds"].get<double>());
    EXPECT_EQ(run["equal_rmse"].is_null(), run["method"] == "mc");
  }
  // Monte Carlo's error falls with K: 16x the rays give 4x (K^-1/2) to 8x
  // (K^-3/4, stratified) less RMSE, a little less with the reference's noise.
  double rmse8 = runs[0]["metrics"]["rmse"].get<double>(), rmse128 = runs[2]["metrics"]["rmse"].get<double>();
  EXPECT_GT(rmse8 / rmse128, 3.0);
  EXPECT_LT(rmse8 / rmse128, 9.0);

  // CSV: a header and the same rows with the same numbers.
  std::vector<std::vector<std::string>> csv = read_csv(csv_text);
  ASSERT_EQ(csv.size(), runs.size() + 1);
  ASSERT_EQ(csv[0], aobox::sweep_csv_columns());
  std::map<std::string, size_t> col;
  for (size_t c = 0; c < csv[0].size(); ++c) col[csv[0][c]] = c;
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::vector<std::string>& row = csv[i + 1];
    ASSERT_EQ(row.size(), csv[0].size()) << "row " << i;
    const nlohmann::json& run = runs[i];
    std::string what = labels[i];
    EXPECT_EQ(row[col["method"]], run["method"]);
    EXPECT_EQ(row[col["label"]], run["label"]);
    EXPECT_EQ(row[col["family"]], run["family"]);
    for (const char* key : {"bake_seconds", "bake_cpu_seconds", "whole_seconds", "rays_traced", "rays_traced_per_point",
                            "rays_per_point"})
      expect_same(row[col[key]], run[key], what + " " + key);
    for (const char* key : {"count", "rmse", "mae", "mean_signed", "p95_abs", "p99_abs", "max_abs", "max_abs_point",
                            "threshold", "over_threshold", "over_threshold_fraction"})
      expect_same(row[col[key]], run["metrics"][key], what + " " + key);
    if (run["equal_rmse"].is_null()) {
      for (const char* key : {"equal_rmse", "mc_bake_seconds_at_equal_rmse", "speedup_bake", "speedup_whole"})
        EXPECT_EQ(row[col[key]], "") << what << " " << key;
    } else {
      const nlohmann::json& e = run["equal_rmse"];
      EXPECT_EQ(row[col["equal_rmse"]], e["kind"]);
      expect_same(row[col["mc_rays_at_equal_rmse"]], e["mc_rays_per_point"], what);
      expect_same(row[col["mc_bake_seconds_at_equal_rmse"]], e["mc_bake_seconds"], what);
      expect_same(row[col["mc_whole_seconds_at_equal_rmse"]], e["mc_whole_seconds"], what);
      expect_same(row[col["speedup_bake"]], e["speedup_bake"], what);
      expect_same(row[col["speedup_whole"]], e["speedup_whole"], what);
      if (e["kind"] != "outside")
        EXPECT_NEAR(e["speedup_bake"].get<double>(),
                    e["mc_bake_seconds"].get<double>() / run["bake_seconds"].get<double>(), 1e-12);
    }
    if (run["method"] == "cache") {
      expect_same(row[col["box_size"]], run["cache"]["box_size"], what);
      expect_same(row[col["buffer_resolution"]], run["cache"]["buffer_resolution"], what);
    }
  }

  // SVG: well formed, and one marker per run and panel at the CSV's numbers.
  EXPECT_EQ(xml_problem(svg), "");
  EXPECT_NE(svg.find("<svg xmlns=\"http://www.w3.org/2000/svg\""), std::string::npos);
  for (const char* text : {"RMSE", "bake phase", "whole process", "Monte Carlo", "cache presets"})
    EXPECT_NE(svg.find(text), std::string::npos) << text;
  std::regex marker(
      "data-panel=\"(bake|whole)\" data-label=\"([^\"]*)\" data-seconds=\"([^\"]*)\" data-rmse=\"([^\"]*)\"");
  std::map<std::string, std::pair<std::string, std::string>> bake, whole;
  for (auto it = std::sregex_iterator(svg.begin(), svg.end(), marker); it != std::sregex_iterator(); ++it) {
    auto& panel = (*it)[1] == "bake" ? bake : whole;
    EXPECT_EQ(panel.count((*it)[2]), 0u) << "one marker per run: " << (*it)[2];
    panel[(*it)[2]] = {(*it)[3], (*it)[4]};
  }
  ASSERT_EQ(bake.size(), runs.size());
  ASSERT_EQ(whole.size(), runs.size());
  for (size_t i = 0; i < runs.size(); ++i) {
    const std::vector<std::string>& row = csv[i + 1];
    ASSERT_EQ(bake.count(labels[i]), 1u) << labels[i];
    EXPECT_EQ(std::strtod(bake[labels[i]].first.c_str(), nullptr),
              std::strtod(row[col["bake_seconds"]].c_str(), nullptr));
    EXPECT_EQ(std::strtod(bake[labels[i]].second.c_str(), nullptr), std::strtod(row[col["rmse"]].c_str(), nullptr));
    EXPECT_EQ(std::strtod(whole[labels[i]].first.c_str(), nullptr),
              std::strtod(row[col["whole_seconds"]].c_str(), nullptr));
    EXPECT_EQ(std::strtod(whole[labels[i]].second.c_str(), nullptr), std::strtod(row[col["rmse"]].c_str(), nullptr));
  }
}

TEST_F(SweepCli, ReferenceIsReusedOnRerunAndRebakedWhenItsInputsChange) {
  nlohmann::json first = sweep(kBunny, "first");
  ASSERT_TRUE(first.is_object());
  EXPECT_EQ(first["reference_cached"], false);
  std::string file = first["reference"]["cache_file"].get<std::string>();
  EXPECT_EQ(file.rfind(cache + "/", 0), 0u) << file;
  EXPECT_TRUE(exists(file));

  nlohmann::json second = sweep(kBunny, "second");
  EXPECT_EQ(second["reference_cached"], true);
  EXPECT_EQ(second["reference"]["cache_file"], first["reference"]["cache_file"]);
  EXPECT_EQ(second["reference"]["bake_seconds"], first["reference"]["bake_seconds"]) << "recorded, not re-measured";
  // Every bake is deterministic, so the same reference gives the same errors.
  for (size_t i = 0; i < first["runs"].size(); ++i)
    EXPECT_EQ(second["runs"][i]["metrics"], first["runs"][i]["metrics"]) << i;

  // Another reference ray count, or another mesh content: baked again.
  EXPECT_EQ(sweep(kBunny, "other", 128)["reference_cached"], false);
  std::string copy = dir + "/bunny_copy.obj";
  aobox::test::write_text(copy, slurp(kBunny) + "# one more line\n");
  EXPECT_EQ(sweep(copy, "copy")["reference_cached"], false);
  EXPECT_EQ(sweep(copy, "copy2")["reference_cached"], true);

  // A corrupt cache file is a warning and a fresh bake, never a failure.
  aobox::test::write_text(file, "garbage");
  nlohmann::json fixed = sweep(kBunny, "fixed");
  EXPECT_EQ(fixed["reference_cached"], false);
  ASSERT_FALSE(fixed["warnings"].empty());
  EXPECT_EQ(sweep(kBunny, "fixed2")["reference_cached"], true);
}

TEST_F(SweepCli, TextOutputHasTheTableAndSpeedups) {
  CliRun r = run("sweep " + kBunny + " -o " + dir +
                 "/t --mc-rays 16,64 --cache quality=fast --ref-rays 256 --subset 200 "
                 "--threads 2 --cache-dir " +
                 cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* text : {"K=16", "K=64", "quality=fast", "RMSE", "speed-up at equal RMSE", "whole"})
    EXPECT_NE(r.out.find(text), std::string::npos) << text << "\n" << r.out;
  EXPECT_TRUE(exists(dir + "/t.csv") && exists(dir + "/t.json") && exists(dir + "/t.svg"));
  CliRun md = run("sweep " + kBunny + " -o " + dir +
                  "/m --mc-rays 16,64 --cache quality=fast --ref-rays 256 "
                  "--subset 200 --threads 2 --format markdown --plot-link plots/m.svg --cache-dir " +
                  cache);
  ASSERT_EQ(md.exit_code, 0) << md.err;
  EXPECT_NE(md.out.find("| method | config |"), std::string::npos) << md.out;
  EXPECT_NE(md.out.find("![RMSE against time](plots/m.svg)"), std::string::npos) << md.out;
  EXPECT_EQ(md.out.find(cache), std::string::npos) << "no local cache path in published tables";
}

TEST_F(SweepCli, BadInputFailsWithItsExitCodeAndWritesNothing) {
  CliRun r = run("sweep " + dir + "/missing.obj -o " + dir + "/x --cache-dir " + cache);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("missing.obj"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/x.csv") || exists(dir + "/x.json") || exists(dir + "/x.svg"));
  EXPECT_EQ(run("sweep " + kBunny + " -o " + dir + "/x --mc-rays 0").exit_code, 1);
  EXPECT_EQ(run("sweep " + kBunny + " -o " + dir + "/x --cache k=99").exit_code, 1);
  EXPECT_EQ(run("sweep " + kBunny + " -o " + dir + "/x --distance -1").exit_code, 1);
  EXPECT_EQ(run("sweep " + kBunny + " -o " + dir + "/nofolder/x").exit_code, 2);
  EXPECT_FALSE(exists(dir + "/x.csv"));
}

TEST_F(SweepCli, LightmapScoresAndHeatmapEqualCompareOfTheBakedLightmaps) {
  // --subset 0: every covered texel, filled ones included, so the sweep's
  // numbers are those of `aobox compare` on the lightmaps `aobox bake` writes
  // with the same rays and seeds.
  std::string mesh = write_uv_mesh(dir, "floor.obj", floor_under_box());
  const std::string lightmap = " --texels 32 --distance 0.5 --threads 2";
  CliRun r = run("sweep " + mesh + lightmap + " -o " + dir + "/lm --mc-rays 8,32 --cache quality=fast --cache quality=default"
                 " --ref-rays 256 --subset 0 --heatmap-run quality=default --heatmap " + dir +
                 "/heat.png --format json --cache-dir " + cache);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["sample_points"], "texels");
  EXPECT_EQ(j["lightmap"]["texels"], 32);
  const size_t covered = j["lightmap"]["covered_texels"].get<size_t>();
  EXPECT_GT(j["lightmap"]["inside_texels"].get<size_t>(), 0u);
  EXPECT_EQ(j["mesh"]["units"], covered);
  EXPECT_EQ(j["lightmap"]["samples"], j["mesh"]["points"]);
  ASSERT_EQ(j["runs"].size(), 4u);

  const std::string seed = std::to_string(aobox::SweepOptions().reference_seed);
  auto bake = [&](const std::string& name, const std::string& how) {
    CliRun b = run("bake " + mesh + lightmap + " --coverage -o " + dir + "/" + name + ".exr " + how);
    EXPECT_EQ(b.exit_code, 0) << b.err;
    return dir + "/" + name + ".exr";
  };
  std::string ref = bake("ref", "--rays 256 --seed " + seed);
  std::vector<std::string> runs = {bake("k8", "--rays 8"), bake("k32", "--rays 32"),
                                   bake("fast", "--method cache --quality fast"),
                                   bake("default", "--method cache --quality default")};
  for (size_t i = 0; i < runs.size(); ++i) {
    std::string more = i == 3 ? "--heatmap " + dir + "/compare_heat.png" : "";
    CliRun compared = run("compare " + ref + " " + runs[i] + " --format json " + more);
    ASSERT_EQ(compared.exit_code, 0) << compared.err;
    nlohmann::json c = nlohmann::json::parse(compared.out);
    const nlohmann::json& m = j["runs"][i]["metrics"];
    std::string what = j["runs"][i]["label"].get<std::string>();
    EXPECT_EQ(c["count"], covered) << what;
    for (const char* key : {"count", "rmse", "mae", "mean_signed", "p95_abs", "p99_abs", "max_abs", "max_abs_texel",
                            "over_threshold", "over_threshold_fraction"})
      EXPECT_EQ(m[key], c[key]) << what << " " << key;
    EXPECT_TRUE(std::isfinite(m["rmse"].get<double>()) && m["rmse"].get<double>() > 0) << what;
  }
  EXPECT_EQ(slurp(dir + "/heat.png"), slurp(dir + "/compare_heat.png")) << "the same heatmap image";

  // The CSV says what the points were.
  std::vector<std::vector<std::string>> csv = read_csv(slurp(dir + "/lm.csv"));
  ASSERT_EQ(csv.size(), 5u);
  std::map<std::string, size_t> col;
  for (size_t c = 0; c < csv[0].size(); ++c) col[csv[0][c]] = c;
  for (size_t i = 1; i < csv.size(); ++i) {
    EXPECT_EQ(csv[i][col["points"]], "texels");
    EXPECT_EQ(csv[i][col["texels"]], "32");
  }
  EXPECT_EQ(xml_problem(slurp(dir + "/lm.svg")), "");
}

TEST_F(SweepCli, LightmapBadInputFailsAsBakeDoesAndWritesNothing) {
  std::string mesh = dir + "/box.obj";
  aobox::test::write_obj(mesh, aobox::test::box({0, 0, 0}, {1, 1, 1}));  // no UVs
  CliRun bake = run("bake " + mesh + " --texels 16 -o " + dir + "/box.exr");
  CliRun sweep = run("sweep " + mesh + " --texels 16 --quick -o " + dir + "/x --cache-dir " + cache);
  EXPECT_EQ(bake.exit_code, 3) << bake.err;
  EXPECT_EQ(sweep.exit_code, 3) << sweep.err;
  EXPECT_EQ(sweep.err, bake.err);
  EXPECT_EQ(std::count(sweep.err.begin(), sweep.err.end(), '\n'), 1) << sweep.err;
  EXPECT_NE(sweep.err.find("--unwrap"), std::string::npos) << sweep.err;
  EXPECT_EQ(sweep.out, "");
  auto nothing_written = [&] {
    return !exists(dir + "/x.csv") && !exists(dir + "/x.json") && !exists(dir + "/x.svg") && !exists(dir + "/x.png");
  };
  EXPECT_TRUE(nothing_written());
  // Usage errors, before anything is baked or written: the one error line
  // and the usage hint every usage error ends with (README, exit codes).
  for (const std::string& args : {std::string("--texels 0"), std::string("--texels 16 --uv-set 1"),
                                  std::string("--heatmap " + dir + "/x.png"),  // no --texels
                                  std::string("--texels 32 --unwrap --heatmap " + dir + "/x.ply"),
                                  std::string("--texels 32 --unwrap --heatmap-run default"),
                                  std::string("--texels 32 --unwrap --heatmap " + dir + "/x.png --heatmap-run nosuch")}) {
    CliRun bad = run("sweep " + mesh + " --quick -o " + dir + "/x --cache-dir " + cache + " " + args);
    EXPECT_EQ(bad.exit_code, 1) << args << ": " << bad.err;
    EXPECT_EQ(bad.err.rfind("aobox error: ", 0), 0u) << args << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 2) << args << ": " << bad.err;
    EXPECT_NE(bad.err.find("\nSee 'aobox --help'.\n"), std::string::npos) << args << ": " << bad.err;
    EXPECT_TRUE(nothing_written()) << args;
  }
  // With --unwrap the same mesh sweeps.
  CliRun unwrapped = run("sweep " + mesh + " --texels 32 --unwrap --quick --ref-rays 256 --subset 0 --threads 2 -o " +
                         dir + "/u --format json --cache-dir " + cache);
  ASSERT_EQ(unwrapped.exit_code, 0) << unwrapped.err;
  nlohmann::json j = nlohmann::json::parse(unwrapped.out);
  EXPECT_EQ(j["lightmap"]["unwrap"], true);
  EXPECT_EQ(j["lightmap"]["unwrap_charts"], 6);
}


}  // namespace
