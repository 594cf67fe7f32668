#include <algorithm>

#include "points/sample_points.h"

namespace aobox {

SamplePoints vertex_points(const Mesh& mesh, const std::vector<Vec3f>& normals, const SceneFrame& frame) {
  SamplePoints pts;
  size_t n = mesh.vertex_count();
  pts.position.resize(n);
  pts.normal = normals;
  for (size_t v = 0; v < n; ++v) pts.position[v] = frame.to_local(mesh.positions[v]);

  // Unique undirected edges -> one-ring adjacency in CSR form.
  std::vector<uint64_t> edges;
  edges.reserve(2 * mesh.corner_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    uint32_t begin = mesh.face_offsets[f], k = mesh.face_size(f);
    for (uint32_t c = 0; c < k; ++c) {
      uint32_t a = mesh.face_vertices[begin + c], b = mesh.face_vertices[begin + (c + 1) % k];
      if (a == b) continue;
      edges.push_back((uint64_t(a) << 32) | b);
      edges.push_back((uint64_t(b) << 32) | a);
    }
  }
  std::sort(edges.begin(), edges.end());
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  pts.neighbor_offsets.assign(n + 1, 0);
  pts.neighbors.resize(edges.size());
  for (size_t i = 0; i < edges.size(); ++i) {
    ++pts.neighbor_offsets[(edges[i] >> 32) + 1];
    pts.neighbors[i] = uint32_t(edges[i] & 0xffffffffu);
  }
  for (size_t v = 0; v < n; ++v) pts.neighbor_offsets[v + 1] += pts.neighbor_offsets[v];

  pts.spacing.assign(n, 0.0f);
  for (size_t v = 0; v < n; ++v) {
    uint32_t b = pts.neighbor_offsets[v], e = pts.neighbor_offsets[v + 1];
    double sum = 0;
    for (uint32_t i = b; i < e; ++i) sum += length(mesh.positions[pts.neighbors[i]] - mesh.positions[v]);
    pts.spacing[v] = e > b ? float(sum / (e - b)) : 0.0f;
  }
  return pts;
}

}  // namespace aobox
