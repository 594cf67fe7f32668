// Subdivision (OpenSubdiv Far): counts, UVs, limit surface, errors, a bake
// that converges to closed-form bounds, and the real binary.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/PolyMesh_ArrayKernelT.hh>
#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "reference/monte_carlo.h"
#include "cli_support.h"
#include "scenes.h"
#include "subdivision/subdivision.h"
#include "tracing/scene.h"

using namespace aobox;

namespace {

// Regular tetrahedron, faces counter-clockwise seen from outside.
Mesh tetrahedron() {
  Mesh m;
  m.positions = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
  m.add_face({0, 1, 2});
  m.add_face({0, 3, 1});
  m.add_face({0, 2, 3});
  m.add_face({1, 3, 2});
  return m;
}

Mesh cube() { return test::box({-1, -1, -1}, {1, 1, 1}); }

SubdivisionOptions options(int levels, SubdivisionScheme scheme = SubdivisionScheme::automatic) {
  SubdivisionOptions o;
  o.levels = levels;
  o.scheme = scheme;
  return o;
}

// Every face's normal points away from the origin (for meshes around it).
void expect_outward_faces(const Mesh& m) {
  for (size_t f = 0; f < m.face_count(); ++f) {
    Vec3d centre;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) centre += m.positions[m.face_vertices[c]];
    centre = centre / double(m.face_size(f));
    EXPECT_GT(dot(face_area_normal(m, f), centre), 0.0) << "face " << f;
  }
}

// Throws and checks code and message.
template <typename F>
void expect_error(F&& f, ErrorCode code, const std::string& message_part) {
  try {
    f();
    ADD_FAILURE() << "no error, expected: " << message_part;
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    EXPECT_NE(std::string(e.what()).find(message_part), std::string::npos) << e.what();
  }
}

// (u, v) of corner c.
Vec2f corner_uv(const Mesh& m, size_t c) { return m.texcoords[size_t(m.corner_texcoord[c])]; }

}  // namespace

// --- Counts ----------------------------------------------------------------------

TEST(Subdivision, TetrahedronLoopLevelTwoHas64Faces) {
  SubdivisionStats stats;
  Mesh m = subdivide(tetrahedron(), options(2), &stats);
  EXPECT_EQ(stats.scheme, SubdivisionScheme::loop);  // automatic: all triangles
  EXPECT_EQ(m.face_count(), 64u);
  // V' = V + E per level: 4 -> 4 + 6 = 10 -> 10 + 24 = 34.
  EXPECT_EQ(m.vertex_count(), 34u);
  for (size_t f = 0; f < m.face_count(); ++f) EXPECT_EQ(m.face_size(f), 3u);
  ASSERT_EQ(stats.levels.size(), 2u);
  EXPECT_EQ(stats.levels[0].faces, 16u);
  EXPECT_EQ(stats.levels[0].vertices, 10u);
  EXPECT_EQ(stats.levels[1].faces, 64u);
  EXPECT_GT(stats.levels[1].bytes, stats.levels[0].bytes);
  EXPECT_EQ(predicted_face_count(tetrahedron(), SubdivisionScheme::loop, 2), 64u);
  EXPECT_FALSE(m.has_file_normals());  // normals come from the refined faces
  expect_outward_faces(m);
  MeshCheck c = check_mesh(m);
  EXPECT_EQ(c.boundary_edges, 0u);
  EXPECT_EQ(c.non_manifold_edges, 0u);
  EXPECT_EQ(c.components, 1u);
}

TEST(Subdivision, CubeCatmullClarkLevelOneHas24QuadsAnd26Vertices) {
  SubdivisionStats stats;
  Mesh m = subdivide(cube(), options(1), &stats);
  EXPECT_EQ(stats.scheme, SubdivisionScheme::catmark);  // automatic: quads
  EXPECT_EQ(m.face_count(), 24u);
  EXPECT_EQ(m.vertex_count(), 26u);  // 8 corners + 12 edges + 6 faces
  for (size_t f = 0; f < m.face_count(); ++f) EXPECT_EQ(m.face_size(f), 4u);
  expect_outward_faces(m);
  // The closed-form Catmull-Clark vertex point of a cube corner (valence 3):
  // (F + 2R + (n-3)P)/n = (1/3 + 4/3)/3 = 5/9 per coordinate.
  size_t corners = 0;
  for (const Vec3d& p : m.positions)
    if (std::fabs(std::fabs(p.x) - 5.0 / 9.0) < 1e-12 && std::fabs(std::fabs(p.y) - 5.0 / 9.0) < 1e-12 &&
        std::fabs(std::fabs(p.z) - 5.0 / 9.0) < 1e-12)
      ++corners;
  EXPECT_EQ(corners, 8u);
}

