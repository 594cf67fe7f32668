// glTF 2.0 in and out (issue 20): the reader's transforms, modes, index
// types, sparse accessors and normalized UVs against scenes with known
// answers; round trips through the real binary (a vertex bake's _AO equals
// the PLY bake of the same scene flattened; a lightmap's embedded PNG equals
// the PNG bake); a sample model from Debian's assimp-testmodels baked and
// its output validated by hand and by gltfpack; bad input through the real
// binary. The test builds its glTF files with tinygltf or as JSON text.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <tiny_gltf.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cli_support.h"
#include "core/error.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "output/image_png.h"
#include "scenes.h"

namespace aobox {
namespace {

namespace tg = tinygltf;
using test::CliRun;
using test::slurp;

// --- Building glTF files -------------------------------------------------------------

std::string base64(const std::string& bytes) {
  static const char* kDigits = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < bytes.size(); i += 3) {
    uint32_t n = uint32_t(uint8_t(bytes[i])) << 16;
    if (i + 1 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 1])) << 8;
    if (i + 2 < bytes.size()) n |= uint32_t(uint8_t(bytes[i + 2]));
    out += kDigits[(n >> 18) & 63];
    out += kDigits[(n >> 12) & 63];
    out += i + 1 < bytes.size() ? kDigits[(n >> 6) & 63] : '=';
    out += i + 2 < bytes.size() ? kDigits[n & 63] : '=';
  }
  return out;
}

template <typename T>
std::string raw_bytes(const std::vector<T>& values) {
  return std::string(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(T));
}

