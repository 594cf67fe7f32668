// `aobox render BAKED -o preview.png`: a picture of a bake (or of a heatmap
// written by `aobox compare`) from a default camera that frames the mesh.
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "core/error.h"
#include "core/parallel.h"
#include "integer_range.h"
#include "mesh/mesh_io.h"
#include "metrics/baked_values.h"
#include "output/atomic_file.h"
#include "output/image_png.h"
#include "output/preview.h"

namespace aobox::cli {

void add_render_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    std::string input, output;
    PreviewOptions preview;
    std::string up = "y";
    int threads = 0;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("render", "Render a baked mesh (or a compare heatmap) to a PNG preview");
  cmd->add_option("baked", args->input, "Baked mesh (.ply with 'ao', or .obj with v x y z r g b)")->required();
  cmd->add_option("-o,--output", args->output, "Output image (.png)")->required();
  cmd->add_option("--width", args->preview.width, "Image width in pixels")
      ->check(IntegerRange(1, 16384))
      ->capture_default_str();
  cmd->add_option("--height", args->preview.height, "Image height in pixels")
      ->check(IntegerRange(1, 16384))
      ->capture_default_str();
  cmd->add_option("--up", args->up, "The mesh's up axis: y (scans) or z (CAD, Blender)")
      ->check(CLI::IsMember({"y", "z"}))
      ->capture_default_str();
  cmd->add_option("--azimuth", args->preview.azimuth_degrees,
                  "Camera degrees round the up axis from the front (180 = from behind)")
      ->capture_default_str();
  cmd->add_option("--elevation", args->preview.elevation_degrees, "Camera degrees above the horizon (-89..89)")
      ->check(CLI::Range(-89.0, 89.0))
      ->capture_default_str();
  cmd->add_flag("--heatmap", args->preview.heatmap,
                "The values are errors (aobox compare --heatmap): colour |value|, blue 0 .. red at --scale");
  cmd->add_option("--scale", args->preview.heatmap_scale, "With --heatmap: |error| shown as full red")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  cmd->add_flag("--cull-backfaces", args->preview.cull_backfaces,
                "See through faces turned away from the camera (look into a room from outside)");
  cmd->add_option("--threads", args->threads, "Worker threads (0 = all cores)")
      ->check(IntegerRange(0, 1024))
      ->capture_default_str();

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    if (file_suffix(args->output) != "png") throw file_error(ErrorCode::usage, args->output, "output must end in .png");
    ensure_writable_target(args->output);
    ensure_not_same_file(args->input, args->output);
    ThreadLimit limit(args->threads);
    BakedMesh baked = read_baked_accessibility(args->input);
    PreviewOptions options = args->preview;
    options.up = args->up == "z" ? UpAxis::z : UpAxis::y;
    if (want_progress(common)) options.progress = make_terminal_progress_bar();
    RgbImage image = render_preview(baked.mesh, baked.accessibility, options);
    write_png(args->output, image);
    if (common.verbose) {
      if (options.heatmap)
        fmt::print(stderr, "aobox: {} x {} heatmap, |error| 0 = blue .. {:g} = red, {} threads\n", image.width,
                   image.height, options.heatmap_scale, limit.threads());
      else
        fmt::print(stderr, "aobox: {} x {} preview, {} threads\n", image.width, image.height, limit.threads());
    }
    return 0;
  });
}

}  // namespace aobox::cli
