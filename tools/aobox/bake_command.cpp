#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <map>
#include <memory>

#include "bake/bake_job.h"
#include "cache/cache_option_table.h"
#include "commands.h"
#include "core/error.h"
#include "distribute/rank_exchange.h"
#include "ignored_options.h"
#include "integer_range.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"

namespace aobox::cli {

namespace {
// What the cache computed and what it left out because the scene did not need it.
void print_cache_stats(const CacheStats& s) {
  const double points = std::max<double>(1.0, double(s.points));
  auto per_point = [points](uint64_t count) { return double(count) / points; };
  auto percent = [points](uint64_t count) { return 100.0 * double(count) / points; };
  if (s.points_direct > 0) {  // sharing could not pay: Monte Carlo
    fmt::print(stderr,
               "aobox cache: baked as Monte Carlo, {:.1f} rays per point: the buffers would trace at least {:.0f} rays "
               "per point (--cache direct_threshold); octree {:.3f} s, bake {:.3f} s\n",
               per_point(s.rays_direct), s.predicted_buffer_rays, s.seconds_octree, s.seconds_fallback);
    return;
  }
  if (s.texels_computed + s.texels_interpolated > 0) {  // a lightmap: the texel gather
    const double texels = double(s.texels_computed + s.texels_interpolated);
    fmt::print(stderr,
               "aobox cache: texels computed {} ({:.1f}%), interpolated {} ({:.1f}%; {} border texels and {} along "
               "lines probed); rays per sample {:.1f}; seconds {:.3f}\n",
               s.texels_computed, 100.0 * double(s.texels_computed) / texels, s.texels_interpolated,
               100.0 * double(s.texels_interpolated) / texels, s.texels_probed, s.texels_on_lines,
               per_point(s.rays_texels),
               s.seconds_texels);
    return;
  }
  std::string depths;
  for (size_t d = 0; d < s.boxes_per_depth.size(); ++d)
    if (s.boxes_per_depth[d]) depths += fmt::format("{}{}:{}", depths.empty() ? "" : ", ", d, s.boxes_per_depth[d]);
  fmt::print(stderr, "aobox cache: {} boxes (per depth {}), {} buffers ({} inside solids)\n", s.boxes, depths,
             s.buffers, s.buffers_inside);
  fmt::print(stderr, "aobox cache: cells traced {} of {} possible ({:.1f}%)\n", s.cells_traced, s.cells_possible,
             100.0 * double(s.cells_traced) / std::max<double>(1.0, double(s.cells_possible)));
  fmt::print(stderr,
             "aobox cache: rays per point: buffer cells {:.1f}, near field {:.1f}, corner tests {:.1f}, fallback "
             "{:.1f}; box tests {}\n",
             per_point(s.rays_buffer), per_point(s.rays_near), per_point(s.rays_segment), per_point(s.rays_fallback),
             s.box_tests);
  fmt::print(
      stderr,
      "aobox cache: points with empty near field {:.1f}%, interpolated from records {:.1f}%, fallback points {}, "
      "without normal {}\n",
      percent(s.points_near_empty), percent(s.points_near_shared), s.points_fallback, s.points_without_normal);
  fmt::print(stderr,
             "aobox cache: records {:.1f}% (first level {:.1f}%, later levels {:.1f}%), computed alone {:.1f}%\n",
             percent(s.points_records), percent(s.points_records - s.points_records_later),
             percent(s.points_records_later), percent(s.points_computed_alone));
  std::string phases;
  for (const auto& [phase, seconds] : s.phase_seconds())
    phases += fmt::format("{}{} {:.3f}", phases.empty() ? "" : ", ", phase, seconds);
  fmt::print(stderr, "aobox cache: seconds: {}\n", phases);
}
}  // namespace

void TexelCliArgs::resolve(LightmapOptions& options) const {
  options.normals = normals == "face" ? TexelNormals::face : TexelNormals::smooth;
  options.uv_set = uv_set == "auto" ? kUvSetPreferSecond : std::stoi(uv_set);
}

void add_texel_options(CLI::App& cmd, LightmapOptions& options, TexelCliArgs& args) {
  cmd.add_option("--texels", options.texels,
                 "Lightmap of N x N texels from the mesh's UVs instead of per-vertex values")
      ->check(IntegerRange(1, 16384));
  cmd.add_option("--supersample", options.supersample, "Lightmap: S x S samples per texel, averaged")
      ->check(IntegerRange(1, 8))
      ->capture_default_str();
  cmd.add_option("--normals", args.normals, "Lightmap: smooth (interpolated) or face normals")
      ->check(CLI::IsMember({"smooth", "face"}))
      ->capture_default_str();
  cmd.add_option("--uv-set", args.uv_set,
                 "Lightmap: UV set to bake with: 0, 1 (glTF TEXCOORD_1) or auto (TEXCOORD_1 when the glTF file has "
                 "it, else 0; the other formats carry one set)")
      ->check(CLI::IsMember({"auto", "0", "1"}))
      ->capture_default_str();
  cmd.add_flag("--unwrap", options.unwrap,
               "Lightmap: make a new UV layout (`bake` writes it beside the lightmap as OUT_unwrapped.obj)");
}

// The cache options that have a bake flag (--box-size, --buffer-res,
// --cell-rays), with the table's ranges and help.
static void add_cache_option_flags(CLI::App& cmd, std::vector<std::pair<const CacheOptionSpec*, double>>& overrides) {
  for (const CacheOptionSpec& spec : cache_option_table()) {
    if (!spec.flag) continue;
    std::string help = fmt::format("Cache: {} ({:g}..{:g}; overrides the preset)", spec.help, spec.min, spec.max);
    const CacheOptionSpec* entry = &spec;
    if (spec.integer)
      cmd.add_option_function<int>(
             spec.flag,
             [&overrides, entry](const int& v) {
               overrides.push_back({entry, v});
             },
             help)
          ->check(IntegerRange(int64_t(spec.min), uint64_t(spec.max)));
    else
      cmd.add_option_function<double>(
             spec.flag,
             [&overrides, entry](const double& v) {
               overrides.push_back({entry, v});
             },
             help)
          ->check(CLI::Range(spec.min, spec.max));
  }
}

// What each option is for, against the output and method chosen.
std::vector<IgnoredWhen> bake_ignored_options(const BakeJob& job, bool subdividing) {
  const std::string suffix = file_suffix(job.output);
  const bool lightmap = job.lightmap.texels > 0;
  std::vector<std::string> cache_flags = {"--quality"};
  for (const CacheOptionSpec& spec : cache_option_table())
    if (spec.flag) cache_flags.push_back(spec.flag);
  return {
      {lightmap && suffix == "png", {"--half"}, "for a PNG lightmap (it is for EXR)"},
      {lightmap && suffix == "exr", {"--srgb", "--bits"}, "for an EXR lightmap (it is for PNG)"},
      {lightmap, {"--ascii", "--linear-colours"}, "for a lightmap (it is for mesh outputs)"},
      {!lightmap,
       {"--half", "--srgb", "--bits", "--coverage", "--padding", "--supersample", "--normals", "--uv-set", "--unwrap"},
       "without --texels (it is for lightmaps)"},
      {!lightmap && suffix == "obj", {"--ascii"}, "for an OBJ output (OBJ is text; it is for PLY)"},
      {lightmap && is_gltf_path(job.output), {"--half"}, "for a glTF lightmap (it embeds a PNG)"},
      {!lightmap && is_gltf_path(job.output), {"--ascii", "--linear-colours"},
       "for a glTF output (its COLOR_0 is linear, as glTF defines it)"},
      {job.method != BakeMethod::cache, cache_flags, "without --method cache"},
      {!subdividing, {"--scheme", "--boundary", "--limit", "--max-faces"}, "without --subdivide"},
  };
}

bool CommonFlags::speaks() const { return !ranks || ranks->rank() == 0; }

// Rank 0 alone draws the bar of an MPI job: its share's progress stands for
// the whole bake's (the shares are equal).
bool want_progress(const CommonFlags& common) { return !common.quiet && common.speaks() && ::isatty(STDERR_FILENO); }

namespace {

// "--shard i/N": share i of N (0 <= i < N).
WorkShare parse_shard(const std::string& text) {
  int index = -1, count = 0;
  char slash = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d %c %d %c", &index, &slash, &count, &extra) != 3 || slash != '/')
    throw Error(ErrorCode::usage, "--shard '" + text + "': expected i/N, such as 0/4 (share i of N, from 0)");
  return WorkShare::of_shard(index, count);
}

}  // namespace

// The job's share: the MPI job's ranks, or --shard i/N, or the whole work.
static WorkShare resolve_share(const CommonFlags& common, const std::string& shard) {
  const bool ranked = common.ranks && common.ranks->size() > 1;
  if (ranked && !shard.empty())
    throw Error(ErrorCode::usage, "--shard divides the work between separate runs: not inside an MPI job (mpirun)");
  if (ranked) return WorkShare::of_ranks(*common.ranks);
  return shard.empty() ? WorkShare() : parse_shard(shard);
}

void add_bake_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    BakeJob job;
    std::string method = "mc";
    std::string distance;
    int subdivide = 0;
    SubdivisionCliArgs subdivision;
    std::string quality = "default";
    std::vector<std::pair<const CacheOptionSpec*, double>> cache_overrides;  // over the preset, in order given
    std::string padding = "16";
    TexelCliArgs texel;
    bool srgb = false;
    std::string shard;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "bake",
      "Bake per-vertex accessibility into a PLY, OBJ or glTF mesh, or with --texels a lightmap (EXR, PNG, or a "
      "glTF's occlusion texture)");
  cmd->add_option("mesh", args->job.input, "Input mesh (.obj, .ply, .off, .stl, .gltf, .glb)")->required();
  cmd->add_option("-o,--output", args->job.output,
                  "Output mesh (.ply, .obj; .gltf / .glb for a glTF input), or lightmap (.exr, .png, or .gltf / .glb) "
                  "with --texels")
      ->required();
  cmd->add_option("--method", args->method, "Baker: mc (Monte Carlo reference) or cache (ambient boxes)")
      ->check(CLI::IsMember({"mc", "cache"}))
      ->capture_default_str();
  cmd->add_option("--rays", args->job.monte_carlo.rays, "Rays per point for Monte Carlo")
      ->check(IntegerRange(1, 1u << 20))
      ->capture_default_str();
  cmd->add_option("--seed", args->job.monte_carlo.seed, "Random seed; same seed, same output")
      ->check(IntegerRange(0, UINT64_MAX))
      ->capture_default_str();
  cmd->add_option("--threads", args->job.threads, "Worker threads (0 = all cores)")
      ->check(IntegerRange(0, 1024))
      ->capture_default_str();
  cmd->add_option("--distance", args->distance,
                  "Maximum occluder distance: world units, or a percentage of the bounding-box diagonal (5%); "
                  "unbounded when omitted");
  cmd->add_flag("--ascii", args->job.ascii, "Write ascii PLY instead of binary");
  cmd->add_flag("--linear-colours", args->job.linear_colours,
                "Mesh output: grey vertex colours = ao itself (default sRGB-encoded, as Blender and MeshLab read "
                "them; the float ao is linear either way)");
  cmd->add_option("--report", args->job.report_path, "Write a JSON report (options, counts, rays, time per phase)");
  cmd->add_option("--cache-view", args->job.cache_view_path,
                  "Cache: also write a mesh (.ply/.obj) coloured by where each value came from (grey traced "
                  "by the cache, blue interpolated from records, red Monte Carlo fallback, yellow no normal)");
  cmd->add_option("--subdivide", args->subdivide, "Subdivide N levels before baking (OpenSubdiv; 0 = off)")
      ->check(IntegerRange(0, kMaxSubdivisionLevels))
      ->capture_default_str();
  add_subdivision_options(*cmd, args->subdivision);
  cmd->add_option("--quality", args->quality, "Cache preset: fast, default or accurate (docs/cache.md)")
      ->check(CLI::IsMember({"fast", "default", "accurate"}))
      ->capture_default_str();
  add_cache_option_flags(*cmd, args->cache_overrides);
  // Lightmap mode (docs/lightmaps.md).
  add_texel_options(*cmd, args->job.lightmap, args->texel);
  cmd->add_option("--padding", args->padding, "Lightmap: texels of dilation around charts, or 'inf' to fill all")
      ->capture_default_str();
  cmd->add_flag("--half", args->job.lightmap.half, "Lightmap EXR: store Y as half float");
  cmd->add_flag("--coverage", args->job.lightmap.coverage,
                "Lightmap: add a coverage channel (EXR A, PNG alpha): 1 on covered texels");
  cmd->add_option("--bits", args->job.lightmap.png_bits, "Lightmap PNG: 8 or 16 bits")
      ->check(CLI::IsMember({8, 16}))
      ->capture_default_str();
  cmd->add_flag("--srgb", args->srgb, "Lightmap PNG: sRGB-encoded values (default linear)");
  cmd->add_option("--shard", args->shard,
                  "Bake share i of N (i/N, from 0) into a part file -o part_i.aobox; `aobox merge` joins the parts "
                  "(docs/scaling.md)");

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    BakeJob& job = args->job;
    job.method = args->method == "cache" ? BakeMethod::cache : BakeMethod::monte_carlo;
    job.distance = parse_distance(args->distance);
    job.subdivision = args->subdivision.resolve(args->subdivide);
    job.cache = cache_preset(args->quality);
    for (const auto& [spec, value] : args->cache_overrides) spec->set(job.cache, value);
    job.lightmap.padding = parse_padding(args->padding);
    args->texel.resolve(job.lightmap);
    job.lightmap.srgb = args->srgb;
    warn_ignored_options(*cmd, bake_ignored_options(job, args->subdivide > 0), common.quiet || !common.speaks());
    job.share = resolve_share(common, args->shard);
    if (want_progress(common)) job.progress = make_terminal_progress_bar();
    BakeSummary s = run_bake(job);
    if (!common.speaks()) return 0;  // rank 0 reports for the job
    if (!job.report_path.empty()) write_text_file(job.report_path, bake_report_json(job, s));
    std::string warnings = warning_summary(s.check);
    if (!common.quiet && !warnings.empty())
      fmt::print(stderr, "aobox warning: {}: {}\n", printable(job.input), printable(warnings));
    std::string lightmap_warnings = job.lightmap.texels > 0 ? lightmap_warning_summary(s.lightmap) : "";
    if (!common.quiet && !lightmap_warnings.empty())
      fmt::print(stderr, "aobox warning: {}: {}\n", printable(job.input), printable(lightmap_warnings));
    if (!common.quiet && job.lightmap.texels > 0 && is_gltf_path(job.input))
      fmt::print(stderr, "aobox lightmap: {}: baked with TEXCOORD_{}{}\n", printable(job.input), s.lightmap.uv_set,
                 job.lightmap.uv_set == kUvSetPreferSecond && s.lightmap.uv_set == 1
                     ? " (the file's second UV set, where lightmap UVs go; --uv-set 0 picks TEXCOORD_0)"
                     : "");
    for (const std::string& note : s.output_notes)
      if (!common.quiet) fmt::print(stderr, "aobox: {}: {}\n", printable(job.output), printable(note));
    if (common.verbose && job.lightmap.texels > 0) {
      const TexelStats& t = s.lightmap.texels;
      fmt::print(stderr,
                 "aobox lightmap: {}x{} texels, {} covered ({} centres outside every triangle), {} samples, {} "
                 "charts, {} seam edges ({} texel links), {} inside geometry (filled), {} padded\n",
                 job.lightmap.texels, job.lightmap.texels, t.covered_texels, t.centre_outside_texels,
                 s.lightmap.samples, t.charts, t.seam_edges, t.seam_links, t.inside_texels, s.lightmap.padded_texels);
      if (!s.lightmap.unwrapped_mesh.empty())
        fmt::print(stderr,
                   "aobox lightmap: --unwrap: {} charts, {:.1f}% of the square, {:.4g} world units per texel -> {}\n",
                   s.lightmap.unwrap.charts, 100.0 * s.lightmap.unwrap.fill, s.lightmap.unwrap.texel_world,
                   s.lightmap.unwrapped_mesh);
    }
    if (common.verbose)
      fmt::print(stderr,
                 "aobox: {} vertices, {} faces, {} rays traced; load {:.3f}s build {:.3f}s bake {:.3f}s write "
                 "{:.3f}s; mean accessibility {:.4f}\n",
                 s.check.vertices, s.check.faces, s.rays_traced, s.seconds.load, s.seconds.build, s.seconds.bake,
                 s.seconds.write, s.mean_accessibility);
    if (common.verbose && job.subdivision.levels > 0) print_subdivision_stats(job.input, s.subdivision);
    if (common.verbose && job.method == BakeMethod::cache) print_cache_stats(s.cache_stats);
    return 0;
  });
}

}  // namespace aobox::cli