TEST(Subdivision, PredictedFaceCountsMatchRefinement) {
  // Catmull-Clark and bilinear on triangles: one quad per corner, then x4.
  for (auto scheme : {SubdivisionScheme::catmark, SubdivisionScheme::bilinear}) {
    Mesh m = subdivide(tetrahedron(), options(2, scheme));
    EXPECT_EQ(m.face_count(), 48u) << to_string(scheme);
    EXPECT_EQ(predicted_face_count(tetrahedron(), scheme, 2), 48u);
  }
  // A mixed mesh: a pentagon and a triangle (8 corners) -> 8 quads -> 32.
  Mesh mixed;
  mixed.positions = {{0, 0, 0}, {2, 0, 0}, {3, 1, 0}, {1, 2, 0}, {-1, 1, 0}, {1, -2, 0}};
  mixed.add_face({0, 1, 2, 3, 4});
  mixed.add_face({0, 5, 1});
  EXPECT_EQ(resolve_scheme(mixed, SubdivisionScheme::automatic), SubdivisionScheme::catmark);
  EXPECT_EQ(predicted_face_count(mixed, SubdivisionScheme::automatic, 2), 32u);
  EXPECT_EQ(subdivide(mixed, options(2)).face_count(), 32u);
  // Saturates instead of wrapping.
  EXPECT_EQ(predicted_face_count(mixed, SubdivisionScheme::catmark, 40), UINT64_MAX);
}

TEST(Subdivision, LevelZeroReturnsTheMeshUnchanged) {
  Mesh in = cube();
  Mesh out = subdivide(in, options(0));
  EXPECT_EQ(out.positions, in.positions);
  EXPECT_EQ(out.face_vertices, in.face_vertices);
}

// --- Bilinear --------------------------------------------------------------------

TEST(Subdivision, BilinearKeepsPositionsOnTheOriginalFaces) {
  for (const Mesh& base : {tetrahedron(), cube()}) {
    Mesh m = subdivide(base, options(3, SubdivisionScheme::bilinear));
    Triangulation tris = triangulate(base);
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      // Distance to the nearest original (planar) face, by barycentric
      // coordinates in the face's plane.
      double best = INFINITY;
      for (const auto& t : tris.triangles) {
        Vec3d a = base.positions[t[0]], b = base.positions[t[1]], c = base.positions[t[2]];
        Vec3d n = cross(b - a, c - a);
        double area2 = length_squared(n);
        Vec3d q = p - n * (dot(p - a, n) / area2);  // projection onto the plane
        double wa = dot(cross(c - b, q - b), n) / area2, wb = dot(cross(a - c, q - c), n) / area2;
        double wc = 1 - wa - wb;
        if (wa < -1e-12 || wb < -1e-12 || wc < -1e-12) continue;
        best = std::min(best, length(p - q));
      }
      EXPECT_LT(best, 1e-12) << "vertex " << v;
    }
    // Original vertices stay where they were (OpenSubdiv numbers them first).
    for (size_t v = 0; v < base.vertex_count(); ++v) EXPECT_EQ(m.positions[v], base.positions[v]);
  }
}

// --- Boundaries ------------------------------------------------------------------

