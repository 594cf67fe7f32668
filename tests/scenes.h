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
// A floor 2 x 2 with its own UV chart (uv_plane(8) scaled by 2) and the closed
// box [lo, hi] without UVs: it only occludes.
Mesh uv_floor_with_box(const Vec3d& lo, const Vec3d& hi);

// --- Stiff and extreme cases (tests/test_stability.cpp, docs/stability.md) ---

// `mesh` scaled by `scale` about the origin, then translated by `offset`.
Mesh transformed(const Mesh& mesh, double scale, const Vec3d& offset);
// Appends `part` (its vertices and faces, indices shifted) to `mesh`.
void append(Mesh& mesh, const Mesh& part);
// Rectangle at height z over the (possibly uneven) coordinates xs x ys, as
// quads facing +z (or -z).
Mesh graded_grid(const std::vector<double>& xs, const std::vector<double>& ys, double z, bool facing_up = true);
// Coordinates from -extent to +extent, symmetric about 0, with steps growing
// from `first` by `ratio` away from 0 (ratio 1: uniform steps).
std::vector<double> graded_coordinates(double first, double ratio, double extent);
// Closed cube [-half, half]^3 whose every face is four triangles around a
// point `sliver` x edge length from one of its edges: each face has a sliver
// of aspect ratio 1/sliver and three fan triangles with near-zero angles.
Mesh sliver_cube(double half, double sliver);
// Two walls of length 2 * half_length along x meeting at the x axis, opening
// `opening_radians` about +z, with rows at the distances `rows` up the walls
// (rows[0] = 0 is the crease, shared). inward: normals face into the V (a
// narrow crack or the inside of a fold); else out of it (the outside of a fold).
Mesh fold(double opening_radians, const std::vector<double>& rows, double half_length, int columns, bool inward);
// A closed knife: a triangular prism along x with its edge on the x axis, apex
// angle `apex_radians`, widening towards +z; `depth` deep, 2 * half_length long.
Mesh knife(double apex_radians, double depth, double half_length);
// An open-top slot (crack) of width w, depth d and length 2 * half_length
// along x, cut into a block: floor z=0, walls y=+-w/2 up to z=d, and a rim
// (z=d, |y| in [w/2, rim]). Floor rows are spread over the width.
Mesh slot(double w, double d, double half_length, double rim, int columns);
// `pages` half-planes of size x size sharing the spine along the x axis
// (non-manifold edges when pages > 2), each an n x n grid sharing the spine's vertices.
Mesh book(int pages, double size, int n);

// `mesh` rotated by `radians` about the unit axis `axis` through the origin.
Mesh rotated(const Mesh& mesh, const Vec3d& axis, double radians);
// Closed cube [-half, half]^3, each face an n x n grid of its own vertices
// (positions on shared edges repeat exactly, so it is watertight).
Mesh grid_cube(double half, int n);
// Closed cube [-half, half]^3 with T-junctions: each face is one quad on its
// left half and a 2 x 2 grid on its right half, whose middle vertex lies on
// the quad's edge without being one of its vertices (and the same along the
// cube's edges, where neighbouring faces split differently).
Mesh t_junction_cube(double half);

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
