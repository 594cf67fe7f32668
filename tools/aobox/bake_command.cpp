#include <unistd.h>

#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <algorithm>
#include <map>
#include <memory>

#include "bake/bake_job.h"
#include "commands.h"
#include "output/atomic_file.h"

namespace aobox::cli {

namespace {
double stat(const std::map<std::string, double>& m, const std::string& key) {
  auto it = m.find(key);
  return it == m.end() ? 0.0 : it->second;
}

// What the cache computed and what it left out because the scene did not need it.
void print_cache_stats(const std::map<std::string, double>& m) {
  double points = std::max(1.0, stat(m, "points"));
  std::string depths;
  for (const auto& [key, value] : m)
    if (key.rfind("boxes_depth_", 0) == 0) depths += (depths.empty() ? "" : ", ") + key.substr(12) + ":" + fmt::format("{:g}", value);
  fmt::print(stderr, "aobox cache: {:g} boxes (per depth {}), {:g} buffers ({:g} inside solids)\n", stat(m, "boxes"),
             depths, stat(m, "buffers"), stat(m, "buffers_inside_solid"));
  fmt::print(stderr, "aobox cache: cells traced {:g} of {:g} possible ({:.1f}%)\n", stat(m, "cells_traced"),
             stat(m, "cells_possible"), 100.0 * stat(m, "cells_traced") / std::max(1.0, stat(m, "cells_possible")));
  fmt::print(stderr,
             "aobox cache: rays per point: buffer cells {:.1f}, near field {:.1f}, corner tests {:.1f}, fallback "
             "{:.1f}; box tests {:g}\n",
             stat(m, "rays_buffer") / points, stat(m, "rays_near") / points, stat(m, "rays_segment") / points,
             stat(m, "rays_fallback") / points, stat(m, "box_tests"));
  fmt::print(stderr,
             "aobox cache: points with empty near field {:.1f}%, interpolated from records {:.1f}%, fallback points {:g}, "
             "without normal {:g}\n",
             100.0 * stat(m, "points_near_empty") / points, 100.0 * stat(m, "points_near_shared") / points,
             stat(m, "points_fallback"), stat(m, "points_without_normal"));
  fmt::print(stderr, "aobox cache: records {:.1f}% (first level {:.1f}%, later levels {:.1f}%), computed alone {:.1f}%\n",
             100.0 * stat(m, "points_records") / points,
             100.0 * (stat(m, "points_records") - stat(m, "points_records_later")) / points,
             100.0 * stat(m, "points_records_later") / points, 100.0 * stat(m, "points_computed_alone") / points);
  fmt::print(stderr,
             "aobox cache: seconds: octree {:.3f}, gather {:.3f}, near field {:.3f}, buffers {:.3f}, evaluate {:.3f}, "
             "fallback {:.3f}\n",
             stat(m, "seconds_octree"), stat(m, "seconds_gather"), stat(m, "seconds_near"), stat(m, "seconds_buffers"),
             stat(m, "seconds_evaluate"), stat(m, "seconds_fallback"));
}
}  // namespace

void TexelCliArgs::resolve(LightmapOptions& options) const {
  options.normals = normals == "face" ? TexelNormals::face : TexelNormals::smooth;
}

void add_texel_options(CLI::App& cmd, LightmapOptions& options, TexelCliArgs& args) {
  cmd.add_option("--texels", options.texels,
                 "Lightmap of N x N texels from the mesh's UVs instead of per-vertex values")
      ->check(CLI::Range(1, 16384));
  cmd.add_option("--supersample", options.supersample, "Lightmap: S x S samples per texel, averaged")
      ->check(CLI::Range(1, 8))
      ->capture_default_str();
  cmd.add_option("--normals", args.normals, "Lightmap: smooth (interpolated) or face normals")
      ->check(CLI::IsMember({"smooth", "face"}))
      ->capture_default_str();
  cmd.add_option("--uv-set", options.uv_set, "Lightmap: UV set to use (the formats read carry one: 0)")
      ->capture_default_str();
  cmd.add_flag("--unwrap", options.unwrap,
               "Lightmap: make a new UV layout (`bake` writes it beside the lightmap as OUT_unwrapped.obj)");
}

bool want_progress(const CommonFlags& common) { return !common.quiet && ::isatty(STDERR_FILENO); }

void add_bake_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    BakeJob job;
    std::string method = "mc";
    std::string distance;
    int subdivide = 0;
    SubdivisionCliArgs subdivision;
    std::string quality = "default";
    float box_size = 0;     // 0 = the preset's
    int buffer_res = 0;     // 0 = the preset's
    int cell_rays = 0;      // 0 = the preset's
    std::string padding = "16";
    TexelCliArgs texel;
    bool srgb = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "bake", "Bake per-vertex accessibility into a PLY or OBJ mesh, or with --texels a lightmap (EXR or PNG)");
  cmd->add_option("mesh", args->job.input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("-o,--output", args->job.output, "Output mesh (.ply or .obj), or lightmap (.exr or .png) with --texels")
      ->required();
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
  cmd->add_flag("--linear-colours", args->job.linear_colours,
                "Mesh output: grey vertex colours = ao itself (default sRGB-encoded, as Blender and MeshLab read "
                "them; the float ao is linear either way)");
  cmd->add_option("--report", args->job.report_path, "Write a JSON report (options, counts, rays, time per phase)");
  cmd->add_option("--cache-view", args->job.cache_view_path,
                  "Cache: also write a mesh (.ply/.obj) coloured by where each value came from (grey traced "
                  "by the cache, blue interpolated from records, red Monte Carlo fallback, yellow no normal)");
  cmd->add_option("--subdivide", args->subdivide, "Subdivide N levels before baking (OpenSubdiv; 0 = off)")
      ->check(CLI::Range(0, kMaxSubdivisionLevels))
      ->capture_default_str();
  add_subdivision_options(*cmd, args->subdivision);
  cmd->add_option("--quality", args->quality, "Cache preset: fast, default or accurate (docs/cache.md)")
      ->check(CLI::IsMember({"fast", "default", "accurate"}))
      ->capture_default_str();
  cmd->add_option("--box-size", args->box_size,
                  "Cache: largest ambient box edge in local point spacings (4..32; overrides the preset)")
      ->check(CLI::Range(4.0f, 32.0f));
  cmd->add_option("--buffer-res", args->buffer_res,
                  "Cache: occlusion buffer cells per cube face edge (2..16; overrides the preset)")
      ->check(CLI::Range(2, 16));
  cmd->add_option("--cell-rays", args->cell_rays,
                  "Cache: rays per traced occlusion-buffer cell (1..16; overrides the preset)")
      ->check(CLI::Range(1, 16));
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

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    BakeJob& job = args->job;
    job.method = args->method == "cache" ? BakeMethod::cache : BakeMethod::monte_carlo;
    job.distance = parse_distance(args->distance);
    job.subdivision = args->subdivision.resolve(args->subdivide);
    job.cache = cache_preset(args->quality);
    if (args->box_size > 0) job.cache.box_size = args->box_size;
    if (args->buffer_res > 0) job.cache.buffer_resolution = args->buffer_res;
    if (args->cell_rays > 0) job.cache.buffer_cell_rays = args->cell_rays;
    job.lightmap.padding = parse_padding(args->padding);
    args->texel.resolve(job.lightmap);
    job.lightmap.srgb = args->srgb;
    if (want_progress(common)) job.progress = make_terminal_progress_bar();
    BakeSummary s = run_bake(job);
    if (!job.report_path.empty()) write_text_file(job.report_path, bake_report_json(job, s));
    std::string warnings = warning_summary(s.check);
    if (!common.quiet && !warnings.empty())
      fmt::print(stderr, "aobox warning: {}: {}\n", job.input, warnings);
    std::string lightmap_warnings = job.lightmap.texels > 0 ? lightmap_warning_summary(s.lightmap) : "";
    if (!common.quiet && !lightmap_warnings.empty())
      fmt::print(stderr, "aobox warning: {}: {}\n", job.input, lightmap_warnings);
    if (common.verbose && job.lightmap.texels > 0) {
      const TexelStats& t = s.lightmap.texels;
      fmt::print(stderr,
                 "aobox lightmap: {}x{} texels, {} covered ({} centres outside every triangle), {} samples, {} "
                 "charts, {} seam edges ({} texel links), {} inside geometry (filled), {} padded\n",
                 job.lightmap.texels, job.lightmap.texels, t.covered_texels, t.centre_outside_texels,
                 s.lightmap.samples, t.charts, t.seam_edges, t.seam_links, t.inside_texels, s.lightmap.padded_texels);
      if (!s.lightmap.unwrapped_mesh.empty())
        fmt::print(stderr, "aobox lightmap: --unwrap: {} charts, {:.1f}% of the square, {:.4g} world units per texel -> {}\n",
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
    if (common.verbose && job.method == BakeMethod::cache) print_cache_stats(s.method_stats);
    return 0;
  });
}

}  // namespace aobox::cli