// Appends `bytes` to buffer 0 (4-aligned) as a new view; returns its index.
int add_view(tg::Model& model, const std::string& bytes) {
  if (model.buffers.empty()) model.buffers.emplace_back();
  std::vector<unsigned char>& data = model.buffers[0].data;
  data.resize((data.size() + 3) / 4 * 4, 0);
  tg::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = bytes.size();
  data.insert(data.end(), bytes.begin(), bytes.end());
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

template <typename T>
int add_accessor(tg::Model& model, const std::vector<T>& values, int component_type, int type,
                 bool normalized = false) {
  tg::Accessor a;
  a.bufferView = add_view(model, raw_bytes(values));
  a.componentType = component_type;
  a.type = type;
  a.normalized = normalized;
  a.count = values.size() / size_t(tg::GetNumComponentsInType(uint32_t(type)));
  if (type == TINYGLTF_TYPE_VEC3 && component_type == TINYGLTF_COMPONENT_TYPE_FLOAT) {  // POSITION's min and max
    a.minValues = {1e30, 1e30, 1e30};
    a.maxValues = {-1e30, -1e30, -1e30};
    for (size_t i = 0; i < values.size(); ++i) {
      a.minValues[i % 3] = std::min(a.minValues[i % 3], double(values[i]));
      a.maxValues[i % 3] = std::max(a.maxValues[i % 3], double(values[i]));
    }
  }
  model.accessors.push_back(a);
  return int(model.accessors.size() - 1);
}

// A mesh of the triangles of `part` (aobox Mesh of triangles), with 8 or
// 16-bit indices and, when `part` has UVs, TEXCOORD_0 = the UVs and
// TEXCOORD_1 = the UVs halved (so that the sets differ).
int add_mesh(tg::Model& model, const Mesh& part, int index_type) {
  std::vector<float> p;
  for (const Vec3d& v : part.positions) p.insert(p.end(), {float(v.x), float(v.y), float(v.z)});
  tg::Primitive primitive;
  primitive.mode = TINYGLTF_MODE_TRIANGLES;
  primitive.attributes["POSITION"] = add_accessor(model, p, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3);
  if (index_type == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE)
    primitive.indices = add_accessor(model, std::vector<uint8_t>(part.face_vertices.begin(), part.face_vertices.end()),
                                     index_type, TINYGLTF_TYPE_SCALAR);
  else
    primitive.indices = add_accessor(model, std::vector<uint16_t>(part.face_vertices.begin(), part.face_vertices.end()),
                                     index_type, TINYGLTF_TYPE_SCALAR);
  if (part.has_texcoords()) {
    std::vector<float> uv0(part.vertex_count() * 2), uv1(part.vertex_count() * 2);
    for (size_t c = 0; c < part.corner_count(); ++c) {
      const Vec2f& t = part.texcoords[size_t(part.corner_texcoord[c])];
      size_t v = part.face_vertices[c];
      uv0[v * 2] = t.u, uv0[v * 2 + 1] = 1 - t.v;  // glTF's v runs down
      uv1[v * 2] = t.u / 2, uv1[v * 2 + 1] = 1 - t.v / 2;
    }
    primitive.attributes["TEXCOORD_0"] = add_accessor(model, uv0, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
    primitive.attributes["TEXCOORD_1"] = add_accessor(model, uv1, TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2);
  }
  tg::Mesh mesh;
  mesh.primitives.push_back(primitive);
  model.meshes.push_back(mesh);
  return int(model.meshes.size() - 1);
}

// Triangles with one vertex per corner use, so that per-vertex UVs hold;
// face f's UVs fill chart (f mod 3, f div 3) of a 3 x 2 grid.
Mesh box_triangles(const Vec3d& lo, const Vec3d& hi) {
  Mesh quads = test::box(lo, hi), tri;
  const Vec2f corner_uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (size_t f = 0; f < quads.face_count(); ++f) {
    uint32_t b = quads.face_offsets[f];
    for (uint32_t k : {0u, 1u, 2u, 0u, 2u, 3u}) {
      tri.positions.push_back(quads.positions[quads.face_vertices[b + k]]);
      tri.texcoords.push_back(
          {(float(f % 3) + 0.1f + 0.8f * corner_uv[k].u) / 3, (float(f / 3) + 0.1f + 0.8f * corner_uv[k].v) / 2});
    }
    uint32_t v = uint32_t(tri.vertex_count());
    tri.add_face({v - 6, v - 5, v - 4});
    tri.add_face({v - 3, v - 2, v - 1});
  }
  for (uint32_t c = 0; c < tri.corner_count(); ++c) tri.corner_texcoord.push_back(int32_t(tri.face_vertices[c]));
  return tri;
}

Mesh floor_quad(double half) {
  Mesh m;
  m.positions = {{-half, 0, -half}, {-half, 0, half}, {half, 0, half}, {half, 0, -half}};
  m.add_face({0, 1, 2});
  m.add_face({0, 2, 3});
  m.texcoords = {{0, 0}, {0, 1}, {1, 1}, {1, 0}};
  m.corner_texcoord = {0, 1, 2, 0, 2, 3};
  return m;
}

// The round-trip scene: node 0 (TRS: translation (1, 0, 0), scale 2) with a
// floor, its child node 1 (matrix: 90 degrees about y, then up by 0.25) with
// a box standing on the floor. Every coordinate and product is exact in
// float, so the flattened PLY holds the very same positions.
tg::Model two_node_scene() {
  tg::Model model;
  model.asset.version = "2.0";
  tg::Node root, child;
  root.mesh = add_mesh(model, floor_quad(1.0), TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE);
  root.translation = {1, 0, 0};
  root.scale = {2, 2, 2};
  root.children = {1};
  child.mesh =
      add_mesh(model, box_triangles({-0.25, 0, -0.125}, {0.25, 0.5, 0.125}), TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
  child.matrix = {0, 0, -1, 0, 0, 1, 0, 0, 1, 0, 0, 0, 0, 0.25, 0, 1};  // column-major: x -> -z, z -> x; lift 0.25
  model.nodes = {root, child};
  tg::Scene scene;
  scene.nodes = {0};
  model.scenes = {scene};
  model.defaultScene = 0;
  return model;
}

// The same scene by hand: world = root * child, applied to each part.
Mesh flattened_two_node_scene() {
  Mesh floor = floor_quad(1.0), box = box_triangles({-0.25, 0, -0.125}, {0.25, 0.5, 0.125}), flat;
  for (Vec3d& p : floor.positions) p = {2 * p.x + 1, 2 * p.y, 2 * p.z};
  for (Vec3d& p : box.positions) p = {2 * p.z + 1, 2 * (p.y + 0.25), 2 * -p.x};
  for (const Mesh* part : {&floor, &box}) {
    uint32_t base = uint32_t(flat.vertex_count());
    flat.positions.insert(flat.positions.end(), part->positions.begin(), part->positions.end());
    for (size_t f = 0; f < part->face_count(); ++f) {
      uint32_t b = part->face_offsets[f];
      flat.add_face(
          {base + part->face_vertices[b], base + part->face_vertices[b + 1], base + part->face_vertices[b + 2]});
    }
  }
  return flat;
}

void write_model(const tg::Model& model, const std::string& path) {
  tg::TinyGLTF writer;
  bool binary = file_suffix(path) == "glb";
  ASSERT_TRUE(writer.WriteGltfSceneToFile(&model, path, true, true, true, binary)) << path;
}

void write_ascii_ply(const std::string& path, const Mesh& mesh) {
  std::ostringstream s;
  s << "ply\nformat ascii 1.0\nelement vertex " << mesh.vertex_count()
    << "\nproperty double x\nproperty double y\nproperty double z\nelement face " << mesh.face_count()
    << "\nproperty list uchar int vertex_indices\nend_header\n";
  s.precision(17);
  for (const Vec3d& p : mesh.positions) s << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    s << mesh.face_size(f);
    for (uint32_t k = 0; k < mesh.face_size(f); ++k) s << ' ' << mesh.face_vertices[mesh.face_offsets[f] + k];
    s << '\n';
  }
  test::write_text(path, s.str());
}

// Loads any glTF without decoding images (their bytes stay in the model).
tg::Model load(const std::string& path) {
  tg::TinyGLTF loader;
  loader.SetImageLoader(
      [](tg::Image*, int, std::string*, std::string*, int, int, const unsigned char*, int, void*) { return true; },
      nullptr);
  tg::Model model;
  std::string err, warn;
  bool ok = file_suffix(path) == "glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                       : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  EXPECT_TRUE(ok) << path << ": " << err;
  return model;
}

std::vector<float> float_accessor(const tg::Model& model, int index) {
  const tg::Accessor& a = model.accessors[size_t(index)];
  const tg::BufferView& v = model.bufferViews[size_t(a.bufferView)];
  size_t n = a.count * size_t(tg::GetNumComponentsInType(uint32_t(a.type)));
  std::vector<float> out(n);
  EXPECT_EQ(a.componentType, TINYGLTF_COMPONENT_TYPE_FLOAT);
  std::memcpy(out.data(), model.buffers[size_t(v.buffer)].data.data() + v.byteOffset + a.byteOffset, n * 4);
  return out;
}

uint32_t le32(const std::string& bytes, size_t at) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + at, 4);
  return v;
}