TEST(Subdivision, BoundaryModes) {
  Mesh grid = test::plane(4);  // [-1, 1]^2, 4 x 4 quads
  auto has_point = [](const Mesh& m, const Vec3d& p) {
    return std::any_of(m.positions.begin(), m.positions.end(), [&](const Vec3d& q) { return length(q - p) < 1e-12; });
  };
  SubdivisionOptions o = options(2);
  o.boundary = SubdivisionBoundary::corner;
  Mesh pinned = subdivide(grid, o);
  EXPECT_TRUE(has_point(pinned, {-1, -1, 0}));
  EXPECT_TRUE(has_point(pinned, {1, 1, 0}));
  EXPECT_EQ(pinned.face_count(), 256u);
  o.boundary = SubdivisionBoundary::edge;
  Mesh smooth_corners = subdivide(grid, o);
  EXPECT_FALSE(has_point(smooth_corners, {-1, -1, 0}));  // the corner is smoothed inwards
  EXPECT_EQ(smooth_corners.face_count(), 256u);
  // none: boundary faces are OpenSubdiv holes and are dropped, with their
  // vertices: the inner 2 x 2 faces remain, 16 x 2 x 2 faces at level 2.
  o.boundary = SubdivisionBoundary::none;
  Mesh holes = subdivide(grid, o);
  EXPECT_EQ(holes.face_count(), 64u);
  MeshCheck c = check_mesh(holes);
  EXPECT_EQ(c.unreferenced_vertices, 0u);
  EXPECT_EQ(c.components, 1u);
  for (const Vec3d& p : holes.positions) EXPECT_LE(std::max(std::fabs(p.x), std::fabs(p.y)), 0.5 + 1e-12);
  // The same with UVs and the limit: every kept UV is referenced and in range.
  Mesh with_uvs = grid;
  for (uint32_t v : with_uvs.face_vertices) {
    with_uvs.corner_texcoord.push_back(int32_t(with_uvs.texcoords.size()));
    with_uvs.texcoords.push_back({float(with_uvs.positions[v].x), float(with_uvs.positions[v].y)});
  }
  o.limit = true;
  Mesh holes_uv = subdivide(with_uvs, o);
  EXPECT_EQ(holes_uv.face_count(), 64u);
  EXPECT_EQ(holes_uv.file_normals.size(), holes_uv.vertex_count());
  std::vector<bool> referenced(holes_uv.texcoords.size(), false);
  for (int32_t t : holes_uv.corner_texcoord) {
    ASSERT_GE(t, 0);
    ASSERT_LT(size_t(t), holes_uv.texcoords.size());
    referenced[size_t(t)] = true;
  }
  EXPECT_EQ(std::count(referenced.begin(), referenced.end(), false), 0);
  for (const Vec3f& n : holes_uv.file_normals) EXPECT_NEAR(n.z, 1.0f, 1e-6f);  // a plane's limit normal
}

TEST(Subdivision, UnreferencedVerticesAreKeptInPlace) {
  Mesh m = tetrahedron();
  m.positions.push_back({5, 5, 5});
  for (bool limit : {false, true}) {
    SubdivisionOptions o = options(1);
    o.limit = limit;
    SubdivisionStats stats;
    Mesh out = subdivide(m, o, &stats);
    EXPECT_EQ(out.vertex_count(), 11u);             // 10 + the isolated one
    EXPECT_EQ(out.positions[4], (Vec3d{5, 5, 5}));  // vertex children of vertices come first
    if (limit) {
      EXPECT_EQ(out.file_normals[4], Vec3f{});  // no surface, no normal
      EXPECT_EQ(stats.limit_normal_fallbacks, 1u);
    }
  }
}

TEST(Subdivision, NonManifoldInputIsRefinedNotRejected) {
  // Three triangles on one edge: OpenSubdiv refines it as a sharp
  // non-manifold edge; the result is finite and keeps the fin structure.
  Mesh m;
  m.positions = {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}, {0.5, -1, 0}, {0.5, 0, 1}};
  m.add_face({0, 1, 2});
  m.add_face({1, 0, 3});
  m.add_face({0, 1, 4});
  Mesh out = subdivide(m, options(2));
  EXPECT_EQ(out.face_count(), 48u);
  for (const Vec3d& p : out.positions) EXPECT_TRUE(is_finite(p));
  EXPECT_GT(check_mesh(out).non_manifold_edges, 0u);
}

// --- UVs ----------------------------------------------------------------------------

