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

// A texel estimated from its neighbours is checked with a probe: kProbeRays
// Monte Carlo rays of its own (spread over its samples when supersampled),
// an eighth of a computed sample's at the default preset. The estimate stands when the probe is within
// kProbeTolerance of it; otherwise the texel stays unknown and is computed
// in full. The probe catches what the neighbours cannot see: a texel at a
// contact or in a crevice one texel wide reads 0.5 below all of its
// neighbours. On the cellar (1024^2, D = 10%), border texels without the
// probe: max error 0.55, RMSE 0.0106; 8 rays within 0.3: max 0.39; 16 rays
// within 0.12 to 0.2 (and 32 within 0.12): max 0.25 as before the probes,
// RMSE 0.0079 against 0.0076, computed texels 32.5% -> 25.8%
// (docs/lightmaps.md; Lightmap.ProbedBorderTexelsStayWithinTheirProbe).
constexpr uint32_t kProbeRays = 16;
constexpr float kProbeTolerance = 0.15f;

// Probes texels[i] for every i with estimate[i] >= 0 (in one Monte Carlo
// batch, seeded apart from the computed texels; split among MPI ranks) and
// gives those the probe confirms their estimate and the state `confirmed`.
// Adds the probes' rays to stats.rays; returns the texels probed.
size_t keep_probed_estimates(const TracedScene& scene, const SamplePoints& points, const TexelGrid& grid,
                             const TexelGatherOptions& options, const std::vector<uint32_t>& texels,
                             const std::vector<float>& estimate, TexelState confirmed, TexelImage& image,
                             TexelGatherStats& stats);

}  // namespace aobox
