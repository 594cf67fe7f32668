// A stage of the texel gather (texel_gather.h): texels read along a line.
// Across a contact shadow or a crease the values change within a texel or
// two; along it they stay. A cell over it fails, and the mesh neighbours of
// a texel there disagree, but the two texels on either side of it along
// the line agree. Such a texel is their mean, checked by a probe of its own
// (texel_border.h), instead of a computation of its own.
#pragma once

#include "cache/texel_image.h"
#include "tracing/scene.h"

namespace aobox {

// An unknown texel midway between two known (computed or interpolated)
// texels on a line through it, a row, a column or a diagonal of the image,
// agreeing within kLineSpreadShare of the spread, facing its way and close
// to it in 3D (corner_serves), is estimated as their mean; of several such
// pairs, the closest agreeing. Half the spread: the FZK house lightmap
// (2048^2, D = 10%) kept its RMSE over every texel against 512 rays (0.00966
// -> 0.00960) while its computed texels fell by a quarter (343 k -> 260 k);
// the whole spread gave 0.00968, 1.5 times it 0.00986 (docs/lightmaps.md).
constexpr float kLineSpreadShare = 0.5f;

// The estimate of texel t, or < 0 when no pair of texels on a line agrees.
float line_estimate(const SamplePoints& points, const TexelGatherOptions& options, const TexelImage& image, size_t t);

// Estimates every unknown texel it can along a line and keeps those its
// probe confirms. Returns the texels probed.
size_t fill_along_lines(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                        const TexelGatherOptions& options, TexelImage& image, TexelGatherStats& stats);

}  // namespace aobox
