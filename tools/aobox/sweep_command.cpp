// `aobox sweep MESH`: error against run time of the Monte Carlo baker over
// its ray counts and of the cache over its presets and parameters, against a
// cached high-ray reference; writes OUT.csv, OUT.json and OUT.svg. With
// --texels the points are a lightmap's texel samples, as `bake --texels`
// bakes them, and --heatmap draws one run's error per texel as a PNG.
#include <fmt/core.h>
#include <fmt/format.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "bake/bake_job.h"
#include "cache/cache_option_table.h"
#include "commands.h"
#include "core/error.h"
#include "core/path.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"
#include "output/heatmap_image.h"
#include "sweep/sweep.h"
#include "sweep/sweep_report.h"

namespace aobox::cli {

namespace {
// "meshes/bunny.obj" -> "bunny_sweep" (in the current folder).
std::string default_prefix(const std::string& mesh) { return split_path(mesh).stem + "_sweep"; }
// The heatmap run's error on the scored texels (sweep --heatmap).
RgbImage sweep_heatmap(const SweepResult& r, double scale) {
  const int n = r.options.lightmap.texels;
  std::vector<float> reference(size_t(n) * size_t(n), 0.0f), test = reference;
  std::vector<uint8_t> scored(reference.size(), 0);
  for (size_t i = 0; i < r.scored_texels.size(); ++i) {
    reference[r.scored_texels[i]] = r.reference[i];
    test[r.scored_texels[i]] = r.heatmap_values[i];
    scored[r.scored_texels[i]] = 1;
  }
  return lightmap_heatmap(n, n, reference.data(), test.data(), scored.data(), scale);
}
}  // namespace

void add_sweep_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    SweepOptions options;
    std::string prefix;
    std::string distance;
    int subdivide = 0;
    SubdivisionCliArgs subdivision;
    std::vector<uint32_t> mc_rays;
    std::vector<std::string> cache_specs;
    bool quick = false;
    bool no_cache = false;
    std::string format = "text";
    std::string plot_link;
    TexelCliArgs texel;
    std::string heatmap;
    std::string heatmap_run = "default";  // the default preset
    double heatmap_scale = 0;  // 0 = the threshold, as `compare`
  };
  auto args = std::make_shared<Args>();
  SweepOptions& o = args->options;
  CLI::App* cmd = app.add_subcommand(
      "sweep", "Error against time: Monte Carlo over ray counts and the cache over its settings, vs a reference");
  cmd->add_option("mesh", o.mesh_path, "Input mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("-o,--output", args->prefix,
                  "Output prefix: writes PREFIX.csv, PREFIX.json, PREFIX.svg (default: MESH_sweep)");
  cmd->add_option("--subdivide", args->subdivide, "Subdivide N levels before baking (OpenSubdiv; 0 = off)")
      ->check(CLI::Range(0, kMaxSubdivisionLevels))
      ->capture_default_str();
  add_subdivision_options(*cmd, args->subdivision);
  cmd->add_option("--distance", args->distance,
                  "Maximum occluder distance: world units, or a percentage of the bounding-box diagonal (5%)");
  add_texel_options(*cmd, o.lightmap, args->texel);
  cmd->add_option("--heatmap", args->heatmap,
                  "With --texels: write the error of one run (--heatmap-run) per scored texel as a PNG "
                  "(|error| 0 blue .. red at --heatmap-scale, black where not scored; --subset 0 scores all)");
  cmd->add_option("--heatmap-run", args->heatmap_run, "The run --heatmap shows (a label: default, fast, K=32, ...)")
      ->capture_default_str();
  cmd->add_option("--heatmap-scale", args->heatmap_scale, "|error| shown as full red (default: the threshold)")
      ->check(CLI::PositiveNumber);
  cmd->add_option("--ref-rays", o.reference_rays, "Rays per point of the Monte Carlo reference")
      ->check(CLI::Range(1u, 1u << 20))
      ->capture_default_str();
  cmd->add_option("--subset", o.subset_size, "Points scored against the reference (seeded random subset; 0 = all)")
      ->capture_default_str();
  cmd->add_option("--subset-seed", o.subset_seed, "Seed of the subset")->capture_default_str();
  cmd->add_option("--mc-rays", args->mc_rays, "Monte Carlo ray counts, comma-separated (default 8,16,32,64,128,256)")
      ->delimiter(',')
      ->check(CLI::Range(1u, 1u << 20));
  cmd->add_flag("--quick", args->quick,
                "Fewer runs: Monte Carlo at 8,32,128 (unless --mc-rays) and the three cache presets only");
  cmd->add_option("--cache", args->cache_specs,
                  "A cache configuration instead of the presets and variations, e.g. quality=fast,k=12,R=10,rho=3 "
                  "(names: quality, " + cache_option_aliases() + "); repeat for more")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  cmd->add_option("--seed", o.seed, "Seed of every Monte Carlo and cache run")->capture_default_str();
  cmd->add_option("--threads", o.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--repeat", o.repeats, "Bake each run N times and keep the fastest (for a shared machine)")
      ->check(CLI::Range(1, 100))
      ->capture_default_str();
  cmd->add_option("--threshold", o.metrics.threshold, "Count points whose |error| exceeds this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--cache-dir", o.cache_dir,
                  "Reference cache folder (default $XDG_CACHE_HOME/aobox or ~/.cache/aobox)");
  cmd->add_flag("--no-reference-cache", args->no_cache, "Always bake the reference; never read or write the cache");
  cmd->add_option("--format", args->format, "What to print: text, json (= PREFIX.json) or markdown")
      ->check(CLI::IsMember({"text", "json", "markdown"}))
      ->capture_default_str();
  cmd->add_option("--plot-link", args->plot_link,
                  "With --format markdown: the image link to the plot (default PREFIX.svg)");

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    SweepOptions& o = args->options;
    o.distance = parse_distance(args->distance);
    o.subdivision = args->subdivision.resolve(args->subdivide);
    o.use_reference_cache = !args->no_cache;
    if (!args->mc_rays.empty())
      o.mc_rays = args->mc_rays;
    else
      o.mc_rays = default_sweep_mc_rays(args->quick);
    o.cache_configs.clear();
    for (const std::string& spec : args->cache_specs) o.cache_configs.push_back(parse_sweep_cache_config(spec));
    if (args->cache_specs.empty()) o.cache_configs = default_sweep_cache_configs(!args->quick);
    args->texel.resolve(o.lightmap);
    const double heatmap_scale = args->heatmap_scale > 0 ? args->heatmap_scale : o.metrics.threshold;
    if (!args->heatmap.empty()) {
      if (o.lightmap.texels == 0)
        throw Error(ErrorCode::usage, "--heatmap draws a lightmap's error: it needs --texels N");
      if (file_suffix(args->heatmap) != "png")
        throw file_error(ErrorCode::usage, args->heatmap, "the heatmap of a lightmap sweep is written as a .png image");
      if (!(heatmap_scale > 0)) throw Error(ErrorCode::usage, "--heatmap needs --heatmap-scale > 0 when --threshold is 0");
      o.heatmap_run = args->heatmap_run;
    } else if (cmd->count("--heatmap-run")) {
      throw Error(ErrorCode::usage, "--heatmap-run chooses the run --heatmap draws: give --heatmap OUT.png too");
    }
    std::string prefix = args->prefix.empty() ? default_prefix(o.mesh_path) : args->prefix;
    const std::string csv = prefix + ".csv", json = prefix + ".json", svg = prefix + ".svg";
    std::vector<std::string> outputs = {csv, json, svg};
    if (!args->heatmap.empty()) outputs.push_back(args->heatmap);
    for (const std::string& out : outputs) {
      ensure_writable_target(out);
      ensure_not_same_file(o.mesh_path, out);
    }
    bool terminal = want_progress(common);
    if (terminal) o.progress = make_terminal_progress_bar();
    if (terminal || common.verbose)
      o.log = [](const std::string& line) { fmt::print(stderr, "aobox sweep: {}\n", line); };

    SweepResult result = run_sweep(o);
    std::string json_text = sweep_json(result);
    write_text_file(csv, sweep_csv(result));
    write_text_file(json, json_text);
    write_text_file(svg, sweep_svg(result));
    if (!args->heatmap.empty()) write_png(args->heatmap, sweep_heatmap(result, heatmap_scale));

    if (args->format == "json")
      fmt::print("{}", json_text);
    else if (args->format == "markdown")
      fmt::print("{}", sweep_markdown(result, args->plot_link.empty() ? svg : args->plot_link));
    else
      fmt::print("{}wrote {}\n", sweep_text(result), fmt::join(outputs, ", "));
    if (!common.quiet && args->format != "text")
      for (const std::string& w : result.warnings) fmt::print(stderr, "aobox warning: {}\n", w);
    return 0;
  });
}

}  // namespace aobox::cli
