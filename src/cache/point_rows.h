// Per-point lists built in parallel and stored as compressed rows, in point
// order at any thread count.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "core/parallel.h"

namespace aobox {

// Points are processed in blocks of this many so that per-block outputs can
// be concatenated in index order (determinism at any thread count).
constexpr size_t kPointBlock = 2048;

// Calls produce(i, out) for i in [0, count), which appends point i's items
// to out; the items end in `items`, point i's from offsets[i] to offsets[i + 1].
template <typename Item, typename Fn>
void build_point_rows(size_t count, std::vector<uint32_t>& offsets, std::vector<Item>& items, Fn&& produce) {
  size_t blocks = (count + kPointBlock - 1) / kPointBlock;
  std::vector<std::vector<Item>> per_block(blocks);
  std::vector<std::vector<uint32_t>> per_block_counts(blocks);
  parallel_for(blocks, 1, [&](size_t b, size_t e) {
    for (size_t blk = b; blk < e; ++blk) {
      size_t begin = blk * kPointBlock, end = std::min(count, begin + kPointBlock);
      for (size_t i = begin; i < end; ++i) {
        size_t before = per_block[blk].size();
        produce(i, per_block[blk]);
        per_block_counts[blk].push_back(uint32_t(per_block[blk].size() - before));
      }
    }
  });
  offsets.assign(count + 1, 0);
  size_t total = 0;
  for (auto& v : per_block) total += v.size();
  items.clear();
  items.reserve(total);
  size_t i = 0;
  for (size_t blk = 0; blk < blocks; ++blk) {
    items.insert(items.end(), per_block[blk].begin(), per_block[blk].end());
    for (uint32_t c : per_block_counts[blk]) {
      offsets[i + 1] = offsets[i] + c;
      ++i;
    }
    std::vector<Item>().swap(per_block[blk]);
  }
}

}  // namespace aobox
