// The dialects of OFF, PLY, STL and OBJ that other tools read (issue 18):
// each file is made here, read with read_mesh, and its counts and values
// compared with the same mesh in the plain dialect. Also the cases that
// used to be read wrong without a word.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.h"
#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "output/mesh_writer.h"
#include "scenes.h"
#include "subdivision/subdivision.h"

using namespace aobox;

namespace {

// A unit cube: 8 vertices, 6 quads (12 triangles).
const char* kCubeVertices = "0 0 0\n1 0 0\n1 1 0\n0 1 0\n0 0 1\n1 0 1\n1 1 1\n0 1 1\n";
const char* kCubeFaces[6] = {"4 0 3 2 1", "4 4 5 6 7", "4 0 1 5 4", "4 1 2 6 5", "4 2 3 7 6", "4 3 0 4 7"};

std::string plain_off() {
  std::string s = std::string("OFF\n8 6 0\n") + kCubeVertices;
  for (const char* f : kCubeFaces) s += std::string(f) + "\n";
  return s;
}

template <typename T>
std::string bytes(const T& value) {
  return std::string(reinterpret_cast<const char*>(&value), sizeof value);
}

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  ASSERT_EQ(a.vertex_count(), b.vertex_count());
  ASSERT_EQ(a.face_count(), b.face_count());
  for (size_t v = 0; v < a.vertex_count(); ++v) {
    EXPECT_EQ(a.positions[v].x, b.positions[v].x) << v;
    EXPECT_EQ(a.positions[v].y, b.positions[v].y) << v;
    EXPECT_EQ(a.positions[v].z, b.positions[v].z) << v;
  }
  EXPECT_EQ(a.face_offsets, b.face_offsets);
  EXPECT_EQ(a.face_vertices, b.face_vertices);
}

class Dialects : public ::testing::Test {
 protected:
  std::string dir = test::temp_dir("dialects");
  void TearDown() override { std::system(("rm -rf " + dir).c_str()); }
  std::string file(const std::string& name, const std::string& content) {
    std::string p = dir + "/" + name;
    test::write_text(p, content);
    return p;
  }
  // Reads `content` as `name`, checks the file is unchanged.
  Mesh read(const std::string& name, const std::string& content) {
    std::string p = file(name, content);
    Mesh m = read_mesh(p);
    EXPECT_EQ(test::slurp(p), content) << "input changed";
    return m;
  }
  std::string read_error(const std::string& name, const std::string& content) {
    try {
      read_mesh(file(name, content));
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_input);
      return e.what();
    }
    ADD_FAILURE() << name << " was read without error";
    return {};
  }
};

// --- OFF ---------------------------------------------------------------------

TEST_F(Dialects, OffComments) {
  Mesh plain = read("plain.off", plain_off());
  ASSERT_EQ(plain.face_count(), 6u);
  // As in CGAL's mpi_triang.off and geomview's tref.off: before the
  // keyword, after it, between and after vertices and faces.
  std::string s = "# made by hand\n# two lines\nOFF # the keyword\n# counts next\n8 6 0\n";
  std::istringstream vertices(kCubeVertices);
  std::string line;
  for (int v = 0; std::getline(vertices, line); ++v) s += line + (v % 2 ? "  # vertex\n" : "\n#\n");
  for (const char* f : kCubeFaces) s += std::string(f) + " # a face\n";
  expect_same_mesh(read("comments.off", s), plain);
}

TEST_F(Dialects, OffFaceColours) {
  Mesh plain = read("plain.off", plain_off());
  // geomview's cube.off: RGBA floats; mushroom.off: RGB ints; icosa.off: RGB.
  const char* colours[6] = {" 1 0 0 1", " 0.5 0.5 0.5", " 255 0 0", " 0 255 0 255", " 0.1 0.2 0.3 0.4", " 1 1 1"};
  std::string s = std::string("OFF\n8 6 0\n") + kCubeVertices;
  for (int f = 0; f < 6; ++f) s += std::string(kCubeFaces[f]) + colours[f] + "\n";
  Mesh m = read("colours.off", s);
  expect_same_mesh(m, plain);
  EXPECT_EQ(check_mesh(m).triangles, 12u);
}

