// Reading per-vertex values back from a baked mesh, so two bakes can be
// compared (`aobox compare`, `aobox sweep`) or looked at (`aobox render`).
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

struct BakedMesh {
  Mesh mesh;
  // One value per vertex: accessibility (1 = open) for a bake, the signed
  // error test - reference for a heatmap written by `aobox compare`.
  std::vector<float> accessibility;
};

// Reads what `aobox bake` writes:
//  - PLY: the per-vertex property `ao` (float or any numeric type), full
//    precision; binary or ascii.
//  - OBJ: `v x y z r g b` lines, value = r (clamped to [0, 1] by the
//    writer), sRGB-decoded when the file's "# vertex colours:" comment says
//    they are sRGB-encoded (the default since issue 18; 8 decimals), as is
//    when linear (--linear-colours, and earlier bakes; 6 decimals).
// Throws aobox::Error: as read_mesh for the mesh itself; invalid_input naming
// the file when a PLY has no `ao` property, an OBJ vertex has no colour, or a
// value is NaN/Inf; usage for other formats.
BakedMesh read_baked_accessibility(const std::string& path);

// Throws aobox::Error (invalid_input), naming both files and their counts,
// unless the two bakes have the same number of vertices.
void require_same_vertex_count(const std::string& path_a, const Mesh& a, const std::string& path_b, const Mesh& b);

// Largest distance between corresponding vertex positions (world units);
// a and b must have the same vertex count. Bakes of one mesh give ~0 (PLY
// stores float positions, OBJ 17 digits).
double max_vertex_distance(const Mesh& a, const Mesh& b);

}  // namespace aobox