// What glTF 2.0 requires of the layout: every accessor inside its view and
// its view inside its buffer, offsets multiples of the component size
// (3.6.2.4), and for a .glb the container's lengths (4.4).
void expect_valid_layout(const std::string& path) {
  SCOPED_TRACE(path);
  tg::Model model = load(path);
  for (size_t i = 0; i < model.accessors.size(); ++i) {
    const tg::Accessor& a = model.accessors[i];
    if (a.bufferView < 0) continue;
    ASSERT_LT(size_t(a.bufferView), model.bufferViews.size()) << "accessor " << i;
    const tg::BufferView& v = model.bufferViews[size_t(a.bufferView)];
    const size_t component = size_t(tg::GetComponentSizeInBytes(uint32_t(a.componentType)));
    const size_t element = component * size_t(tg::GetNumComponentsInType(uint32_t(a.type)));
    const size_t stride = v.byteStride ? v.byteStride : element;
    EXPECT_EQ(a.byteOffset % component, 0u) << "accessor " << i;
    EXPECT_EQ((v.byteOffset + a.byteOffset) % component, 0u) << "accessor " << i;
    EXPECT_LE(a.byteOffset + stride * (a.count - 1) + element, v.byteLength) << "accessor " << i;
  }
  for (size_t i = 0; i < model.bufferViews.size(); ++i) {
    const tg::BufferView& v = model.bufferViews[i];
    ASSERT_LT(size_t(v.buffer), model.buffers.size());
    EXPECT_LE(v.byteOffset + v.byteLength, model.buffers[size_t(v.buffer)].data.size()) << "view " << i;
  }
  if (file_suffix(path) != "glb") return;
  const std::string bytes = slurp(path);
  ASSERT_GE(bytes.size(), 20u);
  EXPECT_EQ(bytes.substr(0, 4), "glTF");
  EXPECT_EQ(le32(bytes, 4), 2u);
  EXPECT_EQ(le32(bytes, 8), bytes.size());
  const uint32_t json_length = le32(bytes, 12);
  EXPECT_EQ(json_length % 4, 0u);
  EXPECT_EQ(bytes.substr(16, 4), "JSON");
  if (20 + json_length < bytes.size()) {
    const uint32_t bin_length = le32(bytes, 20 + json_length);
    EXPECT_EQ(bin_length % 4, 0u);
    EXPECT_EQ(bytes.substr(24 + json_length, 4), std::string("BIN\0", 4));
    EXPECT_EQ(28 + json_length + bin_length, bytes.size());
    EXPECT_LE(model.buffers[0].data.size(), bin_length);
  }
}

class Gltf : public ::testing::Test {
 protected:
  std::string dir = test::temp_dir("gltf");
  void TearDown() override { std::system(("rm -rf " + dir).c_str()); }
  CliRun run(const std::string& args) { return test::run_aobox(AOBOX_BIN, dir, args); }
};