TEST_F(Dialects, OffColourMapIndex) {
  // One word after the indices is an index into a colour map; OpenMesh read
  // it as the next face's count (17 triangles instead of 12).
  Mesh plain = read("plain.off", plain_off());
  std::string s = std::string("OFF\n8 6 0\n") + kCubeVertices;
  for (int f = 0; f < 6; ++f) s += std::string(kCubeFaces[f]) + " " + std::to_string(f % 4) + "\n";
  Mesh m = read("colour_map.off", s);
  expect_same_mesh(m, plain);
  EXPECT_EQ(check_mesh(m).triangles, 12u);
}

TEST_F(Dialects, OffWithoutKeyword) {
  Mesh plain = read("plain.off", plain_off());
  std::string s = plain_off().substr(4);  // geomview's pieces/cube1.off starts at the counts
  ASSERT_EQ(s.substr(0, 5), "8 6 0");
  expect_same_mesh(read("no_keyword.off", s), plain);
}

TEST_F(Dialects, OffAmbiguousFaceLineRefused) {
  // Words after a face's indices that are no colour: a wrong vertex count.
  std::string s = std::string("OFF\n8 1 0\n") + kCubeVertices + "3 0 1 2 3 4 5 6 7\n";
  std::string e = read_error("five_words.off", s);
  EXPECT_NE(e.find("not a colour"), std::string::npos) << e;
  EXPECT_NE(e.find("is its vertex count right?"), std::string::npos) << e;
}

// --- PLY ---------------------------------------------------------------------

const char* kQuadPositions[4][3] = {{"0", "0", "0"}, {"2", "0", "0"}, {"2", "3", "0"}, {"0", "3", "0"}};

// Ascii PLY of a square of two triangles; `header_extra` goes after the format line.
std::string ascii_quad(const std::string& header_extra = "", const std::string& face_list = "uchar int") {
  std::string s = "ply\nformat ascii 1.0\n" + header_extra +
                  "element vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
                  "element face 2\nproperty list " +
                  face_list + " vertex_indices\nend_header\n";
  for (auto& p : kQuadPositions) s += std::string(p[0]) + " " + p[1] + " " + p[2] + "\n";
  return s + "3 0 1 2\n3 0 2 3\n";
}

// Binary little-endian PLY of the same square, coordinates of `coordinate`
// type T, face lists of count type C and index type I.
template <typename T, typename C, typename I>
std::string binary_quad(const std::string& coordinate, const std::string& count, const std::string& index) {
  std::string s = "ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty " + coordinate + " x\nproperty " +
                  coordinate + " y\nproperty " + coordinate + " z\nelement face 2\nproperty list " + count + " " +
                  index + " vertex_indices\nend_header\n";
  for (auto& p : kQuadPositions)
    for (const char* c : p) s += bytes(T(std::atoi(c)));
  for (auto face : {std::vector<int>{0, 1, 2}, std::vector<int>{0, 2, 3}}) {
    s += bytes(C(3));
    for (int i : face) s += bytes(I(i));
  }
  return s;
}

TEST_F(Dialects, PlyBareHeaderLine) {
  Mesh plain = read("plain.ply", ascii_quad());
  ASSERT_EQ(plain.face_count(), 2u);
  // Blender 2.47 (assimp-testmodels' PLY/Wuson.ply) wrote a line without `comment`.
  Mesh m = read("bare.ply", ascii_quad("Created by Blender3D 2.47 - www.blender.org, source file: ''\n"));
  expect_same_mesh(m, plain);
  ASSERT_EQ(m.read_notes.size(), 1u);  // one warning
  EXPECT_NE(m.read_notes[0].find("without a keyword"), std::string::npos) << m.read_notes[0];
  EXPECT_EQ(check_mesh(m).read_notes.size(), 1u);
  EXPECT_TRUE(plain.read_notes.empty());
}

TEST_F(Dialects, ReadNotesSurviveSubdivision) {
  // `bake --subdivide` checks the refined mesh: the warning must still be there.
  Mesh m = read("bare.ply", ascii_quad("Created by Blender3D 2.47\n"));
  SubdivisionOptions options;
  options.levels = 1;
  Mesh refined = subdivide(m, options);
  EXPECT_GT(refined.face_count(), m.face_count());
  EXPECT_EQ(refined.read_notes, m.read_notes);
}

