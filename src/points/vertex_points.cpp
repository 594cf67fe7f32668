#include "core/parallel.h"
#include "points/sample_points.h"

namespace aobox {

SamplePoints vertex_points(const Mesh& mesh, const std::vector<Vec3f>& normals, const SceneFrame& frame) {
  return vertex_points(mesh, normals, frame, vertex_rings(mesh));
}

SamplePoints vertex_points(const Mesh& mesh, const std::vector<Vec3f>& normals, const SceneFrame& frame,
                           VertexRings rings) {
  SamplePoints pts;
  size_t n = mesh.vertex_count();
  pts.position.resize(n);
  pts.normal = normals;
  parallel_for(n, 8192, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) pts.position[v] = frame.to_local(mesh.positions[v]);
  });
  pts.neighbor_offsets = std::move(rings.offsets);
  pts.neighbors = std::move(rings.neighbors);

  pts.spacing.assign(n, 0.0f);
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t v = begin; v < end; ++v) {
      uint32_t b = pts.neighbor_offsets[v], e = pts.neighbor_offsets[v + 1];
      double sum = 0;
      for (uint32_t i = b; i < e; ++i) sum += length(mesh.positions[pts.neighbors[i]] - mesh.positions[v]);
      pts.spacing[v] = e > b ? float(sum / (e - b)) : 0.0f;
    }
  });
  return pts;
}

}  // namespace aobox
