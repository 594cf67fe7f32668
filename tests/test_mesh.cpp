// Reading meshes in every format, the checks, and the hard errors.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "points/spatial_order.h"
#include "scenes.h"

using namespace aobox;

namespace {

const char* kTetraObj =
    "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\n"
    "f 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n";

ErrorCode read_error(const std::string& path, std::string* message = nullptr) {
  try {
    read_mesh(path);
  } catch (const Error& e) {
    if (message) *message = e.what();
    return e.code();
  }
  ADD_FAILURE() << path << " was read without error";
  return ErrorCode::internal;
}

class MeshIo : public ::testing::Test {
 protected:
  std::string dir = test::temp_dir("mesh");
  std::string file(const std::string& name, const std::string& text) {
    std::string p = dir + "/" + name;
    test::write_text(p, text);
    return p;
  }
};

}  // namespace

TEST_F(MeshIo, ReadsAllFormatsAlike) {
  std::string ply_ascii =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 4\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n";
  std::string off = "OFF\n4 4 6\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 1 2 3\n3 2 0 3\n";
  std::string stl =
      "solid t\n"
      "facet normal 0 0 -1\nouter loop\nvertex 0 0 0\nvertex 0 1 0\nvertex 1 0 0\nendloop\nendfacet\n"
      "facet normal 0 -1 0\nouter loop\nvertex 0 0 0\nvertex 1 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "facet normal 1 1 1\nouter loop\nvertex 1 0 0\nvertex 0 1 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "facet normal -1 0 0\nouter loop\nvertex 0 1 0\nvertex 0 0 0\nvertex 0 0 1\nendloop\nendfacet\n"
      "endsolid t\n";
  for (const auto& [name, text] : std::vector<std::pair<std::string, std::string>>{
           {"t.obj", kTetraObj}, {"t.ply", ply_ascii}, {"t.off", off}, {"t.stl", stl}}) {
    Mesh m = read_mesh(file(name, text));
    MeshCheck c = check_mesh(m);
    EXPECT_EQ(c.vertices, 4u) << name;
    EXPECT_EQ(c.faces, 4u) << name;
    EXPECT_EQ(c.components, 1u) << name;
    EXPECT_EQ(c.boundary_edges, 0u) << name;
    EXPECT_EQ(c.warning_count(), 0u) << name;
    EXPECT_NEAR(c.bounds.diagonal(), std::sqrt(3.0), 1e-6) << name;
  }
}

