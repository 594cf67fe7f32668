#include "sweep/sweep_report.h"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>

namespace aobox {

namespace {

// Shortest round-trip form (fmt's default for doubles); "" when not finite.
std::string num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(); }

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

const SweepSpeedup* speedup_of(const std::vector<SweepSpeedup>& speedups, size_t run) {
  for (const SweepSpeedup& s : speedups)
    if (s.run == run) return &s;
  return nullptr;
}

std::string distance_text(const SweepResult& r) {
  if (!std::isfinite(r.max_distance)) return "unbounded distance";
  if (r.options.distance.fraction_of_diagonal)
    return fmt::format("distance {:g}% of the diagonal = {:.4g}", 100.0 * r.options.distance.value, r.max_distance);
  return fmt::format("distance {:.4g}", r.max_distance);
}

std::string subdivided_text(const SweepResult& r) {
  return r.subdivide_levels > 0 ? fmt::format(", subdivided {} levels", r.subdivide_levels) : "";
}

// `paths`: name the cache file (not in published docs: it is a local path).
std::string reference_text(const SweepResult& r, bool paths = true) {
  const char* units = r.texels() ? "covered texels" : "points";
  std::string s = fmt::format("reference: Monte Carlo, {} rays per point on {}", r.options.reference_rays,
                              r.subset.size() == r.units
                                  ? fmt::format("all {} {}", r.units, units)
                                  : fmt::format("{} of {} {} (seeded subset{})", r.subset.size(), r.units, units,
                                                r.texels() ? " of the baked texels" : ""));
  if (!paths)
    s += fmt::format(", baked in {:.2f} s on {} threads", r.reference_seconds, r.reference_threads);
  else if (r.reference_cached)
    s += fmt::format(", read from the cache (baked in {:.2f} s on {} threads): {}", r.reference_seconds,
                     r.reference_threads, r.reference_path);
  else
    s += fmt::format(", baked in {:.2f} s{}", r.reference_seconds,
                     r.reference_path.empty() ? std::string(" (not cached)") : ", cached in " + r.reference_path);
  return s;
}

std::string times(double v) { return std::isfinite(v) ? fmt::format("{:.2f}x", v) : std::string("-"); }

// "~25", "~420 (extrapolated)", or the honest "outside".
std::string equal_k_text(const SweepSpeedup& s) {
  if (s.mc_bake.kind == EqualErrorKind::outside) return "outside";
  return fmt::format("~{:.0f}{}", s.mc_rays_per_point, s.mc_bake.kind == EqualErrorKind::extrapolated ? "*" : "");
}

// The Monte Carlo range the speed-ups refer to, for the "outside" notes.
std::string mc_range_text(const SweepResult& r) {
  double lo = INFINITY, hi = 0;
  for (const SweepRun& run : r.runs)
    if (run.method == "mc") {
      lo = std::min(lo, run.metrics.rmse);
      hi = std::max(hi, run.metrics.rmse);
    }
  if (!(hi > 0)) return "no Monte Carlo runs";
  return fmt::format(
      "Monte Carlo RMSE {:.4f} .. {:.4f}; extrapolated (*) up to a factor {:g} beyond, along the end slope of the "
      "curve",
      lo, hi, kDefaultMaxRmseExtrapolation);
}

}  // namespace

const std::vector<std::string>& sweep_csv_columns() {
  static const std::vector<std::string> columns = {"method",
                                                   "label",
                                                   "family",
                                                   "rays_per_point",
                                                   "box_size",
                                                   "buffer_resolution",
                                                   "buffer_cell_rays",
                                                   "bake_seconds",
                                                   "bake_cpu_seconds",
                                                   "whole_seconds",
                                                   "rays_traced",
                                                   "rays_traced_per_point",
                                                   "count",
                                                   "rmse",
                                                   "mae",
                                                   "mean_signed",
                                                   "p95_abs",
                                                   "p99_abs",
                                                   "max_abs",
                                                   "max_abs_point",
                                                   "threshold",
                                                   "over_threshold",
                                                   "over_threshold_fraction",
                                                   "equal_rmse",
                                                   "mc_rays_at_equal_rmse",
                                                   "mc_bake_seconds_at_equal_rmse",
                                                   "mc_whole_seconds_at_equal_rmse",
                                                   "speedup_bake",
                                                   "speedup_whole",
                                                   "points",
                                                   "texels"};
  return columns;
}