TEST(Subdivision, PlanarGridKeepsALinearUvMap) {
  // A uniform grid over [0, 2] x [0, 1] with uv = (x / 2, y); as quads
  // (Catmull-Clark) and triangulated (Loop). The diagonals alternate so that
  // each grid corner is in one triangle: a boundary vertex with two faces is
  // not a corner for OpenSubdiv, and Loop's boundary rule would move it
  // diagonally inwards while its UV, on a chart boundary, stays.
  for (bool triangles : {false, true}) {
    Mesh m;
    const int n = 4;
    for (int j = 0; j <= n; ++j)
      for (int i = 0; i <= n; ++i) {
        m.positions.push_back({2.0 * i / n, 1.0 * j / n, 0});
        m.texcoords.push_back({float(i) / n, float(j) / n});
      }
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        uint32_t a = uint32_t(j * (n + 1) + i), b = a + 1, c = a + n + 2, d = a + n + 1;
        if (triangles && (i + j) % 2 == 0) {
          m.add_face({a, b, d});
          m.add_face({b, c, d});
        } else if (triangles) {
          m.add_face({a, b, c});
          m.add_face({a, c, d});
        } else {
          m.add_face({a, b, c, d});
        }
      }
    for (uint32_t v : m.face_vertices) m.corner_texcoord.push_back(int32_t(v));
    Mesh out = subdivide(m, options(3));
    ASSERT_TRUE(out.has_texcoords());
    ASSERT_EQ(out.corner_texcoord.size(), out.corner_count());
    for (size_t c = 0; c < out.corner_count(); ++c) {
      const Vec3d& p = out.positions[out.face_vertices[c]];
      Vec2f uv = corner_uv(out, c);
      EXPECT_NEAR(p.z, 0.0, 1e-12);
      EXPECT_NEAR(uv.u, p.x / 2, 1e-6) << "corner " << c << (triangles ? " (Loop)" : " (Catmull-Clark)");
      EXPECT_NEAR(uv.v, p.y, 1e-6) << "corner " << c;
    }
    // Connected UVs stay shared: one UV per vertex (no seam was made).
    std::set<int32_t> used(out.corner_texcoord.begin(), out.corner_texcoord.end());
    EXPECT_EQ(used.size(), out.vertex_count());
  }
}

TEST(Subdivision, CubeKeepsItsUvSeams) {
  // Each face of the cube is its own chart: cell (k % 3, k / 3) of a 3 x 2
  // atlas, inset by a margin, so every cube edge is a seam and every corner
  // has three UVs.
  Mesh m = cube();
  const float margin = 0.02f;
  struct Rect {
    float u0, v0, u1, v1;
  };
  std::vector<Rect> charts;
  for (size_t f = 0; f < 6; ++f) {
    Rect r{float(f % 3) / 3 + margin, float(f / 3) / 2 + margin, float(f % 3 + 1) / 3 - margin,
           float(f / 3 + 1) / 2 - margin};
    charts.push_back(r);
    for (Vec2f uv : {Vec2f{r.u0, r.v0}, Vec2f{r.u1, r.v0}, Vec2f{r.u1, r.v1}, Vec2f{r.u0, r.v1}}) {
      m.corner_texcoord.push_back(int32_t(m.texcoords.size()));
      m.texcoords.push_back(uv);
    }
  }
  Mesh out = subdivide(m, options(2));
  ASSERT_EQ(out.face_count(), 96u);
  ASSERT_EQ(out.vertex_count(), 98u);  // 26 + 48 edges + 24 faces
  auto inside = [](const Rect& r, Vec2f uv) {
    const float eps = 1e-6f;
    return uv.u >= r.u0 - eps && uv.u <= r.u1 + eps && uv.v >= r.v0 - eps && uv.v <= r.v1 + eps;
  };
  // Every refined face lies in exactly one chart; each chart is covered by 16
  // faces and keeps its rectangle outline exactly (linear chart boundaries).
  std::vector<int> faces_in_chart(6, 0);
  std::vector<Rect> covered(6, Rect{1, 1, 0, 0});
  for (size_t f = 0; f < out.face_count(); ++f) {
    int chart = -1;
    for (int k = 0; k < 6 && chart < 0; ++k) {
      bool all = true;
      for (uint32_t c = out.face_offsets[f]; c < out.face_offsets[f + 1]; ++c)
        all &= inside(charts[k], corner_uv(out, c));
      if (all) chart = k;
    }
    ASSERT_GE(chart, 0) << "face " << f << " spans charts";
    ++faces_in_chart[chart];
    for (uint32_t c = out.face_offsets[f]; c < out.face_offsets[f + 1]; ++c) {
      Vec2f uv = corner_uv(out, c);
      Rect& r = covered[chart];
      r.u0 = std::min(r.u0, uv.u), r.v0 = std::min(r.v0, uv.v), r.u1 = std::max(r.u1, uv.u),
      r.v1 = std::max(r.v1, uv.v);
    }
  }
  for (int k = 0; k < 6; ++k) {
    EXPECT_EQ(faces_in_chart[k], 16);
    EXPECT_FLOAT_EQ(covered[k].u0, charts[k].u0);
    EXPECT_FLOAT_EQ(covered[k].v0, charts[k].v0);
    EXPECT_FLOAT_EQ(covered[k].u1, charts[k].u1);
    EXPECT_FLOAT_EQ(covered[k].v1, charts[k].v1);
  }
  // Seams: the 8 corners have 3 UVs, the 12 x 3 other vertices on cube edges
  // have 2, the 54 inside a face have 1.
  std::vector<std::set<int32_t>> uvs_of(out.vertex_count());
  for (size_t c = 0; c < out.corner_count(); ++c) uvs_of[out.face_vertices[c]].insert(out.corner_texcoord[c]);
  std::map<size_t, size_t> histogram;
  for (const auto& s : uvs_of) ++histogram[s.size()];
  EXPECT_EQ(histogram[1], 54u);
  EXPECT_EQ(histogram[2], 36u);
  EXPECT_EQ(histogram[3], 8u);
}

