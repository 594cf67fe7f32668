// Reading meshes (OBJ, PLY ascii/binary, OFF, STL; glTF 2.0 through gltf_io.h)
// into aobox::Mesh.
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

// Reads `path`. Throws aobox::Error (io: missing, unreadable, a directory;
// invalid_input: unknown format, unparsable content, no faces, non-finite
// coordinates, face indices out of range, faces with fewer than 3 vertices).
// Never modifies the file.
Mesh read_mesh(const std::string& path);

struct MeshReadOptions {
  // The UV set to read: 0, 1 (glTF's TEXCOORD_1; usage error for the other
  // formats, which carry one set) or kUvSetPreferSecond (gltf_io.h).
  int uv_set = 0;
};
Mesh read_mesh(const std::string& path, const MeshReadOptions& options);

// read_mesh, and from a PLY file the per-vertex scalar property `property`
// (any numeric PLY type, converted to float) into `values`, one per vertex.
// `values` is left empty when the file is not PLY or has no such property.
// Throws as read_mesh, and invalid_input when the property is a list.
Mesh read_mesh_with_vertex_property(const std::string& path, const std::string& property, std::vector<float>& values);

// Lower-case file suffix without the dot ("obj", "ply", ...), "" if none.
std::string file_suffix(const std::string& path);

}  // namespace aobox
