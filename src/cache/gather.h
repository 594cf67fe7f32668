// The gather over the mesh neighbourhood (METHOD.md step 6): for each
// selected point, the corners of its own box and of its neighbours' boxes,
// each with the tent weight of the box it came from, and only the corners in
// front of the point's tangent plane. The corners no earlier pass used get
// new buffers.
//
// Reads: the context (octree, points' neighbours).
// Writes: the selected points' rows of CornerUses (other points' rows are
// kept); new entries at the end of BufferStore's keys and buffers (their
// position, t_start and t_far; the traced state is grown by buffers.h).
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"

namespace aobox {

void gather_corners(const CacheContext& ctx, const PointSelection& selected, CornerUses& uses, BufferStore& store);

}  // namespace aobox
