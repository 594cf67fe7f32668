// Writing a baked mesh: the input's faces with per-vertex accessibility.
//
// PLY: x y z, nx ny nz (the normals used), float `ao` (linear), uchar red
// green blue (grey = ao, sRGB-encoded: MeshLab and Blender read 8-bit vertex
// colours as sRGB, so ao = 0.5 shows as half grey), faces as read; binary
// little-endian by default. OBJ: `v x y z r g b` vertex colours (sRGB-encoded
// ao, as Blender reads them) plus the input's vt and faces; vn carries the
// normals used. `linear_colours` writes the colours as ao itself. Both
// written through AtomicOutputFile.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

struct MeshWriteOptions {
  bool ascii = false;      // PLY only: ascii instead of binary little-endian
  std::string comment;     // one line written into the header
  bool linear_colours = false;  // grey colours = ao itself instead of sRGB-encoded ao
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

// Throws aobox::Error (io) when the format of `path` cannot hold `mesh` (a
// PLY face has at most 255 corners): checked before a bake, so that it fails
// before its expensive part.
void check_mesh_fits_format(const std::string& path, const Mesh& mesh);

// Grey value of an accessibility (0..1 -> 0..255, rounded, clamped), linear.
unsigned char accessibility_to_byte(float a);
// The same, sRGB-encoded (IEC 61966-2-1): what 8-bit colour readers expect.
unsigned char accessibility_to_srgb_byte(float a);
// sRGB encoding of a linear value in [0, 1] (clamped).
float srgb_encoded(float linear);

}  // namespace aobox