TEST(Subdivision, FacesWithoutUvsStayWithout) {
  Mesh m = test::plane(2);  // 4 quads; the first two get UVs
  for (size_t c = 0; c < m.corner_count(); ++c) {
    bool with_uv = c < 8;
    m.corner_texcoord.push_back(with_uv ? int32_t(m.texcoords.size()) : -1);
    if (with_uv)
      m.texcoords.push_back({float(m.positions[m.face_vertices[c]].x), float(m.positions[m.face_vertices[c]].y)});
  }
  Mesh out = subdivide(m, options(1));
  ASSERT_EQ(out.face_count(), 16u);
  size_t with = 0, without = 0;
  for (size_t f = 0; f < out.face_count(); ++f) {
    int missing = 0;
    for (uint32_t c = out.face_offsets[f]; c < out.face_offsets[f + 1]; ++c) missing += out.corner_texcoord[c] < 0;
    EXPECT_TRUE(missing == 0 || missing == 4) << "face " << f;
    (missing ? without : with) += 1;
  }
  EXPECT_EQ(with, 8u);
  EXPECT_EQ(without, 8u);
}

// --- Limit surface -------------------------------------------------------------------

TEST(Subdivision, CatmullClarkCubeLimitSurface) {
  // Closed forms for the cube [-1, 1]^3: the limit of a face centre is
  // (0, 0, 68/81) (regular vertex mask (16 v + 4 sum e + sum f) / 36 at level
  // 1), that of a corner (1/2, 1/2, 1/2) (valence-3 mask (9 v + 4 sum e +
  // sum f) / 24). They are the nearest and farthest points from the centre.
  const double face_limit = 68.0 / 81.0, corner_limit = 0.5;
  const double r_min = face_limit, r_max = std::sqrt(3.0) * corner_limit;
  for (int levels : {1, 3}) {
    SubdivisionOptions o = options(levels);
    o.limit = true;
    SubdivisionStats stats;
    Mesh m = subdivide(cube(), o, &stats);
    ASSERT_TRUE(m.has_file_normals());
    ASSERT_EQ(m.file_normals.size(), m.vertex_count());
    EXPECT_EQ(stats.limit_normal_fallbacks, 0u);  // du x dv is oriented like the faces everywhere
    Mesh without_normals = m;
    without_normals.file_normals.clear();
    std::vector<Vec3f> face_based = vertex_normals(without_normals);
    size_t face_centres = 0, corners = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      Vec3d n(m.file_normals[v]);
      double r = length(p);
      EXPECT_GE(r, r_min - 1e-12) << "vertex " << v;
      EXPECT_LE(r, r_max + 1e-12) << "vertex " << v;
      EXPECT_LE(max_component(abs(p)), face_limit + 1e-12);
      EXPECT_NEAR(length(n), 1.0, 1e-6);
      EXPECT_GT(dot(n, p / r), 0.95) << "vertex " << v;                 // outward and nearly radial on this blob
      EXPECT_GT(dot(n, Vec3d(face_based[v])), 0.95) << "vertex " << v;  // agrees with the refined faces
      Vec3d a = abs(p);
      if (a.x < 1e-12 && a.y < 1e-12) {
        ++face_centres;
        EXPECT_NEAR(a.z, face_limit, 1e-12);
        EXPECT_NEAR(std::fabs(n.z), 1.0, 1e-6);
      }
      if (std::fabs(a.x - a.y) < 1e-12 && std::fabs(a.y - a.z) < 1e-12) {
        ++corners;
        EXPECT_NEAR(a.x, corner_limit, 1e-12);
        EXPECT_NEAR(std::fabs(n.x), 1.0 / std::sqrt(3.0), 1e-6);
      }
    }
    EXPECT_EQ(face_centres, 2u);  // on the z axis
    EXPECT_EQ(corners, 8u);
  }
}

