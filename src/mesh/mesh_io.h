// Reading meshes (OBJ, PLY ascii/binary, OFF, STL) into aobox::Mesh.
#pragma once

#include <string>

#include "mesh/mesh.h"

namespace aobox {

// Reads `path`. Throws aobox::Error (io: missing, unreadable, a directory;
// invalid_input: unknown format, unparsable content, no faces, non-finite
// coordinates, face indices out of range, faces with fewer than 3 vertices).
// Never modifies the file.
Mesh read_mesh(const std::string& path);

// Lower-case file suffix without the dot ("obj", "ply", ...), "" if none.
std::string file_suffix(const std::string& path);

}  // namespace aobox
