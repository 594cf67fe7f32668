#include "cache/mesh_rings.h"

namespace aobox {

const std::vector<uint32_t>& MeshRings::around(size_t p, int rings) {
  Search& search = searches_.local();
  if (search.visited.empty() || ++search.stamp == 0) {
    search.visited.assign(points_.size(), 0);
    search.stamp = 1;
  }
  const uint32_t stamp = search.stamp;
  search.ring.assign(1, uint32_t(p));
  search.frontier.assign(1, uint32_t(p));
  search.visited[p] = stamp;
  for (int r = 0; r < rings; ++r) {
    search.next_frontier.clear();
    for (uint32_t q : search.frontier)
      for (uint32_t i = points_.neighbor_offsets[q]; i < points_.neighbor_offsets[q + 1]; ++i) {
        uint32_t m = points_.neighbors[i];
        if (search.visited[m] == stamp) continue;
        search.visited[m] = stamp;
        search.ring.push_back(m);
        search.next_frontier.push_back(m);
      }
    search.frontier.swap(search.next_frontier);
  }
  return search.ring;
}

}  // namespace aobox
