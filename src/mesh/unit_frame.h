// The unit frame: the mesh scaled, before anything becomes float, so that the
// bake sees the same numbers at any unit (docs/stability.md §2).
//
// Meshes are kept in double; the tracer, the cache and the normals work in
// float (or square coordinates), which at 1e-30 or 1e30 underflow, overflow or
// lose their relative precision. to_unit_frame multiplies every position by
// one power of two, chosen so that the largest extent of the traced geometry
// lies in [1, 2): exact in double (no rounding, equal positions stay equal),
// so a mesh already near unit size bakes bit for bit as before, and the
// inverse restores the file's positions exactly for output. Translation is
// left to the scene's re-centring in double (SceneFrame).
#pragma once

#include <cmath>
#include <string>

#include "core/vec.h"
#include "mesh/mesh.h"

namespace aobox {

struct UnitFrame {
  // unit-frame coordinates = file coordinates * 2^exponent (std::ldexp: exact,
  // also where 2^exponent alone would overflow, for subnormal sizes).
  int exponent = 0;

  double to_unit(double file_length) const { return std::ldexp(file_length, exponent); }  // +inf stays +inf
  double to_file(double unit_length) const { return std::ldexp(unit_length, -exponent); }
  Box3d to_file(const Box3d& unit_box) const;
  // Puts `mesh`'s positions (and those of a mesh made from it, e.g. by
  // subdivision) back into file coordinates: exact, as the scale is a power of
  // two, except for coordinates below 2^-1022 of the geometry's size.
  void restore(Mesh& mesh) const;
};

// Scales mesh.positions into the unit frame and returns it. The size is that
// of the vertices the faces use (as SceneFrame's); a mesh without faces uses
// all. Throws Error(invalid_input) naming `file` when the mesh cannot be
// represented: its extent overflows double, every vertex it uses is at one
// point (zero extent), or a vertex lies more than 1e30 sizes from the
// geometry (beyond float even after re-centring).
UnitFrame to_unit_frame(Mesh& mesh, const std::string& file);

}  // namespace aobox
