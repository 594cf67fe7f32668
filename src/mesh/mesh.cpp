#include "mesh/mesh.h"

namespace aobox {

void Mesh::add_face(const std::vector<uint32_t>& vertices) {
  face_vertices.insert(face_vertices.end(), vertices.begin(), vertices.end());
  face_offsets.push_back(uint32_t(face_vertices.size()));
}

Box3d Mesh::bounds() const {
  Box3d box;
  for (const Vec3d& p : positions) box.extend(p);
  return box;
}

Triangulation triangulate(const Mesh& mesh) {
  Triangulation t;
  t.triangles.reserve(mesh.corner_count());
  t.source_face.reserve(mesh.corner_count());
  t.source_corners.reserve(mesh.corner_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    uint32_t begin = mesh.face_offsets[f], n = mesh.face_size(f);
    for (uint32_t k = 1; k + 1 < n; ++k) {
      const std::array<uint32_t, 3> corners{begin, begin + k, begin + k + 1};
      t.triangles.push_back(
          {mesh.face_vertices[corners[0]], mesh.face_vertices[corners[1]], mesh.face_vertices[corners[2]]});
      t.source_face.push_back(uint32_t(f));
      t.source_corners.push_back(corners);
    }
  }
  return t;
}

}  // namespace aobox
