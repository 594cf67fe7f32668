// `aobox sweep MESH`: error against run time of the Monte Carlo baker over
// its ray counts and of the cache over its presets and parameters, against a
// cached high-ray reference; writes OUT.csv, OUT.json and OUT.svg.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "bake/bake_job.h"
#include "commands.h"
#include "core/error.h"
#include "output/atomic_file.h"
#include "sweep/sweep.h"
#include "sweep/sweep_report.h"

namespace aobox::cli {

namespace {
// "meshes/bunny.obj" -> "bunny_sweep" (in the current folder).
std::string default_prefix(const std::string& mesh) {
  size_t slash = mesh.find_last_of('/');
  std::string name = slash == std::string::npos ? mesh : mesh.substr(slash + 1);
  size_t dot = name.find_last_of('.');
  if (dot != std::string::npos && dot > 0) name.resize(dot);
  return name + "_sweep";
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
                  "(names: quality k R rho tol facing horizon fallback rings spread record_rings min_records "
                  "share_degrees); repeat for more")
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
    std::string prefix = args->prefix.empty() ? default_prefix(o.mesh_path) : args->prefix;
    const std::string csv = prefix + ".csv", json = prefix + ".json", svg = prefix + ".svg";
    for (const std::string& out : {csv, json, svg}) {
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

    if (args->format == "json")
      fmt::print("{}", json_text);
    else if (args->format == "markdown")
      fmt::print("{}", sweep_markdown(result, args->plot_link.empty() ? svg : args->plot_link));
    else
      fmt::print("{}wrote {}, {}, {}\n", sweep_text(result), csv, json, svg);
    if (!common.quiet && args->format != "text")
      for (const std::string& w : result.warnings) fmt::print(stderr, "aobox warning: {}\n", w);
    return 0;
  });
}

}  // namespace aobox::cli