TEST_F(Dialects, PlyIntegerCoordinates) {
  Mesh plain = read("plain.ply", binary_quad<float, uint8_t, int32_t>("float", "uchar", "int"));
  expect_same_mesh(read("int.ply", binary_quad<int32_t, uint8_t, int32_t>("int", "uchar", "int")), plain);
  expect_same_mesh(read("short.ply", binary_quad<int16_t, uint8_t, int32_t>("short", "uchar", "int")), plain);
  std::string ascii = ascii_quad();
  ascii.replace(ascii.find("float x"), 5, "int");
  ascii.replace(ascii.find("float y"), 5, "short");
  expect_same_mesh(read("ascii_int.ply", ascii), plain);
}

TEST_F(Dialects, PlyListTypes) {
  Mesh plain = read("plain.ply", binary_quad<float, uint8_t, int32_t>("float", "uchar", "int"));
  expect_same_mesh(read("char.ply", binary_quad<float, int8_t, int8_t>("float", "char", "char")), plain);
  expect_same_mesh(read("short.ply", binary_quad<float, int16_t, int16_t>("float", "short", "short")), plain);
  expect_same_mesh(read("ushort.ply", binary_quad<float, uint16_t, uint16_t>("float", "ushort", "ushort")), plain);
  expect_same_mesh(read("uint.ply", binary_quad<float, uint32_t, uint32_t>("float", "uint", "uint")), plain);
  expect_same_mesh(read("uchar_uint.ply", binary_quad<float, uint8_t, uint32_t>("float", "uchar", "uint")), plain);
  expect_same_mesh(read("ascii_ushort.ply", ascii_quad("", "ushort ushort")), plain);
}

TEST_F(Dialects, PlyFaceBeforeVertex) {
  Mesh plain = read("plain.ply", ascii_quad());
  std::string s =
      "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
      "element vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n3 0 1 2\n3 0 2 3\n";
  for (auto& p : kQuadPositions) s += std::string(p[0]) + " " + p[1] + " " + p[2] + "\n";
  expect_same_mesh(read("face_first.ply", s), plain);
}

TEST_F(Dialects, PlyTriangleStrips) {
  // Two strips: the square's two triangles, then again with a -1 restart
  // (as the Stanford scans write them); the strip's second triangle is
  // reversed to keep the winding.
  std::string plain_text = ascii_quad();
  plain_text.replace(plain_text.find("element face 2"), 14, "element face 4");
  plain_text += "3 0 1 3\n3 3 1 2\n3 0 1 3\n3 3 1 2\n";
  plain_text.replace(plain_text.find("3 0 1 2\n3 0 2 3\n"), 16, "");
  Mesh plain = read("plain.ply", plain_text);
  ASSERT_EQ(plain.face_count(), 4u);
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "element tristrips 1\nproperty list int int vertex_indices\nend_header\n";
  for (auto& p : kQuadPositions) s += std::string(p[0]) + " " + p[1] + " " + p[2] + "\n";
  s += "9 0 1 3 2 -1 0 1 3 2\n";
  expect_same_mesh(read("strips.ply", s), plain);
}

TEST_F(Dialects, PlyHugeComment) {
  Mesh plain = read("plain.ply", ascii_quad());
  std::string comment = "comment " + std::string(1500000, 'x') + "\n";  // over the old 1 MiB header limit
  expect_same_mesh(read("long_comment.ply", ascii_quad(comment)), plain);
}

TEST_F(Dialects, PlyNanNormalsReplaced) {
  // docs/stability.md: unusable file normals are replaced by computed ones, counted.
  std::string s =
      "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\n"
      "property float nx\nproperty float ny\nproperty float nz\n"
      "element face 2\nproperty list uchar int vertex_indices\nend_header\n";
  for (int v = 0; v < 4; ++v)
    s += std::string(kQuadPositions[v][0]) + " " + kQuadPositions[v][1] + " " + kQuadPositions[v][2] +
         (v == 1 ? " nan nan nan\n" : " 0 0 1\n");
  s += "3 0 1 2\n3 0 2 3\n";
  Mesh m = read("nan_normals.ply", s);
  expect_same_mesh(m, read("plain.ply", ascii_quad()));
  ASSERT_TRUE(m.has_file_normals());
  EXPECT_TRUE(std::isnan(m.file_normals[1].x));
  EXPECT_EQ(m.file_normals[0].z, 1.0f);
  std::vector<Vec3f> normals;
  MeshCheck c = check_mesh(m, &normals);
  EXPECT_EQ(c.file_normals_replaced, 1u);
  EXPECT_NEAR(normals[1].z, 1.0f, 1e-6f);
  // A NaN coordinate is still refused.
  std::string bad = s;
  bad.replace(bad.find("2 0 0 nan"), 9, "nan 0 0 0");
  EXPECT_NE(read_error("nan_position.ply", bad).find("'nan' is not a finite number"), std::string::npos);
}

