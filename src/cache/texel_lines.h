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

// A texel midway between two known texels h texels away on a line through
// it (a row, a column or a diagonal of the image), facing its way and close
// to it in 3D (corner_serves), is estimated as their mean when they agree
// within a share of the spread; of several such pairs, the closest
// agreeing.
//
// The last level (h = 1) reads its texels as interpolated ones, within half
// the spread. On the FZK house lightmap (2048^2, D = 10%) the computed
// texels fell by a quarter (343 k -> 260 k) and the RMSE over every texel
// against 512 rays went from 0.00966 to 0.00960; the whole spread gave
// 0.00968 at 2% fewer rays, 1.5 times it 0.00986 (docs/lightmaps.md).
constexpr float kLineSpreadShare = 0.5f;
// A coarser level (h = s / 2) reads its new lattice texels between the
// corners of their split cell, within a quarter of the spread, and they
// serve as corners of the cells below (kReadAlongLine). Cellar 1024^2:
// rays per sample 28.9 -> 23.7, RMSE against 1024 rays 0.00777 -> 0.00790;
// house 25.1 -> 22.4, 0.00960 -> 0.00969. In one round (no second round
// for the centres), a tenth of the spread saved half as many rays as a
// quarter, and half of the spread cost 2.7% more error on the cellar.
constexpr float kLatticeLineSpreadShare = 0.25f;

// The estimate of texel t from the texels h away, or < 0 when no pair on a
// line agrees; cos_normal = cos(options.normal_degrees).
float line_estimate(const SamplePoints& points, const TexelGatherOptions& options, const TexelImage& image, size_t t,
                    int h, float cos_normal);

// Estimates each unknown texel of `texels` it can along a line (h texels
// either side) and gives those its probe confirms their estimate and the
// state `confirmed`. Returns the texels probed.
size_t fill_along_lines(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                        const TexelGatherOptions& options, const std::vector<uint32_t>& texels, int h,
                        TexelState confirmed, TexelImage& image, TexelGatherStats& stats);

}  // namespace aobox
