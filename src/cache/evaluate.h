// Evaluating the buffers with each point's own normal (METHOD.md step 5):
//
//   A = sum_k max(0, n.F_k) near_k sum_j w_j V_jk / sum_k max(0, n.F_k)
//
// over the cells k of the point's hemisphere that its near field leaves
// open, and its usable corners j. The normalisation makes an unoccluded
// point read exactly 1. A record also keeps its visibility per cell, which
// the points interpolating it evaluate with their own normals (sharing.h).
//
// Reads: the context, the selected points' CornerUses and NearFields, BufferStore.
// Writes: the selected points' PointResults (value, or needs_fallback when
// no usable corner serves them) and the visibility of the records among them.
//
// Shared (ctx.share): MPI ranks split the selected points (stage_share.h)
// and exchange what this stage wrote of them.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"
#include "core/progress.h"

namespace aobox {

void evaluate_points(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                     const NearFields& near, const BufferStore& store, Records& records, PointResults& results,
                     const ProgressCallback& progress);

}  // namespace aobox