TEST_F(MeshIo, KeepsPolygonsAndTriangulatesForTracing) {
  Mesh m = read_mesh(file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 2 0 0\nf 1 2 3 4\nf 2 5 3\n"));
  EXPECT_EQ(m.face_count(), 2u);
  EXPECT_EQ(m.face_size(0), 4u);
  Triangulation t = triangulate(m);
  EXPECT_EQ(t.triangles.size(), 3u);
  EXPECT_EQ(t.source_face[1], 0u);
  EXPECT_EQ(t.source_face[2], 1u);
}

// Concave polygons as IFC exports write them: an L and a square wall with a
// square window hole joined to its outline by a bridge. Their triangles cover
// the polygon once: areas sum to the polygon's, and no point of the hole or
// of the L's notch is inside one (a fan would cover both). A convex polygon
// keeps its fan.
TEST(Triangulation, ConcavePolygonsGetTrianglesThatDoNotOverlap) {
  auto triangle_area = [](const Mesh& m, const std::array<uint32_t, 3>& t) {
    return 0.5 * length(cross(m.positions[t[1]] - m.positions[t[0]], m.positions[t[2]] - m.positions[t[0]]));
  };
  auto covers = [](const Mesh& m, const std::array<uint32_t, 3>& t, Vec3d q) {
    auto side = [&](int a, int b) {
      const Vec3d& p = m.positions[t[a]];
      const Vec3d& r = m.positions[t[b]];
      return (r.x - p.x) * (q.y - p.y) - (q.x - p.x) * (r.y - p.y);
    };
    return side(0, 1) > 0 && side(1, 2) > 0 && side(2, 0) > 0;
  };
  struct Case {
    std::vector<Vec3d> corners;
    double area;
    Vec3d outside;  // a point of the hole or notch
  };
  const std::vector<Case> cases = {
      {{{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {1, 1, 0}, {1, 2, 0}, {0, 2, 0}}, 3.0, {1.5, 1.5, 0}},
      {{{0, 0, 0}, {3, 0, 0}, {3, 3, 0}, {0, 3, 0}, {0, 0, 0}, {1, 1, 0}, {1, 2, 0}, {2, 2, 0}, {2, 1, 0}, {1, 1, 0}},
       8.0,
       {1.5, 1.5, 0}},
  };
  for (const Case& c : cases) {
    Mesh m;
    m.positions = c.corners;
    std::vector<uint32_t> face(c.corners.size());
    for (uint32_t k = 0; k < face.size(); ++k) face[k] = k;
    m.add_face(face);
    Triangulation t = triangulate(m);
    double area = 0;
    for (const auto& tri : t.triangles) {
      area += triangle_area(m, tri);
      EXPECT_FALSE(covers(m, tri, c.outside)) << c.corners.size();
      EXPECT_GT(cross(m.positions[tri[1]] - m.positions[tri[0]], m.positions[tri[2]] - m.positions[tri[0]]).z, 0)
          << "wound as the polygon";
    }
    EXPECT_NEAR(area, c.area, 1e-12) << c.corners.size();
  }
  Mesh hexagon;
  for (int k = 0; k < 6; ++k) hexagon.positions.push_back({std::cos(k * M_PI / 3), std::sin(k * M_PI / 3), 0});
  hexagon.add_face({0, 1, 2, 3, 4, 5});
  Triangulation fan = triangulate(hexagon);
  ASSERT_EQ(fan.triangles.size(), 4u);
  for (uint32_t k = 0; k < 4; ++k) EXPECT_EQ(fan.source_corners[k], (std::array<uint32_t, 3>{0, k + 1, k + 2}));
}

// The check (what `aobox info` and the report print) counts the triangles
// triangulate gives: a concave face whose ear has no area (corners on a
// straight line) loses that triangle. The fuzzer's OFF file (fuzz_load_bake
// at 9be7c1a): the check said 12 triangles where 11 were traced.
TEST(Triangulation, CheckCountsTheTrianglesTriangulateGives) {
  const std::string path = test::temp_dir("straight-ear") + "/fuzzed.off";
  test::write_text(path,
                   "8 6 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 01 1\n4 0 3 2 1\n4 4 5 6 7\n4 01\n4 0 3 2 1\n"
                   "4 4 5 6 7\n4 0 1 5 4\n4 1 2 6 5\n4 2 3 7 6\n4 3 0 4 7\n");
  const Mesh m = read_mesh(path);
  const Triangulation t = triangulate(m);
  size_t by_face = 0;
  for (size_t f = 0; f < m.face_count(); ++f) by_face += face_triangle_count(m, f);
  EXPECT_EQ(by_face, t.triangles.size());
  EXPECT_EQ(check_mesh(m).triangles, t.triangles.size());
  EXPECT_LT(t.triangles.size(), 12u) << "no face lost its flat ear: the case no longer tests it";
}

// Every triangle's source corners are corners of its source face, in the
// face's order, and name the triangle's vertices: what texel points read UVs
// through. A quad, a pentagon and a face of two corners (no triangle).
TEST(Triangulation, SourceCornersMapEachTriangleBackToItsFace) {
  Mesh m;
  // On a circle: every face below is convex, so it gets a fan.
  for (int i = 0; i < 9; ++i) m.positions.push_back({std::cos(i * 0.6), std::sin(i * 0.6), 0.0});
  m.add_face({0, 1, 2, 3});     // quad: corners 0..3
  m.add_face({1, 7});           // two corners (4, 5): dropped, no triangle
  m.add_face({4, 5, 6, 7, 8});  // pentagon: corners 6..10
  m.add_face({8, 2, 0});        // triangle: corners 11..13
  Triangulation t = triangulate(m);
  ASSERT_EQ(t.triangles.size(), 2u + 3u + 1u);
  ASSERT_EQ(t.source_face.size(), t.triangles.size());
  ASSERT_EQ(t.source_corners.size(), t.triangles.size());
  const std::vector<uint32_t> face = {0, 0, 2, 2, 2, 3};
  const std::vector<std::array<uint32_t, 3>> corners = {{0, 1, 2}, {0, 2, 3},  {6, 7, 8},
                                                        {6, 8, 9}, {6, 9, 10}, {11, 12, 13}};
  std::vector<size_t> corner_uses(m.corner_count(), 0);
  for (size_t i = 0; i < t.triangles.size(); ++i) {
    EXPECT_EQ(t.source_face[i], face[i]) << i;
    EXPECT_EQ(t.source_corners[i], corners[i]) << i;
    uint32_t f = t.source_face[i];
    for (int k = 0; k < 3; ++k) {
      uint32_t c = t.source_corners[i][k];
      EXPECT_GE(c, m.face_offsets[f]) << i;
      EXPECT_LT(c, m.face_offsets[f + 1]) << i;
      EXPECT_EQ(t.triangles[i][k], m.face_vertices[c]) << i << " corner " << k;
      ++corner_uses[c];
    }
    // Same winding as the face: corners ascend within the face.
    EXPECT_LT(t.source_corners[i][0], t.source_corners[i][1]) << i;
    EXPECT_LT(t.source_corners[i][1], t.source_corners[i][2]) << i;
  }
  // Every corner of the kept faces is used; the dropped face's are not.
  for (uint32_t c = 0; c < m.corner_count(); ++c) EXPECT_EQ(corner_uses[c] > 0, c != 4 && c != 5) << c;
}

TEST_F(MeshIo, ReadsNormalsAndTexcoords) {
  Mesh m = read_mesh(file("n.obj",
                          "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 2\nvn 0 0 1\nvn 0 0 1\n"
                          "f 1/1/1 2/2/2 3/3/3\n"));
  ASSERT_TRUE(m.has_file_normals());
  ASSERT_TRUE(m.has_texcoords());
  std::vector<Vec3f> n = vertex_normals(m);
  EXPECT_EQ(n[0], Vec3f(0, 0, 1));  // normalised
  ASSERT_EQ(m.corner_texcoord.size(), 3u);
  EXPECT_FLOAT_EQ(m.texcoords[size_t(m.corner_texcoord[1])].u, 1.0f);
  EXPECT_FLOAT_EQ(m.texcoords[size_t(m.corner_texcoord[2])].v, 1.0f);
}

TEST_F(MeshIo, ComputesAngleWeightedNormals) {
  Mesh m = test::box({0, 0, 0}, {1, 1, 1});
  std::vector<Vec3f> n = vertex_normals(m);
  // A cube corner's angle-weighted normal is the diagonal.
  Vec3f expected = normalize_or_zero(Vec3f(-1, -1, -1));
  EXPECT_NEAR(dot(n[0], expected), 1.0f, 1e-6f);
}

TEST_F(MeshIo, CountsWarnings) {
  // Vertex 5 unreferenced; vertex 4 duplicates vertex 1; face 3 zero-area;
  // edge 1-2 shared by three faces.
  Mesh m = read_mesh(file("w.obj",
                          "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nv 1 0 0\nv 5 5 5\nv 0 -1 0\n"
                          "f 1 2 3\nf 2 3 4\nf 2 3 7\nf 1 2 5\n"));
  MeshCheck c = check_mesh(m);
  EXPECT_EQ(c.unreferenced_vertices, 1u);
  EXPECT_EQ(c.duplicate_vertices, 1u);
  EXPECT_EQ(c.degenerate_faces, 1u);
  EXPECT_EQ(c.non_manifold_edges, 1u);
  EXPECT_EQ(c.vertices_without_normal, 1u);  // vertex 5 touches only the zero-area face
}

TEST_F(MeshIo, VertexWithoutUsableNormalIsZeroNotNaN) {
  // Only a zero-area face touches these vertices.
  Mesh m = read_mesh(file("d.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n"));
  std::vector<Vec3f> n = vertex_normals(m);
  for (const Vec3f& v : n) EXPECT_EQ(v, Vec3f());
  EXPECT_EQ(check_mesh(m).vertices_without_normal, 3u);
}

TEST_F(MeshIo, HardErrors) {
  std::string msg;
  EXPECT_EQ(read_error(dir + "/missing.obj", &msg), ErrorCode::io);
  EXPECT_NE(msg.find("missing.obj"), std::string::npos);
  EXPECT_EQ(read_error(dir, &msg), ErrorCode::io);
  EXPECT_EQ(read_error(file("x.xyz", kTetraObj), &msg), ErrorCode::invalid_input);
  EXPECT_NE(msg.find("unknown mesh format"), std::string::npos) << msg;
  EXPECT_EQ(read_error(file("empty.obj", ""), &msg), ErrorCode::invalid_input);
  EXPECT_EQ(read_error(file("nofaces.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n"), &msg), ErrorCode::invalid_input);
  EXPECT_NE(msg.find("no faces"), std::string::npos) << msg;
  EXPECT_EQ(read_error(file("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n"), &msg), ErrorCode::invalid_input);
  EXPECT_NE(msg.find("non-finite"), std::string::npos) << msg;
  EXPECT_EQ(read_error(file("inf.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\ninf 0 0\n0 1 0\n3 0 1 2\n"),
                       &msg),
            ErrorCode::invalid_input);
  EXPECT_EQ(read_error(file("range.ply",
                            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                            "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n"),
                       &msg),
            ErrorCode::invalid_input);
  EXPECT_NE(msg.find("out of range"), std::string::npos) << msg;
  EXPECT_EQ(read_error(file("range.off", "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 9\n"), &msg),
            ErrorCode::invalid_input);
  EXPECT_EQ(read_error(file("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n"), &msg), ErrorCode::invalid_input);
}

TEST(SpatialOrder, IsAPermutationThatKeepsNeighboursTogetherAndTiesInIndexOrder) {
  // Points on a line, given in an order that jumps back and forth; two share
  // a position, and one is NaN (a corrupt input must not break the order).
  std::vector<aobox::Vec3f> positions;
  for (int i = 0; i < 64; ++i) positions.push_back({float((i * 37) % 64), 0.0f, 0.0f});
  positions.push_back(positions[5]);
  positions.push_back({NAN, 0.0f, 0.0f});
  std::vector<uint32_t> order = aobox::spatial_order(positions);
  ASSERT_EQ(order.size(), positions.size());
  std::vector<int> seen(positions.size(), 0);
  for (uint32_t i : order) ++seen[i];
  for (int count : seen) EXPECT_EQ(count, 1);
  // Along one axis the Morton order is the order of x.
  for (size_t k = 1; k < order.size(); ++k) {
    float a = positions[order[k - 1]].x, b = positions[order[k]].x;
    if (a == a && b == b) EXPECT_LE(a, b);
  }
  // The copy of point 5 comes right after it: equal codes, ties by index.
  auto at = [&](uint32_t i) { return std::find(order.begin(), order.end(), i) - order.begin(); };
  EXPECT_EQ(at(64), at(5) + 1);
  EXPECT_TRUE(aobox::spatial_order({}).empty());
}
