// The input side of every bake and sweep, in one place: load -> subdivide ->
// (lightmap layout) -> check -> traced scene -> sample points (vertices, or
// the texels of a lightmap with the inside test). `aobox bake`, `aobox bake
// --texels` and `aobox sweep` all call prepare_input(), so they bake the same
// points from the same mesh.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bake/lightmap_bake.h"
#include "mesh/mesh_check.h"
#include "mesh/unit_frame.h"
#include "points/sample_points.h"
#include "subdivision/subdivision.h"
#include "tracing/scene.h"

namespace aobox {

struct InputOptions {
  std::string path;                // the mesh file; named in errors
  SubdivisionOptions subdivision;  // applied right after loading; levels 0 = off
  LightmapOptions lightmap;        // texels > 0: lightmap samples instead of vertex points
  bool lazy_inside = false;        // lightmaps: leave the inside test to the bake (build_lightmap_samples)
};

// Wall-clock seconds per phase. `load` is the whole load phase as reports
// show it (read, layout and check, not subdivide); `unwrap` is the layout's
// part of it. `build` is the whole build phase (scene and points); `texels`
// and `inside` are the lightmap's parts of it.
struct InputSeconds {
  double load = 0, subdivide = 0, unwrap = 0, build = 0, texels = 0, inside = 0;
};

struct PreparedInput {
  Mesh mesh;                   // as loaded, subdivided and (with --unwrap) laid out; what the output writes
  std::vector<Vec3f> normals;  // per vertex, from check_mesh (zero where a vertex has none)
  UnitFrame unit;              // the power of two the mesh was scaled by (mesh/unit_frame.h)
  MeshCheck check;
  SubdivisionStats subdivision;  // empty levels when not subdivided
  // Lightmap inputs: the unwrap's and the texels' statistics and seconds
  // (what lightmap_layout and build_lightmap_samples set).
  LightmapStats lightmap;
  InputSeconds seconds;

  bool texels = false;                        // a lightmap input (options.lightmap.texels > 0)
  std::unique_ptr<TracedScene> vertex_scene;  // vertex inputs
  SamplePoints vertex_points;                 // vertex inputs: one point per vertex
  LightmapSamples lightmap_samples;           // lightmap inputs: scene, texels, inside, samples

  const TracedScene& scene() const { return texels ? *lightmap_samples.scene : *vertex_scene; }
  const SamplePoints& points() const { return texels ? lightmap_samples.points : vertex_points; }
};

// Throws aobox::Error as read_mesh, subdivide, lightmap_layout and the
// texel points do. Runs on the caller's thread limit.
PreparedInput prepare_input(const InputOptions& options);

}  // namespace aobox
