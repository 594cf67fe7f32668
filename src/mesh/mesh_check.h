// Checks on a loaded mesh: the counts `aobox info` prints and the warnings a
// bake summarises. None of these stop a bake; hard errors are thrown by
// read_mesh().
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "mesh/mesh_adjacency.h"

namespace aobox {

struct MeshCheck {
  size_t vertices = 0;
  size_t faces = 0;
  size_t triangles = 0;             // after triangulation
  size_t non_triangle_faces = 0;    // polygons with more than 3 corners
  size_t components = 0;            // connected parts (by shared vertices)
  size_t boundary_edges = 0;        // edges with one incident face
  Box3d bounds;
  bool has_file_normals = false;
  bool has_texcoords = false;

  // Warnings (0 is best).
  size_t degenerate_faces = 0;      // zero-area polygons
  size_t duplicate_vertices = 0;    // vertices at exactly the position of an earlier one
  size_t unreferenced_vertices = 0; // vertices no face uses
  size_t non_manifold_edges = 0;    // edges shared by more than two faces
  size_t vertices_without_normal = 0;  // no usable normal from the file nor from the faces
  size_t file_normals_replaced = 0;    // unusable file normals replaced by computed ones
  std::vector<std::string> read_notes; // Mesh::read_notes: how a dialect of the format was read

  size_t warning_count() const {
    return degenerate_faces + duplicate_vertices + unreferenced_vertices + non_manifold_edges +
           vertices_without_normal + file_normals_replaced + read_notes.size();
  }
};

// Vertex normals used for baking: the file's when present and usable, else
// angle-weighted face normals (Thuermer and Wuethrich 1998). A vertex with
// neither gets the zero vector (and is counted in the check), never NaN.
std::vector<Vec3f> vertex_normals(const Mesh& mesh, size_t* without_normal = nullptr,
                                  size_t* file_normals_replaced = nullptr);

// Polygon normal by Newell's method; its length is twice the polygon's area.
Vec3d face_area_normal(const Mesh& mesh, size_t face);

// Also hands out, when asked, what the checks compute on the way and a vertex
// bake needs again: `normals` = vertex_normals(mesh), `rings` =
// vertex_rings(mesh) (for vertex_points), each for less than computing it anew.
MeshCheck check_mesh(const Mesh& mesh, std::vector<Vec3f>* normals = nullptr, VertexRings* rings = nullptr);

}  // namespace aobox
