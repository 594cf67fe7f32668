// A stage of the texel gather (texel_gather.h): the texels no cell filled,
// read from their neighbours on the mesh where those agree, else estimated
// and checked by a probe of their own; the rest are computed by the gather.
#pragma once

#include "cache/texel_image.h"
#include "tracing/scene.h"

namespace aobox {

// The border texels no cell filled: read from their computed mesh
// neighbours where those agree, then from their known ones where a probe
// confirms it. Only the unknown texels are visited: after the last level
// there are usually none (the cellar's second pass over its 1024^2 image
// and the probes' set-up cost 4% of its bake).
void fill_border_texels(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                        const TexelGatherOptions& options, TexelImage& image, TexelGatherStats& stats);

}  // namespace aobox
