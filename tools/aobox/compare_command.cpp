// `aobox compare A B`: error metrics of bake B against reference bake A, and
// optionally a heatmap mesh of the per-vertex error.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <memory>
#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "metrics/baked_values.h"
#include "metrics/error_metrics.h"
#include "metrics/error_metrics_json.h"
#include "output/atomic_file.h"
#include "output/colour_ramp.h"
#include "output/heatmap_image.h"
#include "output/image_png.h"
#include "output/lightmap.h"
#include "output/mesh_writer.h"

namespace aobox::cli {

namespace {

// Positions further apart than this fraction of the diagonal mean the two
// files are probably not bakes of one mesh: PLY keeps float positions, so
// the same mesh written twice differs by ~1e-7 of its size.
constexpr double kPositionTolerance = 1e-5;

// Two lightmaps (.exr or .png): metrics over the texels covered in both
// (coverage from an EXR A channel or PNG alpha; all texels when neither has
// one), heatmap as a PNG image (docs/lightmaps.md).
int compare_lightmaps(const std::string& ref_path, const std::string& test_path, const std::string& format,
                      double threshold, const std::string& heatmap, double scale, bool skip_inside, bool quiet) {
  if (!heatmap.empty()) {
    if (file_suffix(heatmap) != "png")
      throw file_error(ErrorCode::usage, heatmap, "the heatmap of two lightmaps is written as a .png image");
    if (!(scale > 0)) throw Error(ErrorCode::usage, "--heatmap needs --heatmap-scale > 0 when --threshold is 0");
    ensure_writable_target(heatmap);
    ensure_not_same_file(ref_path, heatmap);
    ensure_not_same_file(test_path, heatmap);
  }
  LightmapFile a = read_lightmap(ref_path), b = read_lightmap(test_path);
  if (a.map.width != b.map.width || a.map.height != b.map.height)
    throw Error(ErrorCode::invalid_input,
                fmt::format("{} is {}x{} texels but {} is {}x{}: not bakes of one layout", ref_path, a.map.width,
                            a.map.height, test_path, b.map.width, b.map.height));
  if (skip_inside && !a.has_inside_marks && !b.has_inside_marks)
    throw Error(ErrorCode::usage,
                "--skip-inside needs an aobox EXR baked with --coverage (its 'inside' channel) on one side; neither " +
                    ref_path + " nor " + test_path + " has one");
  size_t n = a.map.value.size();
  std::vector<uint8_t> mask(n);
  size_t inside_skipped = 0;
  for (size_t i = 0; i < n; ++i) {
    mask[i] = a.map.covered(i) && b.map.covered(i);
    if (skip_inside && mask[i] && (a.map.state[i] == TexelState::filled || b.map.state[i] == TexelState::filled)) {
      mask[i] = 0;
      ++inside_skipped;
    }
  }
  if (!quiet && !a.has_coverage && !b.has_coverage)
    fmt::print(
        stderr,
        "aobox warning: neither lightmap has a coverage channel (bake with --coverage): comparing all {} texels\n", n);
  ErrorMetricOptions options;
  options.threshold = threshold;
  ErrorMetrics m = compute_error_metrics(a.map.value.data(), b.map.value.data(), n, mask.data(), options);
  if (!heatmap.empty())
    write_png(heatmap,
              lightmap_heatmap(a.map.width, a.map.height, a.map.value.data(), b.map.value.data(), mask.data(), scale));
  if (format == "json") {
    nlohmann::json j = error_metrics_json(m);
    j.update({{"reference", ref_path},
              {"test", test_path},
              {"width", a.map.width},
              {"height", a.map.height},
              {"reference_value", a.value_source},
              {"test_value", b.value_source},
              {"reference_encoding", a.encoding},
              {"test_encoding", b.encoding},
              {"skip_inside", skip_inside},
              {"inside_skipped", inside_skipped},
              {"max_abs_texel", {m.max_abs_index % size_t(a.map.width), m.max_abs_index / size_t(a.map.width)}}});
    j["heatmap"] = heatmap.empty()
                       ? nlohmann::json(nullptr)
                       : nlohmann::json({{"path", heatmap}, {"scale", scale}, {"ramp", "ColorBrewer RdYlBu reversed"}});
    fmt::print("{}\n", j.dump(2));
    return 0;
  }
  fmt::print("reference:    {} ({}x{} texels; value {}, {})\n", ref_path, a.map.width, a.map.height, a.value_source,
             a.encoding);
  fmt::print("test:         {} (value {}, {})\n", test_path, b.value_source, b.encoding);
  if (skip_inside)
    fmt::print("compared:     {} covered texels ({} marked inside geometry left out)\n", m.count, inside_skipped);
  else
    fmt::print("compared:     {} covered texels\n", m.count);
  fmt::print("rmse:         {:.6f}\n", m.rmse);
  fmt::print("mae:          {:.6f}\n", m.mae);
  fmt::print("mean signed:  {:+.6f} (B - A; > 0: B is more open)\n", m.mean_signed);
  fmt::print("p95 |error|:  {:.6f}\n", m.p95_abs);
  fmt::print("p99 |error|:  {:.6f}\n", m.p99_abs);
  fmt::print("max |error|:  {:.6f} (texel {}, {})\n", m.max_abs, m.max_abs_index % size_t(a.map.width),
             m.max_abs_index / size_t(a.map.width));
  fmt::print("{:<14}{} ({:.2f}%)\n", fmt::format("over {:g}:", m.threshold), m.over_threshold,
             100.0 * m.over_threshold_fraction());
  if (!heatmap.empty())
    fmt::print("heatmap:      {} (|error| 0 = blue, {:g} = red; black = not covered)\n", heatmap, scale);
  return 0;
}

}  // namespace

void add_compare_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    std::string reference, test;
    std::string format = "text";
    double threshold = ErrorMetricOptions().threshold;
    std::string heatmap;
    double heatmap_scale = 0;  // 0 = the threshold
    bool skip_inside = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand(
      "compare",
      "Error of bake B against reference bake A (same mesh or layout: PLY, OBJ, glTF, EXR or PNG, aobox's or other "
      "bakers')");
  cmd->add_option(
         "reference", args->reference,
         "Reference bake A (.ply with 'ao' or vertex colours, .obj with v x y z r g b, .gltf / .glb with _AO, .exr, "
         ".png)")
      ->required();
  cmd->add_option("test", args->test, "Bake B to measure against A")->required();
  cmd->add_option("--format", args->format, "text or json")
      ->check(CLI::IsMember({"text", "json"}))
      ->capture_default_str();
  cmd->add_option("--threshold", args->threshold, "Count vertices whose |B - A| exceeds this")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->add_option("--heatmap", args->heatmap,
                  "Write B's mesh as PLY with ao = B - A and colour = |B - A| (blue 0 .. red at --heatmap-scale)");
  cmd->add_option("--heatmap-scale", args->heatmap_scale, "|error| shown as full red (default: the threshold)")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--skip-inside", args->skip_inside,
                "Lightmaps: leave out the texels aobox's inside test marked (filled from neighbours; other bakers "
                "leave them dark); needs an aobox EXR baked with --coverage");

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    double scale = args->heatmap_scale > 0 ? args->heatmap_scale : args->threshold;
    if (is_lightmap_path(args->reference) || is_lightmap_path(args->test))
      return compare_lightmaps(args->reference, args->test, args->format, args->threshold, args->heatmap, scale,
                               args->skip_inside, common.quiet);
    if (args->skip_inside) throw Error(ErrorCode::usage, "--skip-inside is for lightmaps (.exr, .png)");
    if (!args->heatmap.empty()) {
      if (file_suffix(args->heatmap) != "ply")
        throw file_error(ErrorCode::usage, args->heatmap, "the heatmap is written as .ply (it keeps negative errors)");
      if (!(scale > 0)) throw Error(ErrorCode::usage, "--heatmap needs --heatmap-scale > 0 when --threshold is 0");
      ensure_writable_target(args->heatmap);
      ensure_not_same_file(args->reference, args->heatmap);
      ensure_not_same_file(args->test, args->heatmap);
    }

    BakedMesh reference = read_baked_accessibility(args->reference);
    BakedMesh test = read_baked_accessibility(args->test);
    require_same_vertex_count(args->reference, reference.mesh, args->test, test.mesh);
    double moved = max_vertex_distance(reference.mesh, test.mesh);
    double diagonal = reference.mesh.bounds().diagonal();
    if (!common.quiet && moved > kPositionTolerance * diagonal)
      fmt::print(stderr,
                 "aobox warning: vertex positions differ by up to {:.3g} ({:.2g}% of the diagonal): {} and {} "
                 "may not be bakes of the same mesh\n",
                 moved, 100.0 * moved / diagonal, args->reference, args->test);

    ErrorMetricOptions options;
    options.threshold = args->threshold;
    // Alpha of other bakers' PLYs: a vertex counts where both files cover it.
    std::vector<uint8_t> mask;
    if (!reference.covered.empty() || !test.covered.empty()) {
      mask.assign(reference.accessibility.size(), 1);
      for (size_t v = 0; v < mask.size(); ++v)
        mask[v] = (reference.covered.empty() || reference.covered[v]) && (test.covered.empty() || test.covered[v]);
    }
    ErrorMetrics m = compute_error_metrics(reference.accessibility, test.accessibility, mask, options);

    if (!args->heatmap.empty()) {
      std::vector<float> errors = signed_errors(reference.accessibility, test.accessibility);
      MeshWriteOptions write;
      write.comment = fmt::format(
          "aobox compare heatmap: ao = B - A, colour = |ao| on RdYlBu reversed, 0 blue .. "
          "{:g} red; A = {}, B = {}",
          scale, args->reference, args->test);
      write.vertex_colours.reserve(errors.size());
      for (float e : errors) write.vertex_colours.push_back(error_ramp_colour(e, scale));
      write_baked_mesh(args->heatmap, test.mesh, vertex_normals(test.mesh), errors, write);
    }

    if (args->format == "json") {
      nlohmann::json j = error_metrics_json(m);
      j.update({{"reference", args->reference},
                {"test", args->test},
                {"vertices", reference.mesh.vertex_count()},
                {"max_abs_vertex", m.max_abs_index},
                {"max_position_difference", moved},
                {"reference_value", reference.value_source},
                {"test_value", test.value_source}});
      if (!args->heatmap.empty())
        j["heatmap"] = {{"path", args->heatmap}, {"scale", scale}, {"ramp", "ColorBrewer RdYlBu reversed"}};
      else
        j["heatmap"] = nullptr;
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("reference:    {} ({} vertices; value {})\n", args->reference, reference.mesh.vertex_count(),
               reference.value_source);
    fmt::print("test:         {} (value {})\n", args->test, test.value_source);
    fmt::print("compared:     {} vertices\n", m.count);
    fmt::print("rmse:         {:.6f}\n", m.rmse);
    fmt::print("mae:          {:.6f}\n", m.mae);
    fmt::print("mean signed:  {:+.6f} (B - A; > 0: B is more open)\n", m.mean_signed);
    fmt::print("p95 |error|:  {:.6f}\n", m.p95_abs);
    fmt::print("p99 |error|:  {:.6f}\n", m.p99_abs);
    fmt::print("max |error|:  {:.6f} (vertex {})\n", m.max_abs, m.max_abs_index);
    fmt::print("{:<14}{} ({:.2f}%)\n", fmt::format("over {:g}:", m.threshold), m.over_threshold,
               100.0 * m.over_threshold_fraction());
    if (!args->heatmap.empty())
      fmt::print("heatmap:      {} (|error| 0 = blue, {:g} = pale yellow, {:g} and above = red)\n", args->heatmap,
                 0.5 * scale, scale);
    return 0;
  });
}

}  // namespace aobox::cli