TEST(Subdivision, WithoutLimitNoFileNormalsAndVerticesOutsideTheLimit) {
  // Refined (not limit) vertices of a convex mesh lie outside its limit
  // surface and approach it: the face centre vertex (z = 1 at level 1, the
  // face point) falls towards 68/81.
  double previous = 1.0 + 1e-9;
  for (int levels : {1, 2, 3, 4}) {
    Mesh m = subdivide(cube(), options(levels));
    EXPECT_FALSE(m.has_file_normals());
    double z = 0;
    for (const Vec3d& p : m.positions)
      if (std::fabs(p.x) < 1e-12 && std::fabs(p.y) < 1e-12 && p.z > 0) z = p.z;
    EXPECT_LT(z, previous);
    EXPECT_GT(z, 68.0 / 81.0);
    previous = z;
  }
  EXPECT_LT(previous - 68.0 / 81.0, 0.01);
}

// --- Errors ---------------------------------------------------------------------------

TEST(Subdivision, LoopOnQuadsIsAClearError) {
  expect_error([] { subdivide(cube(), options(1, SubdivisionScheme::loop), nullptr, "cube.obj"); }, ErrorCode::usage,
               "cube.obj: Loop subdivision needs an all-triangle mesh, but 6 of 6 faces have more than 3 corners");
}

TEST(Subdivision, LevelsAndFaceLimitAreCheckedBeforeAllocating) {
  expect_error([] { subdivide(cube(), options(9)); }, ErrorCode::usage, "subdivision levels must be 0..8");
  expect_error([] { subdivide(cube(), options(-1)); }, ErrorCode::usage, "subdivision levels must be 0..8");
  SubdivisionOptions o = options(3);
  o.max_faces = 383;  // the cube at level 3 has 384 faces
  expect_error([&] { subdivide(cube(), o, nullptr, "cube.obj"); }, ErrorCode::usage,
               "cube.obj: 3 levels of catmark subdivision would make 384 faces (from 6), above the limit of 383 faces");
  o.max_faces = 384;
  EXPECT_EQ(subdivide(cube(), o).face_count(), 384u);
  o.max_faces = 0;
  expect_error([&] { subdivide(cube(), o); }, ErrorCode::usage, "face limit must be 1..");
  // 8 levels of a 200 k-face mesh would be 13 G faces: refused at once, the
  // default limit applies.
  Mesh big = test::plane(450);
  expect_error([&] { subdivide(big, options(8)); }, ErrorCode::usage, "above the limit of 50000000 faces");
}

TEST(Subdivision, TopologyOpenSubdivRejectsIsReportedWithItsMessage) {
  // A polygon with more corners than OpenSubdiv's 16-bit local indices allow.
  Mesh m;
  const uint32_t n = 70000;
  std::vector<uint32_t> ring;
  for (uint32_t i = 0; i < n; ++i) {
    double a = 2 * M_PI * i / n;
    m.positions.push_back({std::cos(a), std::sin(a), 0});
    ring.push_back(i);
  }
  m.add_face(ring);
  expect_error([&] { subdivide(m, options(1), nullptr, "disc.obj"); }, ErrorCode::invalid_input,
               "disc.obj: OpenSubdiv rejects the mesh: face with 70000 vertices > 65535 max");
}