// --- The reader ------------------------------------------------------------------------

TEST_F(Gltf, NestedTransformsFlattenInNodeOrder) {
  const std::string path = dir + "/scene.glb";
  write_model(two_node_scene(), path);
  Mesh read = read_mesh(path);
  Mesh expected = flattened_two_node_scene();
  ASSERT_EQ(read.vertex_count(), expected.vertex_count());
  for (size_t v = 0; v < read.vertex_count(); ++v) EXPECT_EQ(read.positions[v], expected.positions[v]) << v;
  EXPECT_EQ(read.face_vertices, expected.face_vertices);
  EXPECT_EQ(read.uv_set, 0);
  // A lightmap asks for the second set when there is one: the halved UVs.
  Mesh second = read_mesh(path, {kUvSetPreferSecond});
  EXPECT_EQ(second.uv_set, 1);
  ASSERT_TRUE(second.has_texcoords());
  const Vec2f& t = second.texcoords[size_t(second.corner_texcoord[1])];  // floor corner (0, 1) -> (0, 0.5)
  EXPECT_FLOAT_EQ(t.u, 0.0f);
  EXPECT_FLOAT_EQ(t.v, 0.5f);
}

// JSON of one primitive over `buffer` (base64 in a data: URI), for the cases
// the tinygltf writer cannot make (bad accessors, modes, URIs).
std::string one_primitive_gltf(const std::string& buffer_uri, size_t buffer_bytes, const std::string& accessors,
                               const std::string& views, const std::string& primitive,
                               const std::string& node = R"({"mesh": 0})") {
  return R"({"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [)" + node +
         R"(], "meshes": [{"primitives": [)" + primitive + R"(]}], "accessors": [)" + accessors +
         R"(], "bufferViews": [)" + views + R"(], "buffers": [{"byteLength": )" + std::to_string(buffer_bytes) +
         R"(, "uri": ")" + buffer_uri + R"("}]})";
}

const std::vector<float> kSquare = {0, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 0};  // 4 corners of the unit square, z = 0

std::string data_uri(const std::string& bytes) { return "data:application/octet-stream;base64," + base64(bytes); }

TEST_F(Gltf, StripsFansSparseAndNormalizedUvs) {
  // Vertices 0..3 of the square; a strip 0 1 3 2 and a fan 0 1 2 3 cover it
  // in two triangles each, both facing +z.
  std::string bytes = raw_bytes(kSquare);                                             // 48 bytes: positions
  bytes += raw_bytes(std::vector<uint8_t>{0, 1, 3, 2});                               // 48: strip indices
  bytes += raw_bytes(std::vector<uint8_t>{0, 1, 2, 3});                               // 52: fan indices
  bytes += raw_bytes(std::vector<uint16_t>{0, 0, 65535, 0, 65535, 65535, 0, 65535});  // 56: UVs, normalized
  bytes += raw_bytes(std::vector<uint32_t>{2});                                       // 72: sparse index
  bytes += raw_bytes(std::vector<float>{0.5f, 0.5f, 1.0f});                           // 76: sparse value
  const std::string accessors =
      R"({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
         {"bufferView": 1, "componentType": 5121, "count": 4, "type": "SCALAR"},
         {"bufferView": 1, "byteOffset": 4, "componentType": 5121, "count": 4, "type": "SCALAR"},
         {"bufferView": 2, "componentType": 5123, "normalized": true, "count": 4, "type": "VEC2"},
         {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
          "sparse": {"count": 1, "indices": {"bufferView": 3, "componentType": 5125},
                     "values": {"bufferView": 4}}})";
  const std::string views =
      R"({"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 8},
         {"buffer": 0, "byteOffset": 56, "byteLength": 16}, {"buffer": 0, "byteOffset": 72, "byteLength": 4},
         {"buffer": 0, "byteOffset": 76, "byteLength": 12})";
  const std::string primitives = R"({"attributes": {"POSITION": 0, "TEXCOORD_0": 3}, "indices": 1, "mode": 5},
                                    {"attributes": {"POSITION": 4}, "indices": 2, "mode": 6})";
  const std::string path = dir + "/modes.gltf";
  test::write_text(path, one_primitive_gltf(data_uri(bytes), bytes.size(), accessors, views, primitives));
  Mesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.vertex_count(), 8u);
  ASSERT_EQ(mesh.face_count(), 4u);
  for (size_t f = 0; f < 4; ++f) {  // every triangle faces +z: strip winding kept
    const uint32_t* c = &mesh.face_vertices[mesh.face_offsets[f]];
    Vec3d n = cross(mesh.positions[c[1]] - mesh.positions[c[0]], mesh.positions[c[2]] - mesh.positions[c[0]]);
    EXPECT_GT(n.z, 0) << "triangle " << f;
  }
  EXPECT_EQ(mesh.positions[6], Vec3d(0.5, 0.5, 1.0));  // the sparse substitute of vertex 2
  EXPECT_EQ(mesh.positions[5], Vec3d(1, 0, 0));
  ASSERT_TRUE(mesh.has_texcoords());
  const Vec2f& uv = mesh.texcoords[2];  // (65535, 65535) / 65535 = (1, 1); v flipped to aobox's 0
  EXPECT_FLOAT_EQ(uv.u, 1.0f);
  EXPECT_FLOAT_EQ(uv.v, 0.0f);
  EXPECT_EQ(mesh.corner_texcoord[mesh.face_offsets[2]], -1);  // the fan has no UVs
}

