// Writing a baked mesh: the input's faces with per-vertex accessibility.
//
// PLY: x y z, nx ny nz (the normals used), float `ao`, uchar red green blue
// (grey = ao, so MeshLab and Blender show it), faces as read; binary little-
// endian by default. OBJ: `v x y z r g b` vertex colours plus the input's vt
// and faces; vn carries the normals used. Both written through
// AtomicOutputFile.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

struct MeshWriteOptions {
  bool ascii = false;      // PLY only: ascii instead of binary little-endian
  std::string comment;     // one line written into the header
  // One sRGB colour per vertex written instead of the grey of the value
  // (heatmaps); empty = grey.
  std::vector<std::array<unsigned char, 3>> vertex_colours;
};

// Format by the suffix of `path` (.ply or .obj). Throws aobox::Error.
void write_baked_mesh(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
                      const std::vector<float>& accessibility, const MeshWriteOptions& options = {});

// A mesh without baked values (`aobox subdivide`, `--unwrap`): the same files
// without `ao` and colours (OBJ: plain `v x y z`). Same errors.
void write_mesh(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
                const MeshWriteOptions& options = {});

// Grey value of an accessibility (0..1 -> 0..255, rounded, clamped).
unsigned char accessibility_to_byte(float a);

}  // namespace aobox
