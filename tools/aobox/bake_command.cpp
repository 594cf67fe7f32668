#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <memory>

#include "bake/bake_job.h"
#include "commands.h"
#include "output/atomic_file.h"

namespace aobox::cli {

bool want_progress(const CommonFlags& common) { return !common.quiet && ::isatty(STDERR_FILENO); }

void add_bake_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    BakeJob job;
    std::string method = "mc";
    std::string distance;
    int subdivide = 0;
    SubdivisionCliArgs subdivision;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("bake", "Bake per-vertex accessibility into a PLY or OBJ mesh");
  cmd->add_option("mesh", args->job.input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("-o,--output", args->job.output, "Output mesh (.ply or .obj)")->required();
  cmd->add_option("--method", args->method, "Baker: mc (Monte Carlo reference) or cache (ambient boxes)")
      ->check(CLI::IsMember({"mc", "cache"}))
      ->capture_default_str();
  cmd->add_option("--rays", args->job.monte_carlo.rays, "Rays per point for Monte Carlo")
      ->check(CLI::Range(1u, 1u << 20))
      ->capture_default_str();
  cmd->add_option("--seed", args->job.monte_carlo.seed, "Random seed; same seed, same output")->capture_default_str();
  cmd->add_option("--threads", args->job.threads, "Worker threads (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  cmd->add_option("--distance", args->distance,
                  "Maximum occluder distance: world units, or a percentage of the bounding-box diagonal (5%); "
                  "unbounded when omitted");
  cmd->add_flag("--ascii", args->job.ascii, "Write ascii PLY instead of binary");
  cmd->add_option("--report", args->job.report_path, "Write a JSON report (options, counts, rays, time per phase)");
  cmd->add_option("--subdivide", args->subdivide, "Subdivide N levels before baking (OpenSubdiv; 0 = off)")
      ->check(CLI::Range(0, kMaxSubdivisionLevels))
      ->capture_default_str();
  add_subdivision_options(*cmd, args->subdivision);

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    BakeJob& job = args->job;
    job.method = args->method == "cache" ? BakeMethod::cache : BakeMethod::monte_carlo;
    job.distance = parse_distance(args->distance);
    job.subdivision = args->subdivision.resolve(args->subdivide);
    if (want_progress(common)) job.progress = make_terminal_progress_bar();
    BakeSummary s = run_bake(job);
    if (!job.report_path.empty()) write_text_file(job.report_path, bake_report_json(job, s));
    std::string warnings = warning_summary(s.check);
    if (!common.quiet && !warnings.empty())
      fmt::print(stderr, "aobox warning: {}: {}\n", job.input, warnings);
    if (common.verbose)
      fmt::print(stderr,
                 "aobox: {} vertices, {} faces, {} rays traced; load {:.3f}s build {:.3f}s bake {:.3f}s write "
                 "{:.3f}s; mean accessibility {:.4f}\n",
                 s.check.vertices, s.check.faces, s.rays_traced, s.seconds.load, s.seconds.build, s.seconds.bake,
                 s.seconds.write, s.mean_accessibility);
    if (common.verbose && job.subdivision.levels > 0) print_subdivision_stats(job.input, s.subdivision);
    return 0;
  });
}

}  // namespace aobox::cli