TEST(Subdivision, IndicesOutOfRangeAreRejected) {
  Mesh m = tetrahedron();
  m.face_vertices[5] = 9;
  expect_error([&] { subdivide(m, options(1)); }, ErrorCode::invalid_input, "refers to vertex 9");
  Mesh t = tetrahedron();
  t.texcoords = {{0, 0}};
  t.corner_texcoord.assign(t.corner_count(), 0);
  t.corner_texcoord[3] = 4;
  expect_error([&] { subdivide(t, options(1)); }, ErrorCode::invalid_input, "texture coordinate index out of range");
}

TEST(Subdivision, NamesRoundTrip) {
  for (auto s :
       {SubdivisionScheme::automatic, SubdivisionScheme::loop, SubdivisionScheme::catmark, SubdivisionScheme::bilinear})
    EXPECT_EQ(parse_subdivision_scheme(to_string(s)), s);
  for (auto b : {SubdivisionBoundary::edge, SubdivisionBoundary::corner, SubdivisionBoundary::none})
    EXPECT_EQ(parse_subdivision_boundary(to_string(b)), b);
  expect_error([] { parse_subdivision_scheme("butterfly"); }, ErrorCode::usage, "unknown subdivision scheme");
  expect_error([] { parse_subdivision_boundary("smooth"); }, ErrorCode::usage, "unknown subdivision boundary");
}

// --- A bake that converges ---------------------------------------------------------------

TEST(Subdivision, BakeUnderSubdividedCubeConvergesToTheLimitBounds) {
  // A point at the origin facing +z, under the Catmull-Clark cube centred at
  // (0, 0, d). Its limit surface lies between the spheres of radius 68/81
  // and sqrt(3)/2 (checked above), and a sphere of radius R at distance d
  // hides sin^2 = (R/d)^2 of the cosine-weighted hemisphere, so the limit
  // surface leaves 1 - (sqrt(3)/2 / d)^2 <= A <= 1 - (68/81 / d)^2. The
  // coarse cube is far below that band; the refined meshes approach it.
  const double d = 2.0;
  const double a_low = 1 - 0.75 / (d * d), a_high = 1 - std::pow(68.0 / 81.0 / d, 2);
  const uint32_t rays = 1 << 17;
  const double noise = 4 * std::sqrt(a_low * (1 - a_low) / rays);  // 4 standard errors
  Mesh base = test::box({-1, -1, d - 1}, {1, 1, d + 1});
  auto bake = [&](const Mesh& m) {
    auto scene = TracedScene::build(m, triangulate(m));
    SamplePoints pts = test::single_point(scene->frame(), {0, 0, 0}, {0, 0, 1});
    MonteCarloOptions o;
    o.rays = rays;
    o.seed = 3;
    return double(bake_monte_carlo(*scene, scene->frame(), pts, o)[0]);
  };
  auto band_error = [&](double a) { return a < a_low ? a_low - a : (a > a_high ? a - a_high : 0.0); };
  std::vector<double> errors;
  for (int levels = 0; levels <= 4; ++levels) {
    double a = bake(subdivide(base, options(levels)));
    errors.push_back(band_error(a));
    if (levels > 0) EXPECT_LT(errors[levels], errors[levels - 1] + noise) << "level " << levels << " A " << a;
  }
  EXPECT_GT(errors[0], 0.2);            // the cube is far from the limit
  EXPECT_LT(errors[4], errors[1] / 4);  // subdivision matters, and converges
  EXPECT_LT(errors[4], noise);          // inside the band at level 4
  // On the limit surface (with --limit) the mesh is inscribed: within the band.
  SubdivisionOptions limit = options(4);
  limit.limit = true;
  EXPECT_LT(band_error(bake(subdivide(base, limit))), noise + 0.002);
}

// --- The real binary ------------------------------------------------------------------------

namespace {

using aobox::test::CliRun;
using aobox::test::slurp;
bool exists(const std::string& path) { return aobox::test::file_exists(path); }
CliRun run(const std::string& dir, const std::string& args) { return aobox::test::run_aobox(AOBOX_BIN, dir, args); }

using PolyMesh = OpenMesh::PolyMesh_ArrayKernelT<>;

}  // namespace