std::string sweep_csv(const SweepResult& r) {
  std::string out;
  for (size_t i = 0; i < sweep_csv_columns().size(); ++i) out += (i ? "," : "") + sweep_csv_columns()[i];
  out += "\n";
  std::vector<SweepSpeedup> speedups = sweep_speedups(r);
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const SweepRun& run = r.runs[i];
    const ErrorMetrics& m = run.metrics;
    bool cache = run.method == "cache";
    std::vector<std::string> f = {csv_field(run.method),
                                  csv_field(run.label),
                                  csv_field(run.family),
                                  cache ? "" : std::to_string(run.rays_per_point),
                                  cache ? num(run.cache.box_size) : "",
                                  cache ? std::to_string(run.cache.buffer_resolution) : "",
                                  cache ? std::to_string(run.cache.buffer_cell_rays) : "",
                                  num(run.bake_seconds),
                                  num(run.bake_cpu_seconds),
                                  num(r.whole_seconds(run)),
                                  std::to_string(run.rays_traced),
                                  num(r.points ? double(run.rays_traced) / double(r.points) : 0.0),
                                  std::to_string(m.count),
                                  num(m.rmse),
                                  num(m.mae),
                                  num(m.mean_signed),
                                  num(m.p95_abs),
                                  num(m.p99_abs),
                                  num(m.max_abs),
                                  std::to_string(m.max_abs_index),
                                  num(m.threshold),
                                  std::to_string(m.over_threshold),
                                  num(m.over_threshold_fraction())};
    const SweepSpeedup* s = speedup_of(speedups, i);
    if (s) {
      f.push_back(to_string(s->mc_bake.kind));
      f.push_back(num(s->mc_rays_per_point));
      f.push_back(num(s->mc_bake.cost));
      f.push_back(num(s->mc_whole_seconds));
      f.push_back(num(s->speedup_bake));
      f.push_back(num(s->speedup_whole));
    } else {
      f.insert(f.end(), 6, "");
    }
    f.push_back(r.texels() ? "texels" : "vertices");
    f.push_back(r.texels() ? std::to_string(r.options.lightmap.texels) : "");
    for (size_t c = 0; c < f.size(); ++c) out += (c ? "," : "") + f[c];
    out += "\n";
  }
  return out;
}

std::string sweep_points_text(const SweepResult& r) {
  if (!r.texels())
    return fmt::format("{} points ({} vertices, {} triangles{})", r.points, r.vertices, r.triangles,
                       subdivided_text(r));
  const int n = r.options.lightmap.texels;
  return fmt::format("{} covered texels of a {} x {} lightmap ({} inside geometry, filled; {} samples baked; {} "
                     "triangles{}{})",
                     r.units, n, n, r.lightmap.texels.inside_texels, r.points, r.triangles, subdivided_text(r),
                     r.options.lightmap.unwrap ? ", --unwrap" : "");
}

std::string sweep_text(const SweepResult& r) {
  std::string out;
  out += fmt::format("aobox sweep: {}: {}, {}, {} threads\n", r.mesh_path, sweep_points_text(r), distance_text(r),
                     r.threads);
  out += fmt::format("phases: load {:.3f} s{}, build {:.3f} s{}; whole process = load + build + bake\n",
                     r.load_seconds,
                     r.subdivide_levels > 0 ? fmt::format(", subdivide {:.3f} s", r.subdivide_seconds) : "",
                     r.build_seconds,
                     r.texels() ? fmt::format(" (texels {:.3f} s, inside test {:.3f} s)", r.lightmap.seconds_texels,
                                              r.lightmap.seconds_inside)
                                : "");
  out += reference_text(r) + "\n\n";
  size_t w = 9;  // the config column: "accurate" and a space at least
  for (const SweepRun& run : r.runs) w = std::max(w, run.label.size() + 1);
  out += fmt::format("{:<6} {:<{}} {:>9} {:>9} {:>8} {:>8} {:>8} {:>9} {:>8} {:>8} {:>8} {:>7}\n", "method", "config",
                     w, "bake s", "whole s", "rays/pt", "RMSE", "MAE", "mean err", "p95|e|", "p99|e|", "max|e|",
                     fmt::format(">{:g}", r.options.metrics.threshold));
  for (const SweepRun& run : r.runs) {
    const ErrorMetrics& m = run.metrics;
    out += fmt::format(
        "{:<6} {:<{}} {:>9.4f} {:>9.4f} {:>8.1f} {:>8.5f} {:>8.5f} {:>+9.5f} {:>8.5f} {:>8.5f} {:>8.5f} {:>6.2f}%\n",
        run.method, run.label, w, run.bake_seconds, r.whole_seconds(run),
        r.points ? double(run.rays_traced) / double(r.points) : 0.0, m.rmse, m.mae, m.mean_signed, m.p95_abs, m.p99_abs,
        m.max_abs, 100.0 * m.over_threshold_fraction());
  }
  std::vector<SweepSpeedup> speedups = sweep_speedups(r);
  if (!speedups.empty()) {
    out += "\nspeed-up at equal RMSE (Monte Carlo bake time at the cache's RMSE, log-log between its K):\n";
    out += fmt::format("{:<{}} {:>8} {:>9} {:>10} {:>10} {:>10} {:>11}\n", "config", w, "RMSE", "MC K", "MC bake s",
                       "bake s", "x bake", "x whole");
    for (const SweepSpeedup& s : speedups) {
      const SweepRun& run = r.runs[s.run];
      if (s.mc_bake.kind == EqualErrorKind::outside) {
        out += fmt::format("{:<{}} {:>8.5f}   outside the Monte Carlo range\n", run.label, w, run.metrics.rmse);
        continue;
      }
      out +=
          fmt::format("{:<{}} {:>8.5f} {:>9} {:>10.4f} {:>10.4f} {:>10} {:>11}\n", run.label, w, run.metrics.rmse,
                      equal_k_text(s), s.mc_bake.cost, run.bake_seconds, times(s.speedup_bake), times(s.speedup_whole));
    }
    out += "(" + mc_range_text(r) + ")\n";
  }
  for (const std::string& w : r.warnings) out += "warning: " + w + "\n";
  return out;
}