TEST_F(Gltf, MirroringTransformKeepsFacesOutward) {
  const std::string bytes = raw_bytes(kSquare) + raw_bytes(std::vector<uint8_t>{0, 1, 2, 0, 2, 3});
  const std::string accessors =
      R"({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
         {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"})";
  const std::string views = R"({"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 6})";
  const std::string path = dir + "/mirror.gltf";
  test::write_text(path, one_primitive_gltf(data_uri(bytes), bytes.size(), accessors, views,
                                            R"({"attributes": {"POSITION": 0}, "indices": 1})",
                                            R"({"mesh": 0, "scale": [1, 1, -1]})"));
  Mesh mesh = read_mesh(path);
  ASSERT_EQ(mesh.face_count(), 2u);
  const uint32_t* c = &mesh.face_vertices[0];
  Vec3d n = cross(mesh.positions[c[1]] - mesh.positions[c[0]], mesh.positions[c[2]] - mesh.positions[c[0]]);
  // The mirror image in z of a face looking up +z looks down -z. Its corners
  // stay in z = 0, so only the reversed winding says so.
  EXPECT_LT(n.z, 0);
}

TEST_F(Gltf, NormalsTransformByTheInverseTranspose) {
  // A triangle in the plane x + y = 1 with its normal (1, 1, 0) / sqrt 2,
  // stretched by 2 along x: the plane becomes x / 2 + y = 1, normal
  // (1/2, 1, 0) / |.|; the matrix itself would give (2, 1, 0) / |.|.
  const float h = float(std::sqrt(0.5));
  const std::string bytes = raw_bytes(std::vector<float>{1, 0, 0, 0, 1, 0, 1, 0, 1}) +
                            raw_bytes(std::vector<float>{h, h, 0, h, h, 0, h, h, 0});
  const std::string accessors =
      R"({"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,1]},
         {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"})";
  const std::string views = R"({"buffer": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36, "byteLength": 36})";
  const std::string path = dir + "/stretched.gltf";
  test::write_text(path, one_primitive_gltf(data_uri(bytes), bytes.size(), accessors, views,
                                            R"({"attributes": {"POSITION": 0, "NORMAL": 1}})",
                                            R"({"mesh": 0, "scale": [2, 1, 1]})"));
  Mesh mesh = read_mesh(path);
  ASSERT_TRUE(mesh.has_file_normals());
  const double norm = std::sqrt(1.25);
  for (const Vec3f& n : mesh.file_normals) {
    EXPECT_NEAR(n.x, 0.5 / norm, 1e-6);
    EXPECT_NEAR(n.y, 1.0 / norm, 1e-6);
    EXPECT_NEAR(n.z, 0.0, 1e-6);
  }
  EXPECT_EQ(mesh.positions[0], Vec3d(2, 0, 0));
}

// --- Round trips through the binary -------------------------------------------------------

