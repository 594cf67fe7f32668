// The near field of each computed point (METHOD.md section 5): which of the
// point's own direction cells are blocked within its near radius, the part of
// the hemisphere the corners' buffers skip. Empty, and free, when the box
// visibility test finds nothing above the point's horizon within the radius;
// otherwise traced coarse to fine: one short ray per block of 2 x 2 cells,
// then one per cell in the blocks that hit and their neighbours. Also the
// point's harmonic mean distance to its occluders, from 16 cosine-distributed
// rays that double as coarse samples.
//
// Reads: the context, the selected points' CornerUses (keys only) and their buffers' positions and t_start.
// Writes: NearFields of the selected points (slots given here); counters
// rays_near, near_empty and box_tests.
//
// Shared (ctx.share): MPI ranks split the selected points (stage_share.h)
// and exchange what this stage wrote of them.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"
#include "core/progress.h"

namespace aobox {

// Empty near fields for n points.
NearFields make_near_fields(const CacheContext& ctx);

// The near radius of p: it reaches past what every corner's buffer skips
// (the buffer's t_start plus its distance from p), and at most D.
float near_radius(const CacheContext& ctx, const CornerUses& uses, const BufferStore& store, size_t p);

// Traces the near fields of the selected points.
void trace_near_fields(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                       const BufferStore& store, NearFields& near, CacheCounters& counters,
                       const ProgressCallback& progress);

}  // namespace aobox
