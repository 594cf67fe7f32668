// A simple automatic lightmap layout (`aobox bake --unwrap`): charts by
// normal clustering, each projected flat and packed with a margin into the
// unit square (docs/lightmaps.md).
#pragma once

#include <cstddef>

#include "mesh/mesh.h"

namespace aobox {

struct UnwrapOptions {
  int resolution = 1024;  // texels per side of the lightmap the layout is for
  int margin_texels = 4;  // empty texels kept between charts (and at the border)
};

struct UnwrapStats {
  size_t charts = 0;
  double scale = 0;        // UV units per world unit (the same for every chart)
  double fill = 0;         // fraction of the unit square covered by chart rectangles
  double texel_world = 0;  // world units per texel
};

// The mesh with new texture coordinates (one per chart and vertex); positions,
// normals and faces unchanged. Faces are grouped by the axis (+-x, +-y, +-z)
// nearest their normal; faces of one group joined across edges (vertices
// welded by position) that only those two faces have and that they run along
// in opposite directions form a chart, projected onto that axis' plane without
// mirroring or folding; charts' rectangles are shelf-packed, largest first, at the
// largest common scale that fits (bisection). Throws aobox::Error (usage)
// when the charts and their margins do not fit at options.resolution with
// the largest chart at least a texel across.
Mesh unwrap_mesh(const Mesh& mesh, const UnwrapOptions& options = {}, UnwrapStats* stats = nullptr);

}  // namespace aobox