TEST_F(Gltf, VertexBakeRoundTripEqualsFlattenedPly) {
  const std::string scene = dir + "/scene.glb", flat = dir + "/flat.ply";
  write_model(two_node_scene(), scene);
  write_ascii_ply(flat, flattened_two_node_scene());
  const std::string options = " --method mc --rays 64 --seed 11 -q";
  CliRun a = run("bake " + scene + " -o " + dir + "/out.glb" + options);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  CliRun b = run("bake " + flat + " -o " + dir + "/flat_out.ply" + options);
  ASSERT_EQ(b.exit_code, 0) << b.err;

  tg::Model in = two_node_scene(), out = load(dir + "/out.glb");
  ASSERT_EQ(out.meshes.size(), in.meshes.size());
  std::vector<float> ao;
  for (size_t m = 0; m < out.meshes.size(); ++m) {
    const tg::Primitive& p = out.meshes[m].primitives[0];
    const size_t count = out.accessors[size_t(p.attributes.at("POSITION"))].count;
    EXPECT_EQ(count, in.accessors[size_t(in.meshes[m].primitives[0].attributes.at("POSITION"))].count);
    ASSERT_EQ(out.accessors[size_t(p.attributes.at("_AO"))].count, count);
    ASSERT_EQ(out.accessors[size_t(p.attributes.at("COLOR_0"))].count, count);
    EXPECT_EQ(p.attributes.count("TEXCOORD_1"), 1u);  // attributes kept
    std::vector<float> values = float_accessor(out, p.attributes.at("_AO"));
    std::vector<float> colour = float_accessor(out, p.attributes.at("COLOR_0"));
    for (size_t v = 0; v < count; ++v) EXPECT_EQ(colour[v * 3 + 1], std::clamp(values[v], 0.0f, 1.0f));
    ao.insert(ao.end(), values.begin(), values.end());
  }
  EXPECT_EQ(out.nodes[1].matrix, in.nodes[1].matrix);  // hierarchy kept
  EXPECT_EQ(out.nodes[0].children, in.nodes[0].children);
  std::vector<float> ply_ao;
  read_mesh_with_vertex_property(dir + "/flat_out.ply", "ao", ply_ao);
  ASSERT_EQ(ao.size(), ply_ao.size());
  size_t occluded = 0;
  for (size_t v = 0; v < ao.size(); ++v) {
    EXPECT_EQ(ao[v], ply_ao[v]) << "vertex " << v;
    occluded += ao[v] < 0.99f;
  }
  EXPECT_GT(occluded, 4u);  // the box shadows the floor: not a trivial all-open scene
  expect_valid_layout(dir + "/out.glb");

  // compare reads the _AO back: the two bakes are the same.
  CliRun c = run("compare " + dir + "/out.glb " + dir + "/flat_out.ply");
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.out.find("max"), std::string::npos) << c.out;
}

TEST_F(Gltf, SameSeedSameFileAtAnyThreadCount) {
  const std::string scene = dir + "/scene.glb";
  write_model(two_node_scene(), scene);
  for (const char* threads : {"1", "2"}) {
    CliRun r = run("bake " + scene + " -o " + dir + "/t" + threads + ".glb --rays 32 --seed 5 -q --threads " + threads);
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(slurp(dir + "/t1.glb"), slurp(dir + "/t2.glb"));
  // --uv-set 1 on a glTF without TEXCOORD_1: refused, naming the set.
  tg::Model model = two_node_scene();
  for (tg::Mesh& mesh : model.meshes) mesh.primitives[0].attributes.erase("TEXCOORD_1");
  const std::string first_only = dir + "/first_only.gltf";
  write_model(model, first_only);
  CliRun r = run("bake " + first_only + " --texels 8 -o " + dir + "/lm.png --uv-set 1");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("has no TEXCOORD_1"), std::string::npos) << r.err;
  CliRun automatic = run("bake " + first_only + " --texels 8 -o " + dir + "/lm.png --rays 4");
  EXPECT_EQ(automatic.exit_code, 0) << automatic.err;
  EXPECT_NE(automatic.err.find("baked with TEXCOORD_0"), std::string::npos) << automatic.err;
}

TEST_F(Gltf, InstancedMeshGetsOneCopyPerNode) {
  tg::Model model = two_node_scene();
  model.nodes[1].mesh = 0;  // both nodes show the floor
  auto& floor = model.meshes[0].primitives[0].attributes;
  floor["COLOR_0"] = floor.at("POSITION");  // a colour of its own (any VEC3 float will do)
  const std::string scene = dir + "/twice.gltf";
  write_model(model, scene);
  CliRun a = run("bake " + scene + " -o " + dir + "/out.gltf --rays 16");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("copied"), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("the COLOR_0 of 2 primitives replaced"), std::string::npos) << a.err;
  tg::Model out = load(dir + "/out.gltf");
  ASSERT_EQ(out.nodes[1].mesh, int(model.meshes.size()));  // a new mesh for the second node
  EXPECT_NE(out.meshes[0].primitives[0].attributes.at("_AO"), out.meshes.back().primitives[0].attributes.at("_AO"));
  expect_valid_layout(dir + "/out.gltf");
}

