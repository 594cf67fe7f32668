// Which part of a bake's work this process does, and how the parts meet:
// one process does everything; the ranks of an MPI job (rank_exchange.h)
// split the item-parallel stages and exchange their results; farm shards
// (--shard i/N) split only the final stages and never talk, a merge joins
// their parts (bake/shard_part.h).
//
// Every split is a contiguous range of items in a fixed order (the points in
// spatial order, buffers, listed texels), the same on every rank, and every
// item's result depends only on the item and the seed, never on who
// computed it: so no output value depends on the number of ranks.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "distribute/rank_exchange.h"

namespace aobox {

class WorkShare {
 public:
  WorkShare() = default;  // one process: share 0 of 1
  static WorkShare of_ranks(RankExchange& ranks);
  static WorkShare of_shard(int index, int count);

  int index() const { return index_; }
  int count() const { return count_; }
  // MPI ranks: split the stages others read, and exchange their results.
  bool exchanges() const { return exchange_ != nullptr && count_ > 1; }
  // Farm shards: split only the final stages; nothing is exchanged.
  bool is_shard() const { return exchange_ == nullptr && count_ > 1; }
  RankExchange* exchange() const { return exchange_; }

  // Share `share`'s contiguous part [begin, end) of `items` items (the
  // first items % count shares one item larger).
  std::pair<size_t, size_t> range(size_t items, int share) const;
  std::pair<size_t, size_t> range(size_t items) const { return range(items, index_); }

 private:
  int index_ = 0, count_ = 1;
  RankExchange* exchange_ = nullptr;
};

// The share of a single process (a default argument for the stages).
const WorkShare& whole_work();

// With exchanges(): each rank's slice [begin, end) of `data`, sent to every
// rank, so that all hold every slice. Slices must not overlap. A no-op otherwise.
void exchange_byte_slices(const WorkShare& share, uint8_t* data, size_t element_bytes, size_t begin, size_t end);

template <class T>
void exchange_slices(const WorkShare& share, std::vector<T>& data, size_t begin, size_t end) {
  exchange_byte_slices(share, reinterpret_cast<uint8_t*>(data.data()), sizeof(T), begin, end);
}

// With exchanges(): `value` of every rank, in rank order; otherwise {value}.
std::vector<double> gather_from_ranks(const WorkShare& share, double value);
// The sum of `value` over the ranks (the value itself without exchanges).
uint64_t sum_over_ranks(const WorkShare& share, uint64_t value);

}  // namespace aobox
