#include "bake/prepare_input.h"

#include "core/error.h"
#include "core/timer.h"
#include "mesh/mesh_io.h"

namespace aobox {

namespace {

// A layout that covers no texel (every triangle of zero UV area, as a mesh of
// degenerate faces has) would give an empty lightmap: refused instead.
Error nothing_in_the_lightmap(const std::string& path, const LightmapStats& stats) {
  const TexelStats& t = stats.texels;
  return file_error(ErrorCode::invalid_input, path,
                    "covers no texel of the lightmap (" + std::to_string(t.triangles_degenerate_uv) +
                        " triangles of zero UV area, " + std::to_string(t.triangles_without_uv) +
                        " without UVs, " + std::to_string(t.corners_outside_unit) +
                        " UV corners outside [0, 1]): nothing to bake");
}

}  // namespace

PreparedInput prepare_input(const InputOptions& options) {
  PreparedInput in;
  in.texels = options.lightmap.texels > 0;

  // Load phase: read, subdivide (timed on its own), lay out, check.
  Stopwatch clock;
  // Vertex bakes read no UVs for the bake itself: set 0, as the file has it.
  in.mesh = read_mesh(options.path, {in.texels ? options.lightmap.uv_set : 0});
  in.lightmap.uv_set = in.mesh.uv_set;
  // Scaled to unit size in double before anything becomes float (issue 17,
  // docs/stability.md); outputs get the file's positions back exactly.
  in.unit = to_unit_frame(in.mesh, options.path);
  if (options.subdivision.levels > 0) {
    Stopwatch subdivide_clock;
    in.mesh = subdivide(in.mesh, options.subdivision, &in.subdivision, options.path);
    in.seconds.subdivide = subdivide_clock.seconds();
  }
  // The mesh's geometry is final from here on.
  if (in.texels) {
    in.mesh = lightmap_layout(std::move(in.mesh), options.path, options.lightmap, in.lightmap);
    in.seconds.unwrap = in.lightmap.seconds_unwrap;
  }
  // Vertex points take the one-rings from the check; texel samples need none.
  VertexRings rings;
  in.check = check_mesh(in.mesh, &in.normals, in.texels ? nullptr : &rings);
  in.seconds.load = clock.seconds() - in.seconds.subdivide;

  // Build phase: the traced scene and the points.
  clock.restart();
  if (in.texels) {
    in.lightmap_samples =
        build_lightmap_samples(in.mesh, in.normals, options.lightmap, in.lightmap, options.lazy_inside);
    if (in.lightmap_samples.texels.texels.empty()) throw nothing_in_the_lightmap(options.path, in.lightmap);
    in.seconds.texels = in.lightmap.seconds_texels;
    in.seconds.inside = in.lightmap.seconds_inside;
  } else {
    in.vertex_scene = TracedScene::build(in.mesh, triangulate(in.mesh));
    in.vertex_points = vertex_points(in.mesh, in.normals, in.vertex_scene->frame(), std::move(rings));
  }
  in.seconds.build = clock.seconds();
  return in;
}

}  // namespace aobox