TEST_F(Gltf, LightmapBecomesOcclusionTextureOnSecondUvSet) {
  tg::Model model = two_node_scene();
  // A material with an occlusion texture already (an ORM image: a 1x1 PNG).
  GreyImage pixel;
  pixel.width = pixel.height = 1;
  pixel.samples = {200};
  const std::vector<uint8_t> orm_png = encode_grey_png(pixel);
  const std::string orm(orm_png.begin(), orm_png.end());
  tg::Image image;
  image.mimeType = "image/png";
  image.bufferView = add_view(model, orm);
  model.images.push_back(image);
  tg::Texture texture;
  texture.source = 0;
  model.textures.push_back(texture);
  tg::Material material;
  material.name = "painted";
  material.occlusionTexture.index = 0;
  material.pbrMetallicRoughness.metallicRoughnessTexture.index = 0;
  model.materials.push_back(material);
  model.meshes[1].primitives[0].material = 0;  // the box; the floor has no material
  const std::string scene = dir + "/scene.glb";
  write_model(model, scene);

  const std::string options = " --texels 32 --rays 16 --seed 3";
  CliRun a = run("bake " + scene + " -o " + dir + "/out.glb" + options);
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.err.find("baked with TEXCOORD_1"), std::string::npos) << a.err;
  EXPECT_NE(a.err.find("kept in the file unchanged"), std::string::npos) << a.err;
  CliRun b = run("bake " + scene + " -o " + dir + "/lightmap.png" + options);
  ASSERT_EQ(b.exit_code, 0) << b.err;

  tg::Model out = load(dir + "/out.glb");
  ASSERT_EQ(out.materials.size(), 2u);  // "painted" and a default one for the floor
  const int new_texture = out.materials[0].occlusionTexture.index;
  EXPECT_EQ(out.materials[1].occlusionTexture.index, new_texture);
  EXPECT_NE(new_texture, 0);
  EXPECT_EQ(out.materials[0].occlusionTexture.texCoord, 1);
  EXPECT_EQ(out.materials[0].pbrMetallicRoughness.metallicRoughnessTexture.index, 0);  // ORM untouched
  EXPECT_EQ(out.textures[0].source, 0);
  auto image_bytes = [&out](int texture_index) {
    const tg::Image& im = out.images[size_t(out.textures[size_t(texture_index)].source)];
    const tg::BufferView& v = out.bufferViews[size_t(im.bufferView)];
    return std::string(reinterpret_cast<const char*>(out.buffers[0].data.data()) + v.byteOffset, v.byteLength);
  };
  EXPECT_EQ(image_bytes(0), orm);
  EXPECT_EQ(image_bytes(new_texture), slurp(dir + "/lightmap.png"));  // the PNG bake, byte for byte
  expect_valid_layout(dir + "/out.glb");

  CliRun zero = run("bake " + scene + " -o " + dir + "/zero.gltf --uv-set 0" + options);
  ASSERT_EQ(zero.exit_code, 0) << zero.err;
  EXPECT_EQ(load(dir + "/zero.gltf").materials[0].occlusionTexture.texCoord, 0);
  expect_valid_layout(dir + "/zero.gltf");
}

// --- A real asset --------------------------------------------------------------------------

