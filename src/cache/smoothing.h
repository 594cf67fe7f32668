// The second, wider gather: points that interpolated, and records within
// their reach, take the mean of the values within smooth_rings rings that
// face within 10 degrees and agree with their own within share_spread. What
// is left of the error of a point that interpolated is the buffers' sampling
// noise, which neighbouring points read from the same corners; a wider mean
// spreads it (measured in docs/cache.md). Points computed alone keep their
// own values: they are where the surface or the occlusion changes.
//
// Reads: the context, Records (slots, turn rates), NearFields' harmonic
// distances, Sharing's shared flags, PointResults.
// Writes: PointResults' values of the shared points and records.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"
#include "cache/mesh_rings.h"

namespace aobox {

void smooth_results(const CacheContext& ctx, const Records& records, const NearFields& near,
                    const Sharing& sharing, MeshRings& rings, PointResults& results);

}  // namespace aobox
