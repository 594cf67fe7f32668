#include "mesh/unit_frame.h"

#include <cmath>

#include <fmt/core.h>

#include "core/error.h"

namespace aobox {

namespace {

// Vertices further than this many sizes from the geometry's box cannot get a
// float position in the scene's frame (FLT_MAX is 3.4e38) with room to spare.
constexpr double kFarthestVertex = 1e30;

}  // namespace

Box3d UnitFrame::to_file(const Box3d& unit_box) const {
  if (unit_box.empty()) return unit_box;
  Box3d b;
  b.lo = {to_file(unit_box.lo.x), to_file(unit_box.lo.y), to_file(unit_box.lo.z)};
  b.hi = {to_file(unit_box.hi.x), to_file(unit_box.hi.y), to_file(unit_box.hi.z)};
  return b;
}

void UnitFrame::restore(Mesh& mesh) const {
  if (exponent == 0) return;
  for (Vec3d& p : mesh.positions) p = {to_file(p.x), to_file(p.y), to_file(p.z)};
}

UnitFrame to_unit_frame(Mesh& mesh, const std::string& file) {
  Box3d used;
  for (uint32_t v : mesh.face_vertices)
    if (v < mesh.vertex_count()) used.extend(mesh.positions[v]);
  if (used.empty()) used = mesh.bounds();
  UnitFrame frame;
  if (used.empty()) return frame;  // no vertex: read_mesh refuses such files before this
  // The largest extent, without squares (a diagonal overflows from 1.3e154).
  const Vec3d extent = used.hi - used.lo;
  const double size = std::fmax(extent.x, std::fmax(extent.y, extent.z));
  if (!std::isfinite(size))
    throw file_error(ErrorCode::invalid_input, file,
                     "coordinates span more than double precision holds (the bounding box's extent overflows)");
  if (!(size > 0))
    throw file_error(ErrorCode::invalid_input, file,
                     fmt::format("every vertex the faces use is at one point ({:.17g}, {:.17g}, {:.17g}): the mesh "
                                 "has no extent to bake",
                                 used.lo.x, used.lo.y, used.lo.z));
  // size = m 2^e with m in [0.5, 1): scaling by 2^(1-e) brings it to [1, 2).
  int e = 0;
  std::frexp(size, &e);
  frame.exponent = 1 - e;
  const Vec3d centre = used.center();
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3d d = abs(mesh.positions[v] - centre);
    if (std::fmax(d.x, std::fmax(d.y, d.z)) > kFarthestVertex * size)
      throw file_error(ErrorCode::invalid_input, file,
                       fmt::format("vertex {} lies more than {:g} times the mesh's size from its faces: it cannot "
                                   "be represented with them",
                                   v, kFarthestVertex));
  }
  if (frame.exponent != 0)
    for (Vec3d& p : mesh.positions) p = {frame.to_unit(p.x), frame.to_unit(p.y), frame.to_unit(p.z)};
  return frame;
}

}  // namespace aobox
