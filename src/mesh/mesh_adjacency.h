// Per-vertex adjacency for the mesh checks and the vertex sample points:
// built with a counting pass and short per-vertex sorts (no global sort of
// all edges), and kept small, because on large meshes the first touch of
// fresh memory is a large part of these fixed costs.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

// The corners that use each vertex, in increasing corner order (faces in
// increasing order and, within a face, corners in face order).
class VertexCorners {
 public:
  explicit VertexCorners(const Mesh& mesh);

  const Mesh& mesh() const { return mesh_; }
  const uint32_t* begin(size_t v) const { return corners_.data() + offsets_[v]; }
  const uint32_t* end(size_t v) const { return corners_.data() + offsets_[v + 1]; }
  uint32_t count(size_t v) const { return offsets_[v + 1] - offsets_[v]; }

  uint32_t face_of(uint32_t corner) const {
    // Constant divisors for the common meshes compile to multiplications.
    switch (uniform_face_size_) {
      case 3:
        return corner / 3;
      case 4:
        return corner / 4;
      case 0:
        return corner_face_[corner];
      default:
        return corner / uniform_face_size_;
    }
  }

  // The far ends of v's edges, sorted ascending, into `ends` (replacing its
  // contents): the next and the previous corner of each of v's corners, so a
  // neighbour appears once per face edge joining it to v, in either direction.
  // Edges to an equal corner (a vertex repeated in a face) are left out.
  void edge_ends(size_t v, std::vector<uint32_t>& ends) const;

 private:
  const Mesh& mesh_;
  std::vector<uint32_t> offsets_;  // vertex v: corners_[offsets_[v] .. offsets_[v+1])
  std::vector<uint32_t> corners_;
  // When every face has this many corners, a corner's face is a division;
  // else (0) corner_face_ holds it.
  uint32_t uniform_face_size_ = 0;
  std::vector<uint32_t> corner_face_;
};

// Each vertex's one-ring (CSR): the vertices a face edge joins it to,
// ascending and unique, without the vertex itself.
struct VertexRings {
  std::vector<uint32_t> offsets{0};  // vertex v: neighbors[offsets[v] .. offsets[v+1])
  std::vector<uint32_t> neighbors;
};

VertexRings vertex_rings(const Mesh& mesh);
VertexRings vertex_rings(const VertexCorners& corners);

// The number of distinct values in sorted `ends`.
size_t count_distinct(const std::vector<uint32_t>& ends);

// The second half of vertex_rings(), for a caller that has sorted every
// vertex's edge ends already: with rings.offsets[v + 1] holding the number of
// distinct neighbours of v (count_distinct of edge_ends), turns the counts
// into offsets and writes the neighbours.
void fill_vertex_rings(const VertexCorners& corners, VertexRings& rings);

}  // namespace aobox
