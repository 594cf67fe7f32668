// The points within a number of mesh rings of a point (breadth-first over
// the points' neighbour lists), for sharing.cpp and smoothing.cpp.
#pragma once

#include <tbb/enumerable_thread_specific.h>

#include <cstdint>
#include <vector>

#include "points/sample_points.h"

namespace aobox {

class MeshRings {
 public:
  explicit MeshRings(const SamplePoints& points) : points_(points) {}

  // The points within `rings` rings of p, p first; valid until the calling
  // thread's next call. Small: about 40 points for 3 rings.
  const std::vector<uint32_t>& around(size_t p, int rings);

 private:
  // Per thread, the number of the search that last visited each point gives
  // an O(1) visited test without clearing anything between searches.
  struct Search {
    std::vector<uint32_t> visited, ring, frontier, next_frontier;
    uint32_t stamp = 0;
  };
  const SamplePoints& points_;
  tbb::enumerable_thread_specific<Search> searches_;
};

}  // namespace aobox
