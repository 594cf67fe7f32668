// Adapter: nlohmann::json for the sweep's JSON file.
#include <nlohmann/json.hpp>

#include "cache/cache_options_json.h"
#include "metrics/error_metrics_json.h"
#include "sweep/sweep_report.h"

namespace aobox {

namespace {
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

// A run's metrics. The largest error is at max_abs_point: a vertex index,
// or for lightmaps an image texel (y * N + x), also given as max_abs_texel
// [x, y] as `aobox compare` gives it.
nlohmann::json run_metrics_json(const SweepResult& r, const ErrorMetrics& m) {
  nlohmann::json j = error_metrics_json(m);
  j["max_abs_point"] = m.max_abs_index;
  if (r.texels()) {
    const size_t n = size_t(r.options.lightmap.texels);
    j["max_abs_texel"] = {m.max_abs_index % n, m.max_abs_index / n};
  }
  return j;
}

// What the texel samples were and what their build cost (null for vertex sweeps).
nlohmann::json lightmap_json(const SweepResult& r) {
  if (!r.texels()) return nullptr;
  const LightmapOptions& o = r.options.lightmap;
  const LightmapStats& l = r.lightmap;
  return {{"texels", o.texels},
          {"supersample", o.supersample},
          {"normals", to_string(o.normals)},
          {"uv_set", o.uv_set},
          {"unwrap", o.unwrap},
          {"unwrap_charts", l.unwrap.charts},
          {"covered_texels", l.texels.covered_texels},
          {"inside_texels", l.texels.inside_texels},
          {"overlapping_texels", l.texels.overlapping_texels},
          {"charts", l.texels.charts},
          {"samples", l.samples},
          {"inside_rays", o.inside_rays},
          {"inside_rays_traced", r.inside_rays_traced},
          {"scored", r.subset.size() == r.units ? "every covered texel" : "a subset of the baked texels"},
          {"seconds", {{"unwrap", l.seconds_unwrap}, {"texels", l.seconds_texels}, {"inside", l.seconds_inside}}}};
}

}  // namespace

std::string sweep_json(const SweepResult& r) {
  const SweepOptions& o = r.options;
  nlohmann::json j;
  j["aobox_version"] = AOBOX_VERSION;
  j["mesh"] = {{"path", r.mesh_path},      {"vertices", r.vertices}, {"faces", r.faces},
               {"triangles", r.triangles}, {"points", r.points},     {"units", r.units},
               {"subdivide", r.subdivide_levels}, {"diagonal", r.diagonal}};
  j["sample_points"] = r.texels() ? "texels" : "vertices";
  j["lightmap"] = lightmap_json(r);
  nlohmann::json mc_rays = nlohmann::json::array();
  for (uint32_t k : o.mc_rays) mc_rays.push_back(k);
  j["options"] = {{"max_distance_world", number_or_null(r.max_distance)},
                  {"threads", r.threads},
                  {"hardware_threads", r.hardware_threads},
                  {"seed", o.seed},
                  {"repeats", o.repeats},
                  {"mc_rays", mc_rays},
                  {"threshold", o.metrics.threshold}};
  if (o.subdivision.levels > 0)
    j["options"]["subdivision"] = {{"levels", o.subdivision.levels},
                                   {"scheme", to_string(o.subdivision.scheme)},
                                   {"boundary", to_string(o.subdivision.boundary)},
                                   {"limit", o.subdivision.limit}};
  j["reference_cached"] = r.reference_cached;
  j["reference"] = {
      {"method", "mc"},
      {"rays_per_point", o.reference_rays},
      {"seed", o.reference_seed},
      {"subset_requested", o.subset_size},
      {"subset_seed", o.subset_seed},
      {"points", r.subset.size()},
      {"cached", r.reference_cached},
      {"cache_file", r.reference_path.empty() ? nlohmann::json(nullptr) : nlohmann::json(r.reference_path)},
      {"key", r.reference_key},
      {"bake_seconds", r.reference_seconds},
      {"bake_threads", r.reference_threads}};
  j["seconds"] = {{"load", r.load_seconds},
                  {"subdivide", r.subdivide_seconds},
                  {"build", r.build_seconds},
                  {"prepare", r.prepare_seconds()}};

  std::vector<SweepSpeedup> speedups = sweep_speedups(r);
  nlohmann::json runs = nlohmann::json::array();
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const SweepRun& run = r.runs[i];
    nlohmann::json e = {{"method", run.method},
                        {"label", run.label},
                        {"family", run.family},
                        {"bake_seconds", run.bake_seconds},
                        {"bake_cpu_seconds", run.bake_cpu_seconds},
                        {"whole_seconds", r.whole_seconds(run)},
                        {"rays_traced", run.rays_traced},
                        {"rays_traced_per_point", r.points ? double(run.rays_traced) / double(r.points) : 0.0},
                        {"metrics", run_metrics_json(r, run.metrics)},
                        {"method_stats", run.method_stats}};
    if (run.method == "mc") {
      e["rays_per_point"] = run.rays_per_point;
      e["cache"] = nullptr;
    } else {
      e["rays_per_point"] = nullptr;
      e["cache"] = cache_options_json(run.cache);
    }
    e["equal_rmse"] = nullptr;
    for (const SweepSpeedup& s : speedups)
      if (s.run == i)
        e["equal_rmse"] = {{"kind", to_string(s.mc_bake.kind)},
                           {"mc_rays_per_point", number_or_null(s.mc_rays_per_point)},
                           {"mc_bake_seconds", number_or_null(s.mc_bake.cost)},
                           {"mc_whole_seconds", number_or_null(s.mc_whole_seconds)},
                           {"speedup_bake", number_or_null(s.speedup_bake)},
                           {"speedup_whole", number_or_null(s.speedup_whole)}};
    runs.push_back(std::move(e));
  }
  j["runs"] = std::move(runs);
  j["warnings"] = r.warnings;
  return j.dump(2) + "\n";
}

}  // namespace aobox
