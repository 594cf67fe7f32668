// The in-memory mesh aobox works on: polygons kept as read (for output),
// a triangulation for tracing, and the attributes a bake needs.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/vec.h"

namespace aobox {

struct Mesh {
  // Positions in double so that far-from-origin coordinates keep their
  // precision until the tracer re-centres them.
  std::vector<Vec3d> positions;

  // Polygon faces: face f has the corners face_offsets[f] .. face_offsets[f+1]-1
  // of face_vertices. face_offsets has face_count()+1 entries.
  std::vector<uint32_t> face_offsets{0};
  std::vector<uint32_t> face_vertices;

  // Per-vertex normals read from the file; empty when the file had none.
  std::vector<Vec3f> file_normals;

  // Texture coordinates per face corner (index into `texcoords`), empty when the
  // file had none. -1 marks a corner without a coordinate.
  std::vector<Vec2f> texcoords;
  std::vector<int32_t> corner_texcoord;
  // Which of the file's UV sets `texcoords` holds: 0, or 1 for a glTF file's
  // TEXCOORD_1 (the other formats carry one set).
  int uv_set = 0;

  // Where the reader read the file other than by the letter of its format,
  // one phrase each ("1 PLY header line without a keyword read as a
  // comment"); summarised in the warning line.
  std::vector<std::string> read_notes;

  size_t vertex_count() const { return positions.size(); }
  size_t face_count() const { return face_offsets.size() - 1; }
  size_t corner_count() const { return face_vertices.size(); }
  uint32_t face_size(size_t f) const { return face_offsets[f + 1] - face_offsets[f]; }
  bool has_file_normals() const { return !file_normals.empty(); }
  bool has_texcoords() const { return !corner_texcoord.empty(); }

  void add_face(const std::vector<uint32_t>& vertices);
  Box3d bounds() const;
};

// The local corner after / before corner k of an n-corner face; no integer
// division, which showed in per-corner loops over large meshes.
inline uint32_t next_in_face(uint32_t k, uint32_t n) { return k + 1 == n ? 0 : k + 1; }
inline uint32_t prev_in_face(uint32_t k, uint32_t n) { return k == 0 ? n - 1 : k - 1; }

// Triangles for tracing, each remembering the polygon and the corners it
// came from: triangles[t][i] == face_vertices[source_corners[t][i]], and
// those corners belong to face source_face[t]. Per-corner data (UVs) is read
// through source_corners, never by replaying the triangulation.
struct Triangulation {
  std::vector<std::array<uint32_t, 3>> triangles;
  std::vector<uint32_t> source_face;
  std::vector<std::array<uint32_t, 3>> source_corners;  // indices into Mesh::face_vertices
};

// Triangles of every polygon: a fan for a convex polygon (what most mesh
// exporters write); a concave one (an L-shaped wall, a wall with its window
// hole joined by a bridge, as IFC exports have) is ear-clipped in the plane
// across its normal, so that its triangles do not overlap (a fan's would
// cover the hole). A face of fewer than 3 corners gets no triangle.
Triangulation triangulate(const Mesh& mesh);

// How many triangles triangulate gives face f: n - 2 for a face of n
// corners, fewer for a concave one with corners on a straight line (their
// ears have no area and are dropped), 0 below 3 corners.
size_t face_triangle_count(const Mesh& mesh, size_t f);

}  // namespace aobox
