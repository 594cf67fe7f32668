// Writing a mesh without baked values (`aobox subdivide`): positions,
// normals, UVs and faces as they are.
//
// PLY: x y z (float), nx ny nz, faces as polygons; binary little-endian by
// default. OBJ: v (full double precision), vt, vn and faces v/vt/vn. Both
// written through AtomicOutputFile, so a failed write leaves no file.
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

struct PlainMeshWriteOptions {
  bool ascii = false;   // PLY only: ascii instead of binary little-endian
  std::string comment;  // one line written into the header
};

// Format by the suffix of `path` (.ply or .obj); `normals` has one entry per
// vertex. Throws aobox::Error (usage: unknown suffix; io: write failure).
void write_mesh(const std::string& path, const Mesh& mesh, const std::vector<Vec3f>& normals,
                const PlainMeshWriteOptions& options = {});

}  // namespace aobox
