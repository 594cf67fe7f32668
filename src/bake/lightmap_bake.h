// Lightmap mode of a bake (`aobox bake --texels N`): texel sample points
// instead of vertices, the same two bakers, an image out (docs/lightmaps.md).
#pragma once

#include <cstddef>
#include <string>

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
  int uv_set = 0;        // the meshes aobox reads carry one UV set: 0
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
  UnwrapStats unwrap;
};

// "OUT_unwrapped.obj" for the lightmap OUT.exr / OUT.png.
std::string unwrapped_mesh_path(const std::string& lightmap_path);

// The warnings of a lightmap bake (overlaps, UVs outside [0, 1], inside
// texels), "" when there are none.
std::string lightmap_warning_summary(const LightmapStats& stats);

}  // namespace aobox
