// Usable corners (METHOD.md step 4): a corner's buffer serves a point only
// if nothing lies between them. One segment ray from the point to each of
// its corners, for the points whose near field is not empty (an empty near
// field has nothing above the horizon within the near radius, which reaches
// every corner).
//
// Reads: the context, NearFields (which points were found empty), the buffers' positions.
// Writes: the weight of each hidden corner in the selected points' CornerUses
// (set to 0); counter rays_segment. Shared (ctx.share): MPI ranks split the
// selected points (stage_share.h) and exchange the weights.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"

namespace aobox {

void drop_hidden_corners(const CacheContext& ctx, const PointSelection& selected, const NearFields& near,
                         const BufferStore& store, CornerUses& uses, CacheCounters& counters);

}  // namespace aobox
