#include <CLI/CLI.hpp>
#include <fmt/core.h>
#include <memory>
#include <nlohmann/json.hpp>

#include "bake/bake_job.h"
#include "commands.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"

namespace aobox::cli {

void add_info_command(CLI::App& app, const CommonFlags&, Runners& runners) {
  struct Args {
    std::string input;
    std::string format = "text";
  };
  auto args = std::make_shared<Args>();
  CLI::App* cmd = app.add_subcommand("info", "Print a mesh's counts, checks, bounds, normals and UVs");
  cmd->add_option("mesh", args->input, "Input mesh (.obj, .ply, .off, .stl)")->required();
  cmd->add_option("--format", args->format, "text or json")->check(CLI::IsMember({"text", "json"}))->capture_default_str();

  runners.push_back([cmd, args]() -> int {
    if (!*cmd) return -1;
    Mesh mesh = read_mesh(args->input);
    MeshCheck c = check_mesh(mesh);
    if (args->format == "json") {
      nlohmann::json j = {{"file", args->input},
                          {"vertices", c.vertices},
                          {"faces", c.faces},
                          {"triangles", c.triangles},
                          {"non_triangle_faces", c.non_triangle_faces},
                          {"components", c.components},
                          {"boundary_edges", c.boundary_edges},
                          {"bounds_min", {c.bounds.lo.x, c.bounds.lo.y, c.bounds.lo.z}},
                          {"bounds_max", {c.bounds.hi.x, c.bounds.hi.y, c.bounds.hi.z}},
                          {"diagonal", c.bounds.diagonal()},
                          {"has_file_normals", c.has_file_normals},
                          {"has_uvs", c.has_texcoords},
                          {"degenerate_faces", c.degenerate_faces},
                          {"duplicate_vertices", c.duplicate_vertices},
                          {"unreferenced_vertices", c.unreferenced_vertices},
                          {"non_manifold_edges", c.non_manifold_edges},
                          {"vertices_without_normal", c.vertices_without_normal},
                          {"file_normals_replaced", c.file_normals_replaced},
                          {"read_notes", c.read_notes}};
      fmt::print("{}\n", j.dump(2));
      return 0;
    }
    fmt::print("file:                  {}\n", args->input);
    fmt::print("vertices:              {}\n", c.vertices);
    fmt::print("faces:                 {} ({} triangles after triangulation, {} non-triangles)\n", c.faces,
               c.triangles, c.non_triangle_faces);
    fmt::print("parts:                 {}\n", c.components);
    fmt::print("boundary edges:        {}\n", c.boundary_edges);
    fmt::print("bounds:                [{:.6g}, {:.6g}, {:.6g}] .. [{:.6g}, {:.6g}, {:.6g}] (diagonal {:.6g})\n",
               c.bounds.lo.x, c.bounds.lo.y, c.bounds.lo.z, c.bounds.hi.x, c.bounds.hi.y, c.bounds.hi.z,
               c.bounds.diagonal());
    fmt::print("normals:               {}\n", c.has_file_normals ? "from file" : "none (computed when baking)");
    fmt::print("uvs:                   {}\n", c.has_texcoords ? "yes" : "no");
    fmt::print("degenerate faces:      {}\n", c.degenerate_faces);
    fmt::print("duplicate vertices:    {}\n", c.duplicate_vertices);
    fmt::print("unreferenced vertices: {}\n", c.unreferenced_vertices);
    fmt::print("non-manifold edges:    {}\n", c.non_manifold_edges);
    fmt::print("vertices w/o normal:   {}\n", c.vertices_without_normal);
    std::string w = warning_summary(c);
    fmt::print("warnings:              {}\n", w.empty() ? "none" : w);
    return 0;
  });
}

}  // namespace aobox::cli