// --- STL ---------------------------------------------------------------------

std::string ascii_stl_facets() {
  return "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 2 0 0\n  vertex 2 3 0\n endloop\nendfacet\n"
         "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 2 3 0\n  vertex 0 3 0\n endloop\nendfacet\n";
}
std::string plain_ascii_stl() { return "solid quad\n" + ascii_stl_facets() + "endsolid quad\n"; }

std::string upper(std::string s) {
  for (char& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

TEST_F(Dialects, StlLeadingBlankLines) {
  Mesh plain = read("plain.stl", plain_ascii_stl());
  ASSERT_EQ(plain.vertex_count(), 4u);
  ASSERT_EQ(plain.face_count(), 2u);
  expect_same_mesh(read("blanks.stl", "\n  \n\t\n   " + plain_ascii_stl()), plain);
}

TEST_F(Dialects, StlUpperCase) {
  Mesh plain = read("plain.stl", plain_ascii_stl());
  expect_same_mesh(read("upper.stl", upper(plain_ascii_stl())), plain);
}

TEST_F(Dialects, StlBinaryCountZeroOverFacets) {
  Mesh plain = read("plain.stl", plain_ascii_stl());
  auto binary = [](uint32_t count) {
    std::string s(80, ' ');
    s += bytes(count);
    const float t[2][12] = {{0, 0, 1, 0, 0, 0, 2, 0, 0, 2, 3, 0}, {0, 0, 1, 0, 0, 0, 2, 3, 0, 0, 3, 0}};
    for (auto& facet : t) {
      for (float f : facet) s += bytes(f);
      s += std::string(2, '\0');
    }
    return s;
  };
  expect_same_mesh(read("count.stl", binary(2)), plain);
  expect_same_mesh(read("count_zero.stl", binary(0)), plain);  // Blender reads the facets
}

TEST_F(Dialects, StlAsciiCutMidFacetIsTruncated) {
  std::string whole = plain_ascii_stl();
  std::string cut = whole.substr(0, whole.find("vertex 0 3 0"));  // the second facet's last corner missing
  std::string e = read_error("cut.stl", cut);
  EXPECT_NE(e.find("ends inside a facet after 1 whole facets (truncated)"), std::string::npos) << e;
  e = read_error("no_endsolid.stl", "solid quad\n" + ascii_stl_facets());
  EXPECT_NE(e.find("ends without endsolid after 2 whole facets (truncated)"), std::string::npos) << e;
}

TEST_F(Dialects, StlFacetWithTwoEqualCornersIsKept) {
  // OpenMesh dropped it (56 of assimp-testmodels' Spider_binary.stl's 1368).
  std::string s = plain_ascii_stl();
  s.insert(s.find("endsolid"),
           "facet normal 0 0 1\n outer loop\n  vertex 0 0 0\n  vertex 0 0 0\n  vertex 2 3 0\n endloop\nendfacet\n");
  Mesh m = read("degenerate.stl", s);
  ASSERT_EQ(m.face_count(), 3u);
  EXPECT_EQ(m.vertex_count(), 4u);  // equal corners are one vertex
  EXPECT_EQ(m.face_vertices[6], m.face_vertices[7]);
  EXPECT_EQ(check_mesh(m).degenerate_faces, 1u);
  // -0 and 0 are one position, as in OpenMesh's reader.
  std::string signed_zero = plain_ascii_stl();
  signed_zero.replace(signed_zero.rfind("vertex 0 0 0"), 12, "vertex -0 0 -0");
  EXPECT_EQ(read("signed_zero.stl", signed_zero).vertex_count(), 4u);
}

// --- OBJ ---------------------------------------------------------------------

const std::string kQuadObj = "v 0 0 0\nv 2 0 0\nv 2 3 0\nv 0 3 0\nf 1 2 3\nf 1 3 4\n";

std::string utf16(const std::string& ascii, bool big_endian) {
  std::string s = big_endian ? "\xfe\xff" : "\xff\xfe";
  for (char c : ascii) s += big_endian ? std::string{'\0', c} : std::string{c, '\0'};
  return s;
}

TEST_F(Dialects, ObjUtf8ByteOrderMark) {
  Mesh plain = read("plain.obj", kQuadObj);
  ASSERT_EQ(plain.vertex_count(), 4u);
  expect_same_mesh(read("bom.obj", "\xef\xbb\xbf" + kQuadObj), plain);  // the first vertex was lost
}

TEST_F(Dialects, ObjUtf16WithByteOrderMark) {
  Mesh plain = read("plain.obj", kQuadObj);
  expect_same_mesh(read("utf16be.obj", utf16(kQuadObj, true)), plain);  // assimp's OBJ/box_UTF16BE.obj
  expect_same_mesh(read("utf16le.obj", utf16(kQuadObj, false)), plain);
  EXPECT_NE(read_error("odd.obj", utf16(kQuadObj, false) + "x").find("odd number of bytes"), std::string::npos);
}

// Classic Mac OS line ends (CR alone): OpenMesh read one long line ("has no
// faces"). Read as lines, with or without a byte-order mark; CR LF as before.
TEST_F(Dialects, ObjCrOnlyLineEndings) {
  Mesh plain = read("plain.obj", kQuadObj);
  std::string cr = kQuadObj, crlf;
  std::replace(cr.begin(), cr.end(), '\n', '\r');
  for (char c : kQuadObj) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  expect_same_mesh(read("cr.obj", cr), plain);
  expect_same_mesh(read("cr_bom.obj", "\xef\xbb\xbf" + cr), plain);
  expect_same_mesh(read("crlf.obj", crlf), plain);
}

// --- Said, not silent ----------------------------------------------------------

TEST_F(Dialects, MoreOffFacesThanTheHeaderSaysWarns) {
  Mesh m = read("extra.off", plain_off() + "4 0 1 2 3\n");
  EXPECT_EQ(m.face_count(), 6u);
  ASSERT_EQ(m.read_notes.size(), 1u);
  EXPECT_EQ(m.read_notes[0], "1 OFF line after the header's 6 faces ignored");
  EXPECT_TRUE(read("plain.off", plain_off()).read_notes.empty());
}

TEST_F(Dialects, PlyDataAfterTheElementsWarns) {
  Mesh m = read("extra.ply", ascii_quad() + "3 0 1 2\n");
  EXPECT_EQ(m.face_count(), 2u);
  ASSERT_EQ(m.read_notes.size(), 1u);
  EXPECT_EQ(m.read_notes[0], "data after the PLY header's elements ignored");
}

TEST_F(Dialects, ObjIndexTooLargeIsAnError) {
  std::string e = read_error("huge_index.obj", kQuadObj + "f 1 2 99999999999999999999\n");
  EXPECT_NE(e.find("line 7: face corner '99999999999999999999' has a vertex index too large"), std::string::npos) << e;
}

// --- Writing -----------------------------------------------------------------

TEST(MeshColours, SrgbEncodedByDefault) {
  EXPECT_EQ(accessibility_to_srgb_byte(0.0f), 0);
  EXPECT_EQ(accessibility_to_srgb_byte(1.0f), 255);
  // ao = 0.5 must show as half-way grey once Blender decodes sRGB: 188 (0.7354).
  EXPECT_EQ(accessibility_to_srgb_byte(0.5f), 188);
  EXPECT_EQ(accessibility_to_byte(0.5f), 128);
  EXPECT_NEAR(srgb_encoded(0.214f), 0.5f, 1e-3f);
}

TEST(MeshLimits, PolygonOverPlyLimitRefusedBeforeWriting) {
  Mesh m;
  std::vector<uint32_t> corners;
  for (uint32_t k = 0; k < 300; ++k) {
    double t = 2 * M_PI * k / 300;
    m.positions.push_back({std::cos(t), std::sin(t), 0});
    corners.push_back(k);
  }
  m.add_face(corners);
  try {
    check_mesh_fits_format("/nonexistent/out.ply", m);
    ADD_FAILURE() << "a 300-corner face fits PLY";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::io);
    EXPECT_NE(std::string(e.what()).find("face 0 has 300 corners"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(check_mesh_fits_format("/nonexistent/out.obj", m));
}

}  // namespace
