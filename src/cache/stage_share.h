// How a cache stage that loops over independent points is shared among MPI
// ranks (distribute/work_share.h): the points it works on, listed in index
// order (the spatial order), are cut into contiguous ranges of equal count;
// each rank runs the stage on its range and the ranks exchange what the
// stage wrote of those points, so every rank continues with the state one
// process would have. Each point's result depends only on the point, the
// stage's inputs and the seed, so no value depends on the number of ranks.
#pragma once

#include <atomic>
#include <cstdint>
#include <vector>

#include "cache/cache_context.h"
#include "cache/cache_stages.h"

namespace aobox {

// The points of `selected`, in index order.
std::vector<uint32_t> listed_points(const PointSelection& selected);

// This rank's part of a stage's points: its range [begin, end) of `listed`
// and the same points as a selection. Without exchanges, all of them.
struct StageShare {
  std::vector<uint32_t> listed;
  size_t begin = 0, end = 0;
  PointSelection mine;
};
StageShare share_stage(const CacheContext& ctx, const PointSelection& selected);

// Adds the other ranks' part of a counter: `before` is its value before the
// stage, so the stage's own increments are counted once.
void add_other_ranks(const WorkShare& share, std::atomic<uint64_t>& counter, uint64_t before);

}  // namespace aobox
