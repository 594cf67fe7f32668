// Lazy occlusion buffers (METHOD.md steps 3 and 5): a buffer cell is traced
// only if some selected point that uses the buffer has the cell in its
// hemisphere and open in its near field, and only once over all passes.
// Its rays start t_start from the corner (beyond the points' near fields)
// and a cell holds the fraction of its rays that escape. A buffer whose
// cells mostly hit back faces sits inside a closed solid and is read by no one.
//
// Reads: the context, the selected points' CornerUses and NearFields.
// Writes: BufferStore's traced state (open and traced bits, escaped rays,
// hit offsets, inside flags); counters cells_traced, rays_buffer and buffers_inside.
//
// Shared (ctx.share): MPI ranks trace a contiguous range of the buffers each
// and exchange what tracing wrote of them; every rank then holds every buffer.
#pragma once

#include "cache/cache_context.h"
#include "cache/cache_stages.h"
#include "core/progress.h"

namespace aobox {

// Gives the buffers that gather_corners added their (untraced, undecided) storage.
void grow_buffer_storage(const CacheContext& ctx, BufferStore& store);

void trace_buffers(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                   const NearFields& near, BufferStore& store, CacheCounters& counters,
                   const ProgressCallback& progress);

}  // namespace aobox