TEST_F(Gltf, SampleModelWithHierarchyBakesAndValidates) {
  const std::string model = "/usr/share/assimp/models/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb";
  struct stat st {};
  if (::stat(model.c_str(), &st) != 0) GTEST_SKIP() << "assimp-testmodels is not installed (" << model << ")";
  CliRun info = run("info " + model + " --format json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  const std::string out = dir + "/engine_ao.glb";
  CliRun a = run("bake " + model + " -o " + out + " --method cache --quality fast -q");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  expect_valid_layout(out);
  tg::Model in = load(model), baked = load(out);
  EXPECT_EQ(baked.nodes.size(), in.nodes.size());
  for (const tg::Mesh& mesh : baked.meshes)
    for (const tg::Primitive& p : mesh.primitives) {
      ASSERT_EQ(p.attributes.count("_AO"), 1u);
      EXPECT_EQ(baked.accessors[size_t(p.attributes.at("_AO"))].count,
                baked.accessors[size_t(p.attributes.at("POSITION"))].count);
    }
  if (::stat("/usr/bin/gltfpack", &st) != 0) GTEST_SKIP() << "gltfpack is not installed: second reader skipped";
  const std::string packed = dir + "/packed.glb";
  int status = std::system(("gltfpack -i " + out + " -o " + packed + " > " + dir + "/gltfpack.log 2>&1").c_str());
  EXPECT_EQ(status, 0) << slurp(dir + "/gltfpack.log");
  EXPECT_TRUE(test::file_exists(packed));
}

// --- Bad input through the binary ----------------------------------------------------------

void expect_refused(const CliRun& r, int code, const std::string& path, const std::string& problem) {
  EXPECT_EQ(r.exit_code, code) << r.err;
  const std::string first = r.err.substr(0, r.err.find('\n'));
  EXPECT_EQ(first.rfind("aobox error: " + path, 0), 0u) << r.err;
  EXPECT_NE(first.find(problem), std::string::npos) << "expected '" << problem << "' in: " << r.err;
}

TEST_F(Gltf, BadInputIsRefusedCleanly) {
  const std::string bytes = raw_bytes(kSquare) + raw_bytes(std::vector<uint8_t>{0, 1, 2, 0, 2, 3});
  const std::string good_accessors =
      R"({"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
         {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"})";
  const std::string views = R"({"buffer": 0, "byteLength": 48}, {"buffer": 0, "byteOffset": 48, "byteLength": 6})";
  const std::string primitive = R"({"attributes": {"POSITION": 0}, "indices": 1})";
  struct Case {
    std::string name, json;
    int code;
    std::string problem;
  };
  const std::string long_accessor =
      R"({"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
         {"bufferView": 1, "componentType": 5121, "count": 6, "type": "SCALAR"})";
  const std::vector<Case> cases = {
      {"missing_bin.gltf", one_primitive_gltf("missing.bin", bytes.size(), good_accessors, views, primitive), 2,
       "the buffer file it names"},
      {"out_of_range.gltf", one_primitive_gltf(data_uri(bytes), bytes.size(), long_accessor, views, primitive), 3,
       "run past the end of buffer view 0"},
      {"lines.gltf",
       one_primitive_gltf(data_uri(bytes), bytes.size(), good_accessors, views,
                          R"({"attributes": {"POSITION": 0}, "indices": 1, "mode": 1})"),
       3, "has mode LINES"},
      {"bad_uri.gltf",
       one_primitive_gltf("data:application/octet-stream;base64,@@@@", bytes.size(), good_accessors, views, primitive),
       3, "cannot be parsed as glTF 2.0"},
      {"cycle.gltf",
       one_primitive_gltf(data_uri(bytes), bytes.size(), good_accessors, views, primitive,
                          R"({"mesh": 0, "children": [0]})"),
       3, "reached twice"},
      // glTF 1.0, as assimp-testmodels' glTF/BoxTextured-glTF has it: scenes
      // as named objects, which tinygltf reads as none.
      {"version1.gltf", R"({"asset": {"version": "1.0"}, "scene": "s", "scenes": {"s": {"nodes": []}}})", 3,
       "is glTF 1.0; aobox reads glTF 2.0"},
      // Its binary container, version 1, which tinygltf refuses as invalid.
      {"version1.glb", std::string("glTF\x01\0\0\0\x30\0\0\0\x1e\0\0\0\0\0\0\0", 20) + R"({"asset":{"version":"1.0"}}   )",
       3, "is glTF 1.0; aobox reads glTF 2.0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    const std::string path = dir + "/" + c.name, out = dir + "/out_" + c.name;
    test::write_text(path, c.json);
    CliRun r = run("bake " + path + " -o " + out + " -q");
    expect_refused(r, c.code, path, c.problem);
    EXPECT_FALSE(test::file_exists(out)) << "partial output";
    EXPECT_EQ(slurp(path), c.json) << "input changed";
    CliRun i = run("info " + path);
    EXPECT_EQ(i.exit_code, c.code) << i.err;
  }
}

TEST_F(Gltf, GltfOutputNeedsGltfInputAndItsVertices) {
  const std::string obj = dir + "/plane.obj", scene = dir + "/scene.glb";
  test::write_obj(obj, test::plane(2));
  write_model(two_node_scene(), scene);
  expect_refused(run("bake " + obj + " -o " + dir + "/out.glb"), 1, dir + "/out.glb", "needs a .gltf or .glb input");
  CliRun sub = run("bake " + scene + " -o " + dir + "/out.glb --subdivide 1");
  EXPECT_EQ(sub.exit_code, 1) << sub.err;
  CliRun uv = run("bake " + obj + " -o " + dir + "/out.png --texels 8 --uv-set 1");
  EXPECT_EQ(uv.exit_code, 1) << uv.err;
  EXPECT_NE(uv.err.find("--uv-set 1 needs a glTF file"), std::string::npos) << uv.err;
  EXPECT_FALSE(test::file_exists(dir + "/out.glb"));
}

}  // namespace
}  // namespace aobox
