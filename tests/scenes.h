// Generated test scenes with closed-form accessibility (../shared/METHOD.md §1).
#pragma once

#include <string>
#include <vector>

#include "mesh/mesh.h"
#include "points/sample_points.h"

namespace aobox::test {

// Axis-aligned rectangle [x0,x1] x [y0,y1] at height z, facing +z, as an n x n grid of quads.
void add_grid(Mesh& mesh, double x0, double x1, double y0, double y1, double z, int n, bool facing_up = true);
// A planar quad with corners a, b, c, d (counter-clockwise seen from its front).
void add_quad(Mesh& mesh, const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d);

Mesh plane(int n = 8);
// Icosphere of `radius` at the origin, `subdivisions` times refined.
Mesh sphere(double radius, int subdivisions, bool inward = false);
// V-groove with its crease along the x axis through the origin, opening angle
// `opening_radians`, symmetric about +z; walls reach `size` from the crease.
Mesh v_groove(double opening_radians, double size);
// Floor z=0 and a ceiling z=h, both squares of half-size `half_size`.
Mesh parallel_planes(double h, double half_size);
// Floor z=0 (x >= 0) with a vertical wall x=0, both of extent `size`.
Mesh floor_and_wall(double size);
// Axis-aligned closed box [lo, hi], faces pointing outwards.
Mesh box(const Vec3d& lo, const Vec3d& hi);

// One query point (position in the frame of `frame`, unit normal).
SamplePoints single_point(const SceneFrame& frame, const Vec3d& world_position, const Vec3f& normal);

// Writes an ascii OBJ (positions and faces only).
void write_obj(const std::string& path, const Mesh& mesh);
// Writes `text` verbatim.
void write_text(const std::string& path, const std::string& text);
// A fresh empty temporary folder.
std::string temp_dir(const std::string& tag);

// --- Lightmap scenes with UVs (tests/test_lightmap.cpp) ----------------------

// Plane [0,1]^2 at z = 0 facing +z, an n x n grid with the linear UV map (u, v) = (x, y).
Mesh uv_plane(int n);
// Closed box [lo, hi], each face one quad with its own vertices (so smooth
// normals are face normals; positions repeat exactly along edges) and its own
// UV chart, laid out 3 x 2 in the unit square with chart corners at texel
// centres of a `texels` x `texels` lightmap (so a chart's border texels sample
// exactly on the box's edges and corners). inward: faces point into the box.
Mesh uv_box(const Vec3d& lo, const Vec3d& hi, bool inward, int texels);
// The texel-space (x = u * texels, y = (1 - v) * texels) rectangle of uv_box's
// chart of face f (0..5: -z, +z, -y, +y, -x, +x): lo corner and size.
void uv_box_chart(int f, int texels, double& x0, double& y0, double& size);

}  // namespace aobox::test