std::string sweep_markdown(const SweepResult& r, const std::string& plot_link) {
  std::string out;
  out += fmt::format("{}, {}, {} threads. Load {:.3f} s{}, build {:.3f} s{}. {}.\n\n", sweep_points_text(r),
                     distance_text(r), r.threads, r.load_seconds,
                     r.subdivide_levels > 0 ? fmt::format(", subdivide {:.3f} s", r.subdivide_seconds) : "",
                     r.build_seconds,
                     r.texels() ? fmt::format(" (texels {:.3f} s, inside test {:.3f} s)", r.lightmap.seconds_texels,
                                              r.lightmap.seconds_inside)
                                : "",
                     "R" + reference_text(r, false).substr(1));
  out += fmt::format(
      "| method | config | bake s | whole s | rays/pt | RMSE | MAE | mean err | p95 \\|e\\| | p99 \\|e\\| | max "
      "\\|e\\| "
      "| > {:g} |\n",
      r.options.metrics.threshold);
  out += "|---|---|--:|--:|--:|--:|--:|--:|--:|--:|--:|--:|\n";
  for (const SweepRun& run : r.runs) {
    const ErrorMetrics& m = run.metrics;
    out += fmt::format(
        "| {} | {} | {:.4f} | {:.4f} | {:.1f} | {:.5f} | {:.5f} | {:+.5f} | {:.5f} | {:.5f} | {:.5f} | "
        "{:.2f}% |\n",
        run.method, run.label, run.bake_seconds, r.whole_seconds(run),
        r.points ? double(run.rays_traced) / double(r.points) : 0.0, m.rmse, m.mae, m.mean_signed, m.p95_abs, m.p99_abs,
        m.max_abs, 100.0 * m.over_threshold_fraction());
  }
  std::vector<SweepSpeedup> speedups = sweep_speedups(r);
  if (!speedups.empty()) {
    out +=
        "\nSpeed-up of the cache at equal RMSE (Monte Carlo bake time at the same RMSE, interpolated log-log "
        "between its ray counts; * = extrapolated):\n\n";
    out +=
        "| config | RMSE | MC K at that RMSE | MC bake s | cache bake s | speed-up, bake | speed-up, whole process |\n";
    out += "|---|--:|--:|--:|--:|--:|--:|\n";
    for (const SweepSpeedup& s : speedups) {
      const SweepRun& run = r.runs[s.run];
      if (s.mc_bake.kind == EqualErrorKind::outside) {
        out += fmt::format("| {} | {:.5f} | outside the MC range | | {:.4f} | | |\n", run.label, run.metrics.rmse,
                           run.bake_seconds);
        continue;
      }
      out +=
          fmt::format("| {} | {:.5f} | {} | {:.4f} | {:.4f} | {} | {} |\n", run.label, run.metrics.rmse,
                      equal_k_text(s), s.mc_bake.cost, run.bake_seconds, times(s.speedup_bake), times(s.speedup_whole));
    }
    out += "\n" + mc_range_text(r) + ".\n";
  }
  if (!plot_link.empty()) out += "\n![RMSE against time](" + plot_link + ")\n";
  for (const std::string& w : r.warnings) out += "\nWarning: " + w + "\n";
  return out;
}

}  // namespace aobox
