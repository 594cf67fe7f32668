#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "commands.h"
#include "core/error.h"
#include "ignored_options.h"
#include "integer_range.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"
#include "output/mesh_writer.h"
#include "subdivision/subdivision.h"

namespace aobox::cli {

void add_subdivision_options(CLI::App& cmd, SubdivisionCliArgs& args) {
  cmd.add_option("--scheme", args.scheme,
                 "Subdivision scheme: auto (loop for all-triangle meshes, catmark otherwise), loop, catmark, bilinear")
      ->check(CLI::IsMember({"auto", "loop", "catmark", "bilinear"}))
      ->capture_default_str();
  cmd.add_option("--boundary", args.boundary,
                 "Open boundaries: corner (sharp edges, corners pinned), edge (sharp edges, smooth corners), "
                 "none (boundary faces dropped)")
      ->check(CLI::IsMember({"edge", "corner", "none"}))
      ->capture_default_str();
  cmd.add_flag("--limit", args.options.limit, "Move vertices onto the limit surface and use its normals");
  cmd.add_option("--max-faces", args.options.max_faces,
                 "Refuse a subdivision that would make more faces than this (checked before allocating)")
      ->check(IntegerRange(1, kMaxSubdividedFacesCeiling))
      ->capture_default_str();
}

SubdivisionOptions SubdivisionCliArgs::resolve(int levels) const {
  SubdivisionOptions o = options;
  o.levels = levels;
  o.scheme = parse_subdivision_scheme(scheme);
  o.boundary = parse_subdivision_boundary(boundary);
  return o;
}

void print_subdivision_stats(const std::string& input, const SubdivisionStats& s) {
  fmt::print(stderr, "aobox: {}: {} subdivision, topology {:.3f}s, limit {:.3f}s, total {:.3f}s, ~{:.1f} MB\n", input,
             to_string(s.scheme), s.topology_seconds, s.limit_seconds, s.total_seconds, double(s.peak_bytes) / 1e6);
  for (const SubdivisionLevelStats& l : s.levels)
    fmt::print(stderr, "aobox:   level {}: {} faces, {} vertices, interpolation {:.3f}s, ~{:.1f} MB\n", l.level,
               l.faces, l.vertices, l.seconds, double(l.bytes) / 1e6);
}

void add_subdivide_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  struct Args {
    std::string input, output;
    int levels = 1;
    bool ascii = false;
    SubdivisionCliArgs subdivision;
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("subdivide", "Subdivide a mesh (OpenSubdiv) and write it without baking");
  cmd->add_option("mesh", args->input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("-o,--output", args->output, "Output mesh (.ply or .obj; .obj keeps UVs)")->required();
  cmd->add_option("--levels", args->levels, "Subdivision levels (each multiplies the face count by about 4)")
      ->required()
      ->check(IntegerRange(0, kMaxSubdivisionLevels));
  add_subdivision_options(*cmd, args->subdivision);
  cmd->add_flag("--ascii", args->ascii, "Write ascii PLY instead of binary");

  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    std::string suffix = file_suffix(args->output);
    if (suffix != "ply" && suffix != "obj")
      throw file_error(ErrorCode::usage, args->output, "unknown output format (aobox writes .ply and .obj meshes)");
    ensure_not_same_file(args->input, args->output);
    ensure_writable_target(args->output);
    warn_ignored_options(*cmd, {{suffix == "obj", {"--ascii"}, "for an OBJ output (OBJ is text; it is for PLY)"}},
                         common.quiet);
    SubdivisionOptions options = args->subdivision.resolve(args->levels);
    Mesh mesh = read_mesh(args->input);
    SubdivisionStats stats;
    mesh = subdivide(mesh, options, &stats, args->input);
    if (!common.quiet)
      for (const std::string& w : stats.warnings)
        fmt::print(stderr, "aobox warning: {}: OpenSubdiv: {}\n", args->input, w);
    if (common.verbose) print_subdivision_stats(args->input, stats);
    MeshWriteOptions write_options;
    write_options.ascii = args->ascii;
    write_options.comment = std::string("aobox ") + AOBOX_VERSION +
                            " subdivide levels=" + std::to_string(options.levels) +
                            " scheme=" + to_string(stats.scheme) + " boundary=" + to_string(options.boundary) +
                            (options.limit ? " limit" : "");
    write_mesh(args->output, mesh, vertex_normals(mesh), write_options);
    return 0;
  });
}

}  // namespace aobox::cli
