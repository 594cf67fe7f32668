#include "mesh/mesh_adjacency.h"

#include <algorithm>

#include "core/parallel.h"

namespace aobox {

VertexCorners::VertexCorners(const Mesh& mesh) : mesh_(mesh) {
  const size_t vertices = mesh.vertex_count(), corners = mesh.corner_count();
  if (mesh.face_count() > 0) {
    uniform_face_size_ = mesh.face_size(0);
    for (size_t f = 1; f < mesh.face_count() && uniform_face_size_; ++f)
      if (mesh.face_size(f) != uniform_face_size_) uniform_face_size_ = 0;
  }
  if (!uniform_face_size_) {
    corner_face_.resize(corners);
    parallel_for(mesh.face_count(), 4096, [&](size_t begin, size_t end) {
      for (size_t f = begin; f < end; ++f)
        for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c) corner_face_[c] = uint32_t(f);
    });
  }

  // Counting sort by vertex: offsets_[v] first holds the end of v's range and
  // is counted down while the corners are placed from the last one, so each
  // range ends up in increasing corner order with offsets_[v] at its start.
  offsets_.assign(vertices + 1, 0);
  for (uint32_t v : mesh.face_vertices) ++offsets_[v];
  for (size_t v = 1; v <= vertices; ++v) offsets_[v] += offsets_[v - 1];
  corners_.resize(corners);
  for (size_t c = corners; c-- > 0;) corners_[--offsets_[mesh.face_vertices[c]]] = uint32_t(c);
}

void VertexCorners::edge_ends(size_t v, std::vector<uint32_t>& ends) const {
  ends.clear();
  for (const uint32_t* it = begin(v); it != end(v); ++it) {
    uint32_t f = face_of(*it), face_begin = mesh_.face_offsets[f], n = mesh_.face_size(f), k = *it - face_begin;
    uint32_t next = mesh_.face_vertices[face_begin + next_in_face(k, n)];
    uint32_t prev = mesh_.face_vertices[face_begin + prev_in_face(k, n)];
    if (next != v) ends.push_back(next);
    if (prev != v) ends.push_back(prev);
  }
  std::sort(ends.begin(), ends.end());
}

size_t count_distinct(const std::vector<uint32_t>& ends) {
  size_t distinct = 0;
  for (size_t i = 0; i < ends.size(); ++i) distinct += i == 0 || ends[i] != ends[i - 1];
  return distinct;
}

VertexRings vertex_rings(const Mesh& mesh) { return vertex_rings(VertexCorners(mesh)); }

// Two passes over the same per-vertex sort (count, then write) rather than a
// scratch array of every edge end: sorting each one-ring twice costs less
// than that much fresh memory.
VertexRings vertex_rings(const VertexCorners& corners) {
  const size_t vertices = corners.mesh().vertex_count();
  VertexRings rings;
  rings.offsets.assign(vertices + 1, 0);
  parallel_for(vertices, 4096, [&](size_t begin, size_t end) {
    std::vector<uint32_t> ends;
    for (size_t v = begin; v < end; ++v) {
      corners.edge_ends(v, ends);
      rings.offsets[v + 1] = uint32_t(count_distinct(ends));
    }
  });
  fill_vertex_rings(corners, rings);
  return rings;
}

void fill_vertex_rings(const VertexCorners& corners, VertexRings& rings) {
  const size_t vertices = corners.mesh().vertex_count();
  for (size_t v = 1; v <= vertices; ++v) rings.offsets[v] += rings.offsets[v - 1];
  rings.neighbors.resize(rings.offsets[vertices]);
  parallel_for(vertices, 4096, [&](size_t begin, size_t end) {
    std::vector<uint32_t> ends;
    for (size_t v = begin; v < end; ++v) {
      corners.edge_ends(v, ends);
      std::unique_copy(ends.begin(), ends.end(), rings.neighbors.begin() + rings.offsets[v]);
    }
  });
}

}  // namespace aobox
