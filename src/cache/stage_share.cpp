#include "cache/stage_share.h"

namespace aobox {

std::vector<uint32_t> listed_points(const PointSelection& selected) {
  std::vector<uint32_t> listed;
  for (size_t p = 0; p < selected.size(); ++p)
    if (selected[p]) listed.push_back(uint32_t(p));
  return listed;
}

StageShare share_stage(const CacheContext& ctx, const PointSelection& selected) {
  StageShare s;
  s.listed = listed_points(selected);
  if (!ctx.share.exchanges()) {
    s.end = s.listed.size();
    s.mine = selected;
    return s;
  }
  std::tie(s.begin, s.end) = ctx.share.range(s.listed.size());
  s.mine.assign(ctx.n, 0);
  for (size_t i = s.begin; i < s.end; ++i) s.mine[s.listed[i]] = 1;
  return s;
}

void add_other_ranks(const WorkShare& share, std::atomic<uint64_t>& counter, uint64_t before) {
  if (!share.exchanges()) return;
  const uint64_t own = counter.load() - before;
  counter += sum_over_ranks(share, own) - own;
}

}  // namespace aobox
