// Lightmap texel sample points from a mesh's UV set (docs/lightmaps.md).
//
// Every triangle is rasterised conservatively in texel space: a texel whose
// square the triangle touches (overlap of positive area) gets a sample, so
// slivers thinner than a texel still get their texels. A sample's point is
// the texel centre when a triangle covers it, else the nearest point of the
// touching triangles (in UV space), mapped to 3D with the barycentrics. With
// supersampling S the same is done at S x S sub-texel positions.
//
// Texel space: x = u * width, y = (1 - v) * height, so row 0 is the top of the
// image (v = 1) as image files store it, and texel (x, y) covers
// [x, x + 1] x [y, y + 1].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "core/progress.h"
#include "mesh/mesh.h"
#include "points/sample_points.h"
#include "tracing/scene.h"

namespace aobox {

enum class TexelNormals { smooth, face };
const char* to_string(TexelNormals normals);

struct TexelOptions {
  int width = 1024, height = 1024;  // texels
  int supersample = 1;              // S: S x S samples per texel, averaged
  TexelNormals normals = TexelNormals::smooth;
};

struct TexelStats {
  size_t triangles_without_uv = 0;     // a corner without a texture coordinate: not rasterised
  size_t triangles_degenerate_uv = 0;  // zero area in UV space: not rasterised
  size_t corners_outside_unit = 0;     // UV corners outside [0, 1]^2 (their texels outside the image are dropped)
  size_t covered_texels = 0;
  size_t centre_outside_texels = 0;  // covered texels whose centre no triangle covers (nearest point used)
  size_t overlapping_texels = 0;     // texel centre covered by triangles of two or more charts
  size_t charts = 0;                 // UV-connected triangle groups
  size_t seam_edges = 0;             // mesh edges whose two sides have different UVs
  size_t seam_links = 0;             // texel pairs linked across seams
  size_t inside_texels = 0;          // sample point inside other geometry (set by mark_texels_inside)
  size_t inside_rays_traced = 0;     // rays the inside test traced (half of them, on most texels)
};

struct TexelPoints {
  int width = 0, height = 0, supersample = 1;
  std::vector<uint32_t> texels;  // covered texels, index y * width + x, ascending
  std::vector<int32_t> slot;     // per image texel: index into `texels`, or -1 when empty
  std::vector<uint32_t> chart;   // per covered texel: the chart of its centre sample
  // Samples: covered texel i owns samples i * S^2 .. (i + 1) * S^2 - 1.
  // Neighbours: the other samples of the texel, the same sub-sample of the
  // 8 adjacent texels of the same chart, and of the texels across UV seams.
  // Spacing: the texel footprint in world units.
  SamplePoints points;
  std::vector<uint32_t> sample_triangle;  // per sample: triangle index of the triangulation
  // Per triangle of the triangulation: its unit normal turned to its front,
  // the side its vertex normals point to (their sum; the winding's side when
  // they sum to zero); zero for a triangle of zero area. The face normal of
  // TexelNormals::face, and what the inside test calls a back face.
  std::vector<Vec3f> triangle_normal;
  TexelStats stats;

  size_t samples_per_texel() const { return size_t(supersample) * size_t(supersample); }
};

// Builds the texel samples. `triangulation` must be triangulate(mesh) (the
// triangle order of the traced scene); each triangle's UVs are read through
// its source corners. `vertex_normals` one per vertex. Throws aobox::Error
// (invalid_input) when the mesh has no texture coordinates.
TexelPoints texel_points(const Mesh& mesh, const Triangulation& triangulation, const std::vector<Vec3f>& vertex_normals,
                         const SceneFrame& frame, const TexelOptions& options);

// Marks covered texels whose sample point lies inside other geometry. From
// the texel's sample nearest its centre (points.points, in the scene's local
// frame), offset along its normal, `rays` rays of unbounded length go in
// cosine-distributed directions over the hemisphere of that normal (one
// Hammersley set, the same for every texel); the texel is inside when more
// than half of them hit a triangle from behind (moving along its
// points.triangle_normal). A texel whose sample has no normal is never
// inside. The rays go in chunks that stop once the answer is settled: 8
// at most texels, 9 at one inside geometry, 16 at most (the answer is that
// of all 16). `scene` must be built from the triangulation of texel_points.
// Returns one byte per covered texel (1 = inside) and sets
// points.stats.inside_texels and inside_rays_traced; with rays_per_texel,
// also what each texel traced.
std::vector<uint8_t> mark_texels_inside(const TracedScene& scene, TexelPoints& points, int rays = 16,
                                        std::vector<uint16_t>* rays_per_texel = nullptr);

// The same test of the listed samples of `points` (triangle_normal as
// TexelPoints::triangle_normal): per listed sample 1 = inside, and in
// `traced` the rays it traced. What the cache's lazy test runs on the
// texels it computes, without copying their samples.
std::vector<uint8_t> samples_inside(const TracedScene& scene, const SamplePoints& points,
                                    const std::vector<Vec3f>& triangle_normal, const std::vector<uint32_t>& samples,
                                    int rays, std::vector<uint16_t>& traced);

// The points listed in `keep` (ascending), with neighbours remapped (those
// not kept dropped).
SamplePoints subset_points(const SamplePoints& points, const std::vector<uint32_t>& keep);

}  // namespace aobox