TEST(SubdivisionCli, SubdivideWritesTheRefinedMesh) {
  std::string dir = test::temp_dir("subdiv-cli");
  std::string in = dir + "/cube.obj";
  test::write_obj(in, cube());
  for (const char* suffix : {"ply", "obj"}) {
    std::string out = dir + "/cube2." + suffix;
    CliRun r = run(dir, "subdivide " + in + " -o " + out + " --levels 2 -q");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    PolyMesh pm;
    OpenMesh::IO::Options opt;
    ASSERT_TRUE(OpenMesh::IO::read_mesh(pm, out, opt)) << out;
    EXPECT_EQ(pm.n_vertices(), 98u);
    EXPECT_EQ(pm.n_faces(), 96u);
    for (auto f : pm.faces()) EXPECT_EQ(pm.valence(f), 4u);
    Mesh back = read_mesh(out);
    EXPECT_TRUE(back.has_file_normals());
    for (const Vec3d& p : back.positions) EXPECT_LT(max_component(abs(p)), 1.0);  // rounded inside the cube
  }
  // UVs survive in OBJ output (cellar: a real lightmap set).
  std::string uv_out = dir + "/cellar1.obj";
  ASSERT_EQ(
      run(dir, std::string("subdivide ") + AOBOX_MESHES + "/cellar.obj -o " + uv_out + " --levels 1 -q").exit_code, 0);
  Mesh cellar = read_mesh(std::string(AOBOX_MESHES) + "/cellar.obj"), refined = read_mesh(uv_out);
  EXPECT_EQ(refined.face_count(), 4 * cellar.face_count());
  ASSERT_TRUE(refined.has_texcoords());
  for (int32_t t : refined.corner_texcoord) EXPECT_GE(t, 0);

  // Errors: Loop on quads, too many levels, the face limit; no output left.
  std::string bad = dir + "/bad.ply";
  CliRun loop = run(dir, "subdivide " + in + " -o " + bad + " --levels 1 --scheme loop");
  EXPECT_EQ(loop.exit_code, 1);
  EXPECT_NE(loop.err.find("Loop subdivision needs an all-triangle mesh"), std::string::npos) << loop.err;
  CliRun levels = run(dir, "subdivide " + in + " -o " + bad + " --levels 20");
  EXPECT_EQ(levels.exit_code, 1);
  EXPECT_NE(levels.err.find("--levels"), std::string::npos) << levels.err;
  CliRun limit = run(dir, "subdivide " + in + " -o " + bad + " --levels 4 --max-faces 1000");
  EXPECT_EQ(limit.exit_code, 1);
  EXPECT_NE(limit.err.find("would make 1536 faces"), std::string::npos) << limit.err;
  EXPECT_FALSE(exists(bad));
}

TEST(SubdivisionCli, BakeSubdividesBeforeBaking) {
  std::string dir = test::temp_dir("subdiv-bake");
  std::string in = dir + "/cube.obj", out = dir + "/baked.ply", report = dir + "/r.json";
  test::write_obj(in, cube());
  CliRun r = run(dir, "bake " + in + " -o " + out + " --subdivide 1 --rays 16 -q --report " + report);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  PolyMesh pm;
  OpenMesh::IO::Options opt;
  ASSERT_TRUE(OpenMesh::IO::read_mesh(pm, out, opt));
  EXPECT_EQ(pm.n_vertices(), 26u);
  EXPECT_EQ(pm.n_faces(), 24u);  // quads as refined
  std::string j = slurp(report);
  for (const char* key : {"\"subdivide\": 1", "\"scheme\": \"catmark\"", "\"per_level\"", "\"faces\": 24",
                          "\"vertices\": 26", "\"topology_seconds\"", "\"bytes_estimate\""})
    EXPECT_NE(j.find(key), std::string::npos) << key << "\n" << j;
  // The face limit stops a huge request at once, before any output exists.
  CliRun huge = run(dir, std::string("bake ") + AOBOX_MESHES + "/armadillo.ply -o " + dir + "/a.ply --subdivide 8");
  EXPECT_EQ(huge.exit_code, 1);
  EXPECT_NE(huge.err.find("above the limit of 50000000 faces"), std::string::npos) << huge.err;
  EXPECT_FALSE(exists(dir + "/a.ply"));
  CliRun too_many = run(dir, "bake " + in + " -o " + dir + "/b.ply --subdivide 20");
  EXPECT_EQ(too_many.exit_code, 1);
  EXPECT_NE(too_many.err.find("--subdivide"), std::string::npos) << too_many.err;
}
