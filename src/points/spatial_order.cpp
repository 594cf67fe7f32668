#include "points/spatial_order.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "core/morton.h"
#include "core/parallel.h"

namespace aobox {

std::vector<uint32_t> spatial_order(const std::vector<Vec3f>& positions) {
  const size_t n = positions.size();
  Box3f bounds;
  for (const Vec3f& p : positions) bounds.extend(p);
  const Vec3f lo = bounds.lo;
  const float extent = n ? max_component(bounds.hi - bounds.lo) : 0.0f;
  constexpr float kMaxCell = float((1u << 21) - 1);
  const float scale = extent > 0 ? kMaxCell / extent : 0.0f;
  // (code, index) pairs: sorting them orders by code, then by index.
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      Vec3f q = (positions[i] - lo) * scale;
      // c > 0 is false for NaN, which lands in cell 0 like the box's low side.
      auto cell = [&](float c) { return c > 0.0f ? uint32_t(std::fmin(c, kMaxCell)) : 0u; };
      keyed[i] = {morton3(cell(q.x), cell(q.y), cell(q.z)), uint32_t(i)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  std::vector<uint32_t> order(n);
  for (size_t i = 0; i < n; ++i) order[i] = keyed[i].second;
  return order;
}

}  // namespace aobox
