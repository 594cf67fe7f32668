#include "distribute/work_share.h"

#include <cstring>

#include "core/error.h"

namespace aobox {

WorkShare WorkShare::of_ranks(RankExchange& ranks) {
  WorkShare share;
  share.index_ = ranks.rank();
  share.count_ = ranks.size();
  share.exchange_ = &ranks;
  return share;
}

WorkShare WorkShare::of_shard(int index, int count) {
  if (count < 1 || index < 0 || index >= count)
    throw Error(ErrorCode::usage,
                "--shard i/N needs 0 <= i < N, got " + std::to_string(index) + "/" + std::to_string(count));
  WorkShare share;
  share.index_ = index;
  share.count_ = count;
  return share;
}

std::pair<size_t, size_t> WorkShare::range(size_t items, int share) const {
  const size_t n = size_t(count_), s = size_t(share);
  const size_t base = items / n, larger = items % n;
  const size_t begin = s * base + std::min(s, larger);
  return {begin, begin + base + (s < larger ? 1 : 0)};
}

const WorkShare& whole_work() {
  static const WorkShare one;
  return one;
}

namespace {

// A slice on the wire: its first element and element count, then its bytes.
struct SliceHeader {
  uint64_t begin, count;
};

}  // namespace

void exchange_byte_slices(const WorkShare& share, uint8_t* data, size_t element_bytes, size_t begin, size_t end) {
  if (!share.exchanges()) return;
  const size_t bytes = (end - begin) * element_bytes;
  std::vector<uint8_t> mine(sizeof(SliceHeader) + bytes);
  const SliceHeader header{begin, end - begin};
  std::memcpy(mine.data(), &header, sizeof header);
  if (bytes) std::memcpy(mine.data() + sizeof header, data + begin * element_bytes, bytes);
  const std::vector<std::vector<uint8_t>> all = share.exchange()->all_gather(mine);
  for (int r = 0; r < share.count(); ++r) {
    if (r == share.index()) continue;
    const std::vector<uint8_t>& theirs = all[size_t(r)];
    SliceHeader h;
    std::memcpy(&h, theirs.data(), sizeof h);
    if (h.count) std::memcpy(data + h.begin * element_bytes, theirs.data() + sizeof h, h.count * element_bytes);
  }
}

std::vector<double> gather_from_ranks(const WorkShare& share, double value) {
  if (!share.exchanges()) return {value};
  std::vector<uint8_t> mine(sizeof value);
  std::memcpy(mine.data(), &value, sizeof value);
  std::vector<double> out;
  for (const std::vector<uint8_t>& bytes : share.exchange()->all_gather(mine)) {
    double v;
    std::memcpy(&v, bytes.data(), sizeof v);
    out.push_back(v);
  }
  return out;
}

uint64_t sum_over_ranks(const WorkShare& share, uint64_t value) {
  uint64_t sum = 0;
  for (double v : gather_from_ranks(share, double(value))) sum += uint64_t(v);
  return sum;
}

}  // namespace aobox
