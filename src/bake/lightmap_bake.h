// Lightmap mode of a bake (`aobox bake --texels N`): texel sample points
// instead of vertices, the same two bakers, an image out (docs/lightmaps.md).
#pragma once

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "cache/ambient_cache.h"
#include "distribute/work_share.h"
#include "output/lightmap.h"
#include "points/texel_points.h"
#include "points/unwrap.h"

namespace aobox {

struct LightmapOptions {
  int texels = 0;         // lightmap width = height; 0 = a vertex bake
  int padding = 16;       // texels of dilation around the charts; kPaddingAll = every empty texel
  bool half = false;      // EXR: half-float Y
  bool coverage = false;  // EXR A / PNG alpha channel with the coverage
  int png_bits = 8;       // PNG: 8 or 16
  bool srgb = false;      // PNG: sRGB-encoded values
  int supersample = 1;    // S x S samples per texel
  TexelNormals normals = TexelNormals::smooth;
  int uv_set = -1;       // 0, 1 (glTF TEXCOORD_1), or -1 = kUvSetPreferSecond (gltf_io.h): 1 when the file has it
  bool unwrap = false;   // make a new layout and write OUT_unwrapped.obj beside the lightmap
  int inside_rays = 16;  // rays per texel for the inside-geometry test (0 = off)
};

struct LightmapStats {
  TexelStats texels;
  size_t samples = 0;  // points baked
  size_t padded_texels = 0;
  size_t filled_without_value = 0;  // marked inside but no neighbour had a value
  double seconds_unwrap = 0, seconds_texels = 0, seconds_inside = 0, seconds_assemble = 0;
  std::string unwrapped_mesh;  // path written with --unwrap, else ""
  int uv_set = 0;              // the UV set baked with (Mesh::uv_set)
  UnwrapStats unwrap;
};

// The pieces of a lightmap bake that `aobox sweep --texels` runs too, so the
// sweep bakes exactly the samples `aobox bake --texels` bakes.

// Throws aobox::Error (usage) unless texels <= 16384 and uv_set is 0, 1 or -1.
void check_lightmap_options(const LightmapOptions& options);

// The layout step of the load phase: with --unwrap, `mesh` with a new UV
// layout (stats.unwrap, stats.seconds_unwrap); else `mesh` itself, which must
// have UVs. Throws aobox::Error (invalid_input) naming `input` and --unwrap.
Mesh lightmap_layout(Mesh mesh, const std::string& input, const LightmapOptions& options, LightmapStats& stats);

struct LightmapSamples {
  Triangulation triangulation;         // of the mesh, in the traced scene's triangle order
  std::unique_ptr<TracedScene> scene;  // what every bake traces
  TexelPoints texels;                  // the covered texels (texels.points is empty: see `points`)
  std::vector<uint8_t> inside;         // per covered texel: 1 = inside other geometry, not baked
  SamplePoints points;                 // the samples of the texels baked, texel by texel
  // Per covered texel: its first sample in `points`, or UINT32_MAX when it has none.
  std::vector<uint32_t> first_sample;
  // Lazy inside test (the cache): every texel has samples, and the bake tests
  // only the texels it computes, with this many rays each.
  bool inside_tested = true;
  int inside_rays = 16;
};

// The cache's lightmap bake: the texel gather (cache/texel_gather.h) over
// the samples. Fills the texel fields of `stats`. When the samples were
// built with lazy_inside, marks the computed texels found inside geometry in
// samples.inside (interpolated texels are not tested: their corners read
// as outside, by the test or by their brightness: texel_gather.cpp).
// With a share of MPI ranks, the gather's computed texels are split among
// them; a shard's `share_stats` gets the samples and inside texels it holds.
struct ShareStats;
std::vector<float> bake_lightmap_cache(LightmapSamples& samples, const CacheOptions& cache,
                                       const ProgressCallback& progress, CacheStats* stats,
                                       const WorkShare& share = whole_work(), ShareStats* share_stats = nullptr);

// The build phase: the traced scene, the texel samples and the inside test.
// Sets stats.texels, stats.samples, stats.seconds_texels and stats.seconds_inside.
// With lazy_inside the inside test is left to the bake (bake_lightmap_cache
// tests the texels it computes): every covered texel gets its samples.
LightmapSamples build_lightmap_samples(const Mesh& mesh, const std::vector<Vec3f>& normals,
                                       const LightmapOptions& options, LightmapStats& stats, bool lazy_inside = false);

// The image from one value per sample of `samples.points`: each baked texel
// the mean of its samples, each texel inside geometry in state `filled` with
// value 0 (fill_marked_texels gives it its neighbours' mean), the rest empty.
// `mean_baked`, when given, receives the mean over the baked texels.
Lightmap lightmap_from_samples(const LightmapSamples& samples, const std::vector<float>& accessibility,
                               double* mean_baked = nullptr);

// "OUT_unwrapped.obj" for the lightmap OUT.exr / OUT.png.
std::string unwrapped_mesh_path(const std::string& lightmap_path);

// The warnings of a lightmap bake (overlaps, UVs outside [0, 1], inside
// texels), "" when there are none.
std::string lightmap_warning_summary(const LightmapStats& stats);

}  // namespace aobox
