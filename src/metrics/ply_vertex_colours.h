// Per-vertex colours of a PLY file, for reading other bakers' vertex bakes
// (Blender writes colours and no `ao`): the values of `red`, `green`, `blue`
// and `alpha` of the vertex element, at full precision.
#pragma once

#include <string>
#include <vector>

namespace aobox {

struct PlyVertexColours {
  // One entry per vertex in file order, scaled to [0, 1]: uchar / 255,
  // ushort / 65535, uint / (2^32 - 1); float and double as they are. Empty
  // when the file has no such property (green and blue may be absent).
  std::vector<float> red, green, blue, alpha;
  std::string red_type;  // the PLY type of `red` ("uchar", "float", ...), "" without one
};

// Reads the header of `path` (ascii, binary_little_endian or
// binary_big_endian) and the records of its `vertex` element. Names taken:
// red/green/blue/alpha, else r/g/b/a, else diffuse_red/diffuse_green/
// diffuse_blue. Call it on a file read_mesh accepted (which checks counts
// and sizes). Throws aobox::Error (io: unreadable; invalid_input: a header or
// body it cannot parse, a colour that is a list).
PlyVertexColours read_ply_vertex_colours(const std::string& path);

}  // namespace aobox
