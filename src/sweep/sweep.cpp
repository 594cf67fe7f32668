#include "sweep/sweep.h"

#include <fmt/core.h>
#include <fmt/format.h>
#include <time.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <limits>

#include "bake/prepare_input.h"
#include "cache/cache_option_table.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/path.h"
#include "core/sampling.h"
#include "core/timer.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "mesh/unit_frame.h"
#include "points/sample_points.h"
#include "reference/monte_carlo.h"
#include "sweep/reference_cache.h"
#include "tracing/scene.h"

namespace aobox {

namespace {

// `bake --rays` accepts 1 .. 2^20; a sweep takes the same range.
constexpr uint32_t kMaxRaysPerPoint = 1u << 20;
// More repeats than this is a mistake: 100 bakes of one configuration.
constexpr int kMaxRepeats = 100;

double process_cpu_seconds() {
  timespec ts{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return double(ts.tv_sec) + 1e-9 * double(ts.tv_nsec);
}

std::string hex16(uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The mesh's stem with every character but letters, digits, '-' and '_'
// replaced by '_', for a file name in the reference cache.
std::string safe_stem(const std::string& path) {
  std::string safe;
  for (char c : split_path(path).stem)
    safe += (std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_') ? c : '_';
  return safe.empty() ? "mesh" : safe;
}

// A seeded random subset of [0, n): partial Fisher-Yates with swaps drawn by
// hashing (seed, step), so it is the same on every machine; sorted.
std::vector<uint32_t> seeded_subset(size_t n, size_t size, uint64_t seed) {
  std::vector<uint32_t> all(n);
  for (size_t i = 0; i < n; ++i) all[i] = uint32_t(i);
  if (size == 0 || size >= n) return all;
  for (size_t i = 0; i < size; ++i) {
    size_t j = i + size_t(hash_combine(seed, i) % uint64_t(n - i));
    std::swap(all[i], all[j]);
  }
  all.resize(size);
  std::sort(all.begin(), all.end());
  return all;
}

std::string format_float(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

void check_rays(uint32_t rays, const char* what) {
  if (rays < 1 || rays > kMaxRaysPerPoint)
    throw Error(ErrorCode::usage,
                std::string(what) + " must be 1 .. 1048576 rays per point, got " + std::to_string(rays));
}

ProgressCallback labelled(const ProgressCallback& progress, const std::string& label) {
  if (!progress) return {};
  return [progress, label](const std::string& phase, size_t done, size_t total) {
    progress(label + " " + phase, done, total);
  };
}

// What a sweep bakes (points) and what it scores (units): vertex sweeps
// score every point; lightmap sweeps score covered texels, each the mean of
// its samples, texels inside geometry filled from their neighbours, as the
// bake writes them and `aobox compare` reads them (see sweep.h).
struct SweepSamples {
  const PreparedInput& in;
  const bool texels;
  const LightmapSamples& lightmap;  // lightmap sweeps

  explicit SweepSamples(const PreparedInput& prepared)
      : in(prepared), texels(prepared.texels), lightmap(prepared.lightmap_samples) {}
  const TracedScene& scene() const { return in.scene(); }
  const SamplePoints& points() const { return in.points(); }
  size_t units() const { return texels ? lightmap.texels.texels.size() : in.points().size(); }
  size_t samples_per_unit() const { return texels ? lightmap.texels.samples_per_texel() : 1; }

  // One value per unit from one value per point (of `of`, the lightmap's samples by default).
  std::vector<float> unit_values(std::vector<float> point_values, const LightmapSamples* of = nullptr) const {
    if (!texels) return point_values;
    Lightmap map = lightmap_from_samples(of ? *of : lightmap, point_values);
    fill_marked_texels(map);
    std::vector<float> out(units());
    for (size_t g = 0; g < out.size(); ++g) out[g] = map.value[lightmap.texels.texels[g]];
    return out;
  }

  // The scored units: a seeded subset of `size` (0 = every unit). Of a
  // lightmap, a subset is drawn from the baked texels only (sweep.h).
  std::vector<uint32_t> subset(size_t size, uint64_t seed) const {
    if (!texels || size == 0) return seeded_subset(units(), size, seed);
    std::vector<uint32_t> baked;
    for (size_t g = 0; g < units(); ++g)
      if (!lightmap.inside[g]) baked.push_back(uint32_t(g));
    std::vector<uint32_t> picked = seeded_subset(baked.size(), size, seed);
    for (uint32_t& i : picked) i = baked[i];
    return picked;
  }

  // The points of baked units (every sample of each, in order). A unit
  // inside geometry has none, so `units` must not list one.
  std::vector<uint32_t> points_of(const std::vector<uint32_t>& units) const {
    if (!texels) return units;
    const std::vector<uint32_t>& first = lightmap.first_sample;
    std::vector<uint32_t> out;
    out.reserve(units.size() * samples_per_unit());
    for (uint32_t g : units)
      for (size_t k = 0; k < samples_per_unit(); ++k) out.push_back(first[g] + uint32_t(k));
    return out;
  }
};

}  // namespace

std::vector<SweepCacheConfig> default_sweep_cache_configs(bool variations) {
  std::vector<SweepCacheConfig> configs;
  for (const char* name : {"fast", "default", "accurate"}) configs.push_back({name, "presets", cache_preset(name)});
  if (!variations) return configs;
  const CacheOptions base = cache_preset("default");
  for (float k : {4.0f, 8.0f, 32.0f}) {
    SweepCacheConfig c{"k=" + std::to_string(int(k)), "box_size", base};
    c.options.box_size = k;
    configs.push_back(c);
  }
  for (int r : {4, 8, 12, 16}) {
    SweepCacheConfig c{"R=" + std::to_string(r), "buffer_resolution", base};
    c.options.buffer_resolution = r;
    configs.push_back(c);
  }
  for (int rays : {1, 4}) {
    SweepCacheConfig c{"cell_rays=" + std::to_string(rays), "buffer_cell_rays", base};
    c.options.buffer_cell_rays = rays;
    configs.push_back(c);
  }
  return configs;
}

SweepCacheConfig parse_sweep_cache_config(const std::string& spec) {
  auto bad = [&](const std::string& why) { return Error(ErrorCode::usage, "--cache '" + spec + "': " + why); };
  std::vector<std::pair<std::string, std::string>> pairs;
  size_t start = 0;
  while (start <= spec.size()) {
    size_t comma = spec.find(',', start);
    std::string item = spec.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw bad("expected name=value, got '" + item + "'");
    pairs.emplace_back(item.substr(0, eq), item.substr(eq + 1));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  SweepCacheConfig c{spec, "custom", cache_preset("default")};
  for (const auto& [name, value] : pairs)
    if (name == "quality") {
      if (value != "fast" && value != "default" && value != "accurate")
        throw bad("quality is fast, default or accurate");
      c.options = cache_preset(value);
    }
  auto number = [&](const std::string& name, const std::string& value, double lo, double hi) {
    char* end = nullptr;
    double v = std::strtod(value.c_str(), &end);
    if (end != value.c_str() + value.size() || !(v >= lo && v <= hi))
      throw bad(fmt::format("{} must be a number in {:g} .. {:g}, got '{}'", name, lo, hi, value));
    return v;
  };
  // Names and ranges: the cache's option table (cache/cache_option_table.h).
  for (const auto& [name, value] : pairs) {
    if (name == "quality") continue;
    const CacheOptionSpec* spec = find_cache_option(name);
    if (!spec) throw bad("unknown name '" + name + "' (quality, " + cache_option_aliases() + ")");
    double v = number(name, value, spec->min, spec->max);
    if (spec->integer && v != std::round(v)) throw bad(fmt::format("{} must be a whole number, got '{}'", name, value));
    spec->set(c.options, v);
  }

  return c;
}

std::vector<uint32_t> default_sweep_mc_rays(bool quick) {
  if (quick) return {8, 32, 128};
  return {8, 16, 32, 64, 128, 256};
}

std::string reference_key_description(const SweepOptions& o, uint64_t mesh_hash) {
  std::string d;
  d += "aobox sweep reference\n";
  d += std::string("aobox ") + AOBOX_VERSION + "\n";
  d += "mesh " + hex16(mesh_hash) + "\n";
  d += "subdivide levels=" + std::to_string(o.subdivision.levels);
  if (o.subdivision.levels > 0)
    d += std::string(" scheme=") + to_string(o.subdivision.scheme) + " boundary=" + to_string(o.subdivision.boundary) +
         " limit=" + (o.subdivision.limit ? "1" : "0");
  d += "\n";
  d += "distance " + (std::isfinite(o.distance.value) ? format_float(o.distance.value) : std::string("inf")) +
       (o.distance.fraction_of_diagonal ? " of-diagonal" : " world") + "\n";
  d += "reference rays=" + std::to_string(o.reference_rays) + " seed=" + std::to_string(o.reference_seed) + "\n";
  d += "subset size=" + std::to_string(o.subset_size) + " seed=" + std::to_string(o.subset_seed) + "\n";
  // Written only for lightmaps, so the keys of vertex references stay as they were.
  const LightmapOptions& l = o.lightmap;
  if (l.texels > 0)
    d += "lightmap texels=" + std::to_string(l.texels) + " supersample=" + std::to_string(l.supersample) +
         " normals=" + to_string(l.normals) + " uv_set=" + std::to_string(l.uv_set) +
         " unwrap=" + (l.unwrap ? "1" : "0") + " inside_rays=" + std::to_string(l.inside_rays) + "\n";
  return d;
}

SweepResult run_sweep(const SweepOptions& options) {
  if (options.mc_rays.empty() && options.cache_configs.empty())
    throw Error(ErrorCode::usage, "a sweep needs at least one Monte Carlo ray count or cache configuration");
  check_rays(options.reference_rays, "--ref-rays");
  for (uint32_t k : options.mc_rays) check_rays(k, "--mc-rays");
  if (options.repeats < 1 || options.repeats > kMaxRepeats)
    throw Error(ErrorCode::usage, "--repeat must be 1 .. 100, got " + std::to_string(options.repeats));
  if (options.lightmap.texels > 0) check_lightmap_options(options.lightmap);
  if (!options.heatmap_run.empty()) {
    std::vector<std::string> labels;
    for (uint32_t k : options.mc_rays) labels.push_back("K=" + std::to_string(k));
    for (const SweepCacheConfig& c : options.cache_configs) labels.push_back(c.label);
    if (std::find(labels.begin(), labels.end(), options.heatmap_run) == labels.end())
      throw Error(ErrorCode::usage, fmt::format("--heatmap-run '{}' is not one of this sweep's runs ({})",
                                                options.heatmap_run, fmt::join(labels, ", ")));
  }

  ThreadLimit limit(options.threads);
  SweepResult r;
  r.options = options;
  r.options.progress = {};
  r.options.log = {};
  auto log = [&](const std::string& line) {
    if (options.log) options.log(line);
  };
  r.mesh_path = options.mesh_path;
  r.threads = limit.threads();
  r.hardware_threads = hardware_threads();
  r.subdivide_levels = options.subdivision.levels;

  // Load (and subdivide) once, build once.
  const PreparedInput in = prepare_input({options.mesh_path, options.subdivision, options.lightmap});
  const SweepSamples samples(in);
  const UnitFrame& unit = in.unit;
  r.load_seconds = in.seconds.load;
  r.subdivide_seconds = in.seconds.subdivide;
  r.build_seconds = in.seconds.build;
  r.vertices = in.check.vertices;
  r.faces = in.check.faces;
  r.triangles = in.check.triangles;
  r.diagonal = unit.to_file(in.check.bounds.diagonal());
  const double unit_distance = options.distance.resolve(in.check.bounds.diagonal(), unit);
  r.max_distance = unit.to_file(unit_distance);
  if (samples.texels) {
    r.lightmap = in.lightmap;
    r.inside_rays_traced = samples.lightmap.texels.stats.inside_rays_traced;
  }
  Stopwatch clock;
  // Cache runs of a lightmap bake the samples `bake --method cache` builds:
  // without the inside test, which their bake runs on the texels it computes.
  LightmapSamples lazy_lightmap;
  double lazy_build_seconds = -1;
  if (samples.texels && !options.cache_configs.empty()) {
    LightmapStats lazy_stats;
    lazy_lightmap = build_lightmap_samples(in.mesh, in.normals, options.lightmap, lazy_stats, true);
    lazy_build_seconds = clock.seconds();
  }
  clock.restart();
  const TracedScene& scene = samples.scene();
  const SamplePoints& points = samples.points();
  r.points = points.size();
  r.units = samples.units();
  const float max_distance = float(unit_distance);
  if (samples.texels)
    log(fmt::format("{}: {} samples of {} covered texels ({} inside geometry, not baked), {} triangles; load {:.3f} "
                    "s, subdivide {:.3f} s, build {:.3f} s (texels {:.3f} s, inside test {:.3f} s)",
                    r.mesh_path, r.points, r.units, r.lightmap.texels.inside_texels, r.triangles, r.load_seconds,
                    r.subdivide_seconds, r.build_seconds, r.lightmap.seconds_texels, r.lightmap.seconds_inside));
  else
    log(fmt::format("{}: {} points, {} triangles; load {:.3f} s, subdivide {:.3f} s, build {:.3f} s", r.mesh_path,
                    r.points, r.triangles, r.load_seconds, r.subdivide_seconds, r.build_seconds));

  // The reference: from the cache, else baked (and stored).
  std::string description;
  if (options.use_reference_cache) {
    std::string folder = options.cache_dir.empty() ? default_reference_cache_dir() : options.cache_dir;
    if (folder.empty()) {
      r.warnings.push_back("no reference cache: neither XDG_CACHE_HOME nor HOME is set (use --cache-dir)");
    } else {
      description = reference_key_description(options, hash_file_content(options.mesh_path));
      r.reference_key = hex16(hash_text(description));
      r.reference_path = folder + "/reference-" + safe_stem(options.mesh_path) + "-" + r.reference_key + ".bin";
      CachedReference cached;
      std::string problem;
      if (read_cached_reference(r.reference_path, description, r.units, cached, &problem)) {
        r.reference_cached = true;
        r.subset = std::move(cached.subset);
        r.reference = std::move(cached.values);
        r.reference_seconds = cached.bake_seconds;
        r.reference_threads = cached.threads;
      } else if (!problem.empty()) {
        r.warnings.push_back(r.reference_path + ": " + problem + "; baking the reference again");
      }
    }
  }
  if (!r.reference_cached) {
    r.subset = samples.subset(options.subset_size, options.subset_seed);
    MonteCarloOptions ref;
    ref.rays = options.reference_rays;
    ref.seed = options.reference_seed;
    ref.max_distance = max_distance;
    ProgressCallback progress = labelled(options.progress, "reference");
    clock.restart();
    if (r.subset.size() == r.units) {
      // Every unit, texels inside geometry too: those need the whole image.
      r.reference = samples.unit_values(bake_monte_carlo(scene, scene.frame(), points, ref, progress));
    } else {
      std::vector<uint32_t> subset_points = samples.points_of(r.subset);
      std::vector<float> values =
          bake_monte_carlo(scene, scene.frame(), points, ref, progress, nullptr, &subset_points);
      const size_t K = samples.samples_per_unit();  // a texel's value is the mean of its samples
      r.reference.assign(r.subset.size(), 0.0f);
      for (size_t i = 0; i < r.subset.size(); ++i) {
        double sum = 0;
        for (size_t k = 0; k < K; ++k) sum += values[i * K + k];
        r.reference[i] = float(sum / double(K));
      }
    }
    r.reference_seconds = clock.seconds();
    r.reference_threads = r.threads;
    if (!r.reference_path.empty()) {
      try {
        write_cached_reference(r.reference_path, description,
                               {r.units, r.subset, r.reference, r.reference_seconds, r.reference_threads});
      } catch (const Error& e) {
        r.warnings.push_back(std::string("reference not cached: ") + e.what());
        r.reference_path.clear();
      }
    }
  }
  if (samples.texels)
    for (uint32_t g : r.subset) r.scored_texels.push_back(samples.lightmap.texels.texels[g]);
  const char* unit_name = samples.texels ? "texels" : "points";
  if (r.reference_cached)
    log(fmt::format("reference read from {} ({} {})", r.reference_path, r.subset.size(), unit_name));
  else
    log(fmt::format("reference: {} rays on {} {}, {:.3f} s", options.reference_rays, r.subset.size(), unit_name,
                    r.reference_seconds));
  uint32_t largest_k = 0;
  for (uint32_t k : options.mc_rays) largest_k = std::max(largest_k, k);
  // See the header: below 8x the largest K the reference's own noise adds
  // more than 6% to that run's RMSE.
  if (largest_k > 0 && uint64_t(options.reference_rays) < 8ull * largest_k)
    r.warnings.push_back("the reference has " + std::to_string(options.reference_rays) +
                         " rays per point, less than 8x the largest K (" + std::to_string(largest_k) +
                         "): its own noise inflates the measured RMSE of the best runs");

  std::vector<float> scored(r.subset.size());
  auto score = [&](std::vector<float> values, SweepRun& run, const LightmapSamples* of) {
    std::vector<float> units = samples.unit_values(std::move(values), of);
    for (size_t i = 0; i < r.subset.size(); ++i) scored[i] = units[r.subset[i]];
    run.metrics = compute_error_metrics(r.reference, scored, {}, options.metrics);
    if (run.metrics.count > 0)  // a vertex, or an image texel as `aobox compare` gives it
      run.metrics.max_abs_index =
          samples.texels ? r.scored_texels[run.metrics.max_abs_index] : r.subset[run.metrics.max_abs_index];
    if (run.label == options.heatmap_run) r.heatmap_values = scored;
  };
  // Bakes `repeats` times (deterministic output), keeps the fastest.
  auto timed = [&](SweepRun& run, const std::function<std::vector<float>()>& bake,
                   const LightmapSamples* of = nullptr) {
    std::vector<float> values;
    run.bake_seconds = std::numeric_limits<double>::infinity();
    for (int i = 0; i < options.repeats; ++i) {
      double cpu = process_cpu_seconds();
      Stopwatch watch;
      values = bake();
      double wall = watch.seconds();
      cpu = process_cpu_seconds() - cpu;
      if (wall < run.bake_seconds) {
        run.bake_seconds = wall;
        run.bake_cpu_seconds = cpu;
      }
    }
    score(std::move(values), run, of);
    log(fmt::format("{} {}: bake {:.3f} s, RMSE {:.5f}", run.method, run.label, run.bake_seconds, run.metrics.rmse));
  };

  std::vector<uint32_t> ks = options.mc_rays;
  std::sort(ks.begin(), ks.end());
  ks.erase(std::unique(ks.begin(), ks.end()), ks.end());
  for (uint32_t k : ks) {
    SweepRun run;
    run.method = "mc";
    run.label = "K=" + std::to_string(k);
    run.family = "mc";
    run.rays_per_point = k;
    MonteCarloOptions mc;
    mc.rays = k;
    mc.seed = options.seed;
    mc.max_distance = max_distance;
    ProgressCallback progress = labelled(options.progress, "mc " + run.label);
    MonteCarloStats stats;
    timed(run, [&] {
      stats = {};
      return bake_monte_carlo(scene, scene.frame(), points, mc, progress, &stats);
    });
    run.rays_traced = stats.rays_traced;
    run.method_stats["points_without_normal"] = double(stats.points_without_normal);
    r.runs.push_back(std::move(run));
  }
  for (const SweepCacheConfig& config : options.cache_configs) {
    SweepRun run;
    run.method = "cache";
    run.label = config.label;
    run.family = config.family;
    run.cache = config.options;
    run.cache.seed = options.seed;
    run.cache.max_distance = max_distance;
    ProgressCallback progress = labelled(options.progress, "cache " + run.label);
    CacheStats stats;
    if (samples.texels) {
      LightmapSamples& lazy = lazy_lightmap;
      run.build_seconds = lazy_build_seconds;
      timed(
          run,
          [&] {
            stats = {};
            std::fill(lazy.inside.begin(), lazy.inside.end(), uint8_t(0));  // each bake tests afresh
            return bake_lightmap_cache(lazy, run.cache, progress, &stats);
          },
          &lazy);
    } else {
      timed(run, [&] {
        stats = {};
        return bake_cache(scene, points, run.cache, progress, &stats);
      });
    }
    run.rays_traced = stats.rays_total();
    run.method_stats = stats.as_map();
    double n = std::max<double>(1.0, double(points.size()));
    log(fmt::format(
        "  rays per point: buffer {:.1f}, near {:.1f}, segment {:.1f}, fallback {:.1f}; boxes {}, buffers {} "
        "({} inside), cells {:.1f}% of possible; near field empty {:.1f}%, shared {:.1f}%, fallback points {}",
        double(stats.rays_buffer) / n, double(stats.rays_near) / n, double(stats.rays_segment) / n,
        double(stats.rays_fallback) / n, stats.boxes, stats.buffers, stats.buffers_inside,
        100.0 * double(stats.cells_traced) / std::max<double>(1.0, double(stats.cells_possible)),
        100.0 * double(stats.points_near_empty) / n, 100.0 * double(stats.points_near_shared) / n,
        stats.points_fallback));
    std::string phases;
    for (const auto& [phase, seconds] : stats.phase_seconds())
      phases += fmt::format("{}{} {:.3f}", phases.empty() ? "" : ", ", phase, seconds);
    log("  seconds: " + phases);
    r.runs.push_back(std::move(run));
  }
  return r;
}

std::vector<SweepSpeedup> sweep_speedups(const SweepResult& result) {
  std::vector<CostRmsePoint> by_time, by_rays;
  for (const SweepRun& run : result.runs)
    if (run.method == "mc") {
      by_time.push_back({run.bake_seconds, run.metrics.rmse});
      by_rays.push_back({double(run.rays_per_point), run.metrics.rmse});
    }
  std::vector<SweepSpeedup> out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (size_t i = 0; i < result.runs.size(); ++i) {
    const SweepRun& run = result.runs[i];
    if (run.method != "cache") continue;
    SweepSpeedup s;
    s.run = i;
    s.mc_bake = cost_at_equal_rmse(by_time, run.metrics.rmse);
    EqualErrorCost rays = cost_at_equal_rmse(by_rays, run.metrics.rmse);
    s.mc_rays_per_point = rays.kind == EqualErrorKind::outside ? nan : rays.cost;
    if (s.mc_bake.kind == EqualErrorKind::outside) {
      s.mc_whole_seconds = s.speedup_bake = s.speedup_whole = nan;
    } else {
      s.mc_whole_seconds = result.prepare_seconds() + s.mc_bake.cost;
      s.speedup_bake = run.bake_seconds > 0 ? s.mc_bake.cost / run.bake_seconds : nan;
      s.speedup_whole = s.mc_whole_seconds / result.whole_seconds(run);
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace aobox
