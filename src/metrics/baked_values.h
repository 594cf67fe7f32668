// Reading per-vertex values back from a baked mesh, so two bakes can be
// compared (`aobox compare`, `aobox sweep`) or looked at (`aobox render`).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

struct BakedMesh {
  Mesh mesh;
  // One value per vertex: accessibility (1 = open) for a bake, the signed
  // error test - reference for a heatmap written by `aobox compare`.
  std::vector<float> accessibility;
  // Where the values came from: "ao" (aobox's PLY), "r" (aobox's OBJ), "_AO" (glTF), or for
  // a PLY without `ao` (other bakers, Blender) "R" (red, or red = green =
  // blue on every vertex) or "luminance" (Rec. 709: the colours differ), with
  // the colour's PLY type, e.g. "R (float red)".
  std::string value_source;
  // Per vertex, non-zero where the value counts: a PLY's alpha > 0.5 (of its
  // range). Empty when every vertex counts (no alpha).
  std::vector<uint8_t> covered;
};

// Reads what `aobox bake` writes, and other bakers' vertex bakes:
//  - PLY: the per-vertex property `ao` (float or any numeric type), full
//    precision; binary or ascii. Without `ao`: the vertex colours (float as
//    they are, uchar / 255, ushort / 65535; taken as linear), R or their
//    luminance as value_from_channels takes them, coverage from alpha.
//  - OBJ: `v x y z r g b` lines, value = r (clamped to [0, 1] by the
//    writer), sRGB-decoded when the file's "# vertex colours:" comment says
//    they are sRGB-encoded (the default since issue 18; 8 decimals), as is
//    when linear (--linear-colours, and earlier bakes; 6 decimals).
//  - glTF (.gltf, .glb): every primitive's _AO attribute, in the flattened
//    scene's vertex order (gltf_io.h).
// Throws aobox::Error: as read_mesh for the mesh itself; invalid_input naming
// the file when a PLY has neither `ao` nor colours, an OBJ vertex has no colour, or a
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
