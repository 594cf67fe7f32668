// Adapter: tinygltf (Debian's libtinygltf-dev, glTF 2.0 loader and saver) ->
// aobox::Mesh, and the baked scene back to glTF. The only file that includes
// tinygltf (gltf_io.h says what is read and written, docs/gltf.md why).
//
// tinygltf parses the JSON, the GLB container and the buffers (files and
// data: URIs); aobox checks every accessor it reads against its buffer view
// and buffer itself, because tinygltf does not. Images are never decoded:
// their bytes are kept as they are, so the output carries them unchanged.
#include <sys/stat.h>
#include <tiny_gltf.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "core/error.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"

namespace aobox {

namespace {

namespace tg = tinygltf;

// A problem with the file's content; becomes invalid_input naming the file.
struct GltfProblem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// --- Loading -------------------------------------------------------------------

// What the loader saw beyond the model: the first file that could not be
// read (a buffer or image it names), and the encoded bytes of images that
// came as data: URIs (tinygltf keeps no trace of those once decoded).
struct LoadRecord {
  std::string unreadable_file;
  std::map<int, std::vector<unsigned char>> data_uri_images;
};

// Only regular files count: a buffer URI naming a FIFO or a device
// (/dev/zero) would block or never end.
bool file_exists_recording(const std::string& path, void* user) {
  struct stat st {};
  bool exists = ::stat(path.c_str(), &st) == 0 && S_ISREG(st.st_mode);
  auto* record = static_cast<LoadRecord*>(user);
  if (!exists && record->unreadable_file.empty()) record->unreadable_file = path;
  return exists;
}

bool read_whole_file_recording(std::vector<unsigned char>* out, std::string* err, const std::string& path, void* user) {
  bool ok = tg::ReadWholeFile(out, err, path, nullptr);
  auto* record = static_cast<LoadRecord*>(user);
  if (!ok && record->unreadable_file.empty()) record->unreadable_file = path;
  return ok;
}

std::string expand_nothing(const std::string& path, void*) { return path; }  // no ~ or $VAR expansion

bool refuse_writing(std::string* err, const std::string&, const std::vector<unsigned char>&, void*) {
  if (err) *err = "aobox writes its output itself";
  return false;
}

// The image "loader": keeps the encoded bytes of data: URI images (to move
// them into a buffer view on output) and decodes nothing.
bool keep_image_bytes(tg::Image* image, int index, std::string*, std::string*, int, int, const unsigned char* bytes,
                      int size, void* user) {
  if (image->uri.empty() && image->bufferView < 0)
    static_cast<LoadRecord*>(user)->data_uri_images[index].assign(bytes, bytes + size);
  return true;
}

std::string first_line(const std::string& text) {
  std::string line = text.substr(0, text.find('\n'));
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  return line;
}

// Compression extensions put the geometry where tinygltf (built without
// Draco) and aobox do not read it: refused rather than baked as zeros.
void refuse_compressed(const std::string& path, const tg::Model& model) {
  for (const std::string& extension : model.extensionsRequired)
    if (extension == "KHR_draco_mesh_compression" || extension == "EXT_meshopt_compression" ||
        extension == "KHR_meshopt_compression")
      throw file_error(ErrorCode::invalid_input, path,
                       "uses " + extension +
                           ", which aobox cannot decode (gltfpack or Blender can write it "
                           "uncompressed)");
}

// glTF 1.0 (2015; assimp-testmodels' glTF folder, COLLADA2GLTF's output)
// has scenes, nodes and meshes as named objects, which tinygltf reads as
// none (a ".gltf": "has no scene") or refuses (a ".glb": "Invalid glTF
// binary"). Named for what it is, with a converter Debian has.
Error gltf1_error(const std::string& path) {
  return file_error(ErrorCode::invalid_input, path,
                    "is glTF 1.0; aobox reads glTF 2.0 (convert it, for example: assimp export FILE OUT.glb)");
}

// A binary glTF's container version (bytes 4..7 after the magic "glTF"), or 0.
uint32_t glb_container_version(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  char header[8] = {};
  if (!in.read(header, sizeof header) || std::string(header, 4) != "glTF") return 0;
  return uint32_t(uint8_t(header[4])) | uint32_t(uint8_t(header[5])) << 8 | uint32_t(uint8_t(header[6])) << 16 |
         uint32_t(uint8_t(header[7])) << 24;
}

tg::Model load_model(const std::string& path, LoadRecord& record) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw file_error(ErrorCode::io, path, "no such file");
  if (S_ISDIR(st.st_mode)) throw file_error(ErrorCode::io, path, "is a directory, not a mesh file");
  tg::TinyGLTF loader;
  loader.SetFsCallbacks(
      {&file_exists_recording, &expand_nothing, &read_whole_file_recording, &refuse_writing, &record});
  loader.SetImageLoader(&keep_image_bytes, &record);
  tg::Model model;
  std::string err, warn;
  bool ok = file_suffix(path) == "glb" ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                                       : loader.LoadASCIIFromFile(&model, &err, &warn, path);
  if (!ok && !record.unreadable_file.empty() && record.unreadable_file != path)
    throw file_error(ErrorCode::io, path,
                     "the buffer file it names, '" + record.unreadable_file + "', is missing or unreadable");
  if (!ok && !record.unreadable_file.empty()) throw file_error(ErrorCode::io, path, "cannot be opened for reading");
  if (!ok && file_suffix(path) == "glb" && glb_container_version(path) == 1) throw gltf1_error(path);
  if (!ok) {
    std::string reason = first_line(err.empty() ? warn : err);
    throw file_error(ErrorCode::invalid_input, path,
                     "cannot be parsed as glTF 2.0" + (reason.empty() ? std::string() : " (" + reason + ")"));
  }
  if (model.asset.version.rfind("1.", 0) == 0) throw gltf1_error(path);
  refuse_compressed(path, model);
  return model;
}

// --- Accessors -------------------------------------------------------------------

// An accessor or sparse array without a buffer view is made of zeros; a
// header-only file could claim any count, so such arrays are capped. 2^24
// elements is far beyond a sparse accessor's base in any real asset.
constexpr uint64_t kMaxElementsWithoutView = uint64_t(1) << 24;

int component_bytes(int component_type) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;  // not a glTF component type (5124 INT and 5130 DOUBLE are not allowed in accessors)
  }
}

// One component as a number; normalized integers map to [0, 1] or [-1, 1]
// as glTF 2.0 section 3.11 defines them.
double component_value(const unsigned char* p, int component_type, bool normalized) {
  switch (component_type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t c;
      std::memcpy(&c, p, 1);
      return normalized ? std::max(c / 127.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? std::max(c / 32767.0, -1.0) : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t c;
      std::memcpy(&c, p, 2);
      return normalized ? c / 65535.0 : c;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t c;
      std::memcpy(&c, p, 4);
      return c;
    }
    default: {
      float c;
      std::memcpy(&c, p, 4);
      return c;
    }
  }
}

// `count` elements of `element_bytes` in buffer view `view_index`, from
// `byte_offset` with the view's stride (or packed): where they start and the
// stride, after checking they lie inside the view and the view inside its buffer.
struct ElementSpan {
  const unsigned char* data = nullptr;
  size_t stride = 0;
};

ElementSpan element_span(const tg::Model& model, int view_index, uint64_t byte_offset, uint64_t count,
                         uint64_t element_bytes, const std::string& what) {
  if (view_index < 0 || size_t(view_index) >= model.bufferViews.size())
    throw GltfProblem(what + " names buffer view " + std::to_string(view_index) + ", which does not exist");
  const tg::BufferView& view = model.bufferViews[size_t(view_index)];
  if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
    throw GltfProblem("buffer view " + std::to_string(view_index) + " names buffer " + std::to_string(view.buffer) +
                      ", which does not exist");
  const tg::Buffer& buffer = model.buffers[size_t(view.buffer)];
  if (uint64_t(view.byteOffset) + uint64_t(view.byteLength) > buffer.data.size())
    throw GltfProblem("buffer view " + std::to_string(view_index) + " (bytes " + std::to_string(view.byteOffset) +
                      " + " + std::to_string(view.byteLength) + ") lies outside its buffer of " +
                      std::to_string(buffer.data.size()) + " bytes");
  const uint64_t stride = view.byteStride > 0 ? uint64_t(view.byteStride) : element_bytes;
  // Every element takes at least a byte: a larger count cannot fit, and
  // bounding it first keeps the products below from overflowing.
  if (count > uint64_t(view.byteLength))
    throw GltfProblem(what + ": " + std::to_string(count) + " elements cannot fit in buffer view " +
                      std::to_string(view_index) + " (" + std::to_string(view.byteLength) + " bytes)");
  if (count > 0 && byte_offset + stride * (count - 1) + element_bytes > uint64_t(view.byteLength))
    throw GltfProblem(what + ": " + std::to_string(count) + " elements from byte " + std::to_string(byte_offset) +
                      " run past the end of buffer view " + std::to_string(view_index) + " (" +
                      std::to_string(view.byteLength) + " bytes)");
  return {buffer.data.data() + view.byteOffset + byte_offset, size_t(stride)};
}

const tg::Accessor& accessor_at(const tg::Model& model, int index, const std::string& what) {
  if (index < 0 || size_t(index) >= model.accessors.size())
    throw GltfProblem(what + " names accessor " + std::to_string(index) + ", which does not exist");
  return model.accessors[size_t(index)];
}

// The sparse substitution of glTF 2.0 section 3.6.2.3: values[indices[k]] =
// the k-th sparse value, each index inside the accessor.
template <typename T>
void apply_sparse(const tg::Model& model, const tg::Accessor& accessor, size_t components, const std::string& what,
                  std::vector<T>& values) {
  const auto& sparse = accessor.sparse;
  const uint64_t n = uint64_t(std::max(sparse.count, 0));
  const int index_bytes = component_bytes(sparse.indices.componentType);
  if (index_bytes == 0 || sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
      sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
      sparse.indices.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw GltfProblem(what + ": sparse indices of component type " + std::to_string(sparse.indices.componentType) +
                      " (unsigned integers expected)");
  const size_t value_bytes = size_t(component_bytes(accessor.componentType));
  ElementSpan indices = element_span(model, sparse.indices.bufferView, uint64_t(std::max(sparse.indices.byteOffset, 0)),
                                     n, uint64_t(index_bytes), what + " (sparse indices)");
  // Sparse values are tightly packed whatever the view's stride (3.6.2.3).
  ElementSpan substitutes =
      element_span(model, sparse.values.bufferView, uint64_t(std::max(sparse.values.byteOffset, 0)), n * components,
                   value_bytes, what + " (sparse values)");
  substitutes.stride = value_bytes;
  for (uint64_t k = 0; k < n; ++k) {
    double target = component_value(indices.data + k * indices.stride, sparse.indices.componentType, false);
    if (!(target < double(accessor.count)))
      throw GltfProblem(what + ": sparse index " + std::to_string(uint64_t(target)) + " out of range for " +
                        std::to_string(accessor.count) + " elements");
    for (size_t c = 0; c < components; ++c)
      values[size_t(target) * components + c] = T(component_value(substitutes.data + (k * components + c) * value_bytes,
                                                                  accessor.componentType, accessor.normalized));
  }
}

// Accessor `index` of type `type` (TINYGLTF_TYPE_*) as numbers of type T,
// components of one element in a row; sparse accessors substituted. `what`
// names the accessor's use in messages ("mesh 0 primitive 1 POSITION").
template <typename T>
std::vector<T> read_accessor(const tg::Model& model, int index, int type, const std::string& what) {
  const tg::Accessor& accessor = accessor_at(model, index, what);
  if (accessor.type != type)
    throw GltfProblem(what + ": accessor " + std::to_string(index) + " has type " + std::to_string(accessor.type) +
                      ", " + std::to_string(type) + " expected");
  const int bytes = component_bytes(accessor.componentType);
  if (bytes == 0)
    throw GltfProblem(what + ": accessor " + std::to_string(index) + " has component type " +
                      std::to_string(accessor.componentType) + ", not one glTF allows");
  const size_t components = size_t(tg::GetNumComponentsInType(uint32_t(type)));
  const uint64_t count = uint64_t(accessor.count);
  if (accessor.bufferView < 0 && count > kMaxElementsWithoutView)
    throw GltfProblem(what + ": accessor " + std::to_string(index) + " claims " + std::to_string(count) +
                      " elements without a buffer view");
  std::vector<T> values(size_t(count) * components, T(0));
  if (accessor.bufferView >= 0) {
    ElementSpan span =
        element_span(model, accessor.bufferView, accessor.byteOffset, count, components * size_t(bytes), what);
    for (size_t i = 0; i < count; ++i)
      for (size_t c = 0; c < components; ++c)
        values[i * components + c] = T(component_value(span.data + i * span.stride + c * size_t(bytes),
                                                       accessor.componentType, accessor.normalized));
  }
  if (accessor.sparse.isSparse) apply_sparse(model, accessor, components, what, values);
  return values;
}

// --- The scene's transforms ----------------------------------------------------------

// Column-major 4x4, as glTF stores node.matrix: m[column * 4 + row].
struct Matrix4 {
  std::array<double, 16> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  double at(int row, int column) const { return m[size_t(column * 4 + row)]; }
};

Matrix4 operator*(const Matrix4& a, const Matrix4& b) {
  Matrix4 r;
  for (int column = 0; column < 4; ++column)
    for (int row = 0; row < 4; ++row) {
      double sum = 0;
      for (int k = 0; k < 4; ++k) sum += a.at(row, k) * b.at(k, column);
      r.m[size_t(column * 4 + row)] = sum;
    }
  return r;
}

// T * R * S from a node's translation, rotation (unit quaternion x, y, z, w)
// and scale, or its matrix when it has one (glTF 2.0 section 3.5.3).
Matrix4 local_transform(const tg::Node& node) {
  Matrix4 local;
  if (node.matrix.size() == 16) {
    std::copy(node.matrix.begin(), node.matrix.end(), local.m.begin());
    return local;
  }
  const std::vector<double>& q = node.rotation.size() == 4 ? node.rotation : std::vector<double>{0, 0, 0, 1};
  const std::vector<double>& s = node.scale.size() == 3 ? node.scale : std::vector<double>{1, 1, 1};
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double rotation[3][3] = {{1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)},
                                 {2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)},
                                 {2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)}};
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column)
      local.m[size_t(column * 4 + row)] = rotation[row][column] * s[size_t(column)];
  if (node.translation.size() == 3)
    for (int row = 0; row < 3; ++row) local.m[size_t(12 + row)] = node.translation[size_t(row)];
  return local;
}

Vec3d transform_point(const Matrix4& t, const Vec3d& p) {
  return {t.at(0, 0) * p.x + t.at(0, 1) * p.y + t.at(0, 2) * p.z + t.at(0, 3),
          t.at(1, 0) * p.x + t.at(1, 1) * p.y + t.at(1, 2) * p.z + t.at(1, 3),
          t.at(2, 0) * p.x + t.at(2, 1) * p.y + t.at(2, 2) * p.z + t.at(2, 3)};
}

// The cofactor matrix of the upper 3x3: det * inverse transpose, so it maps
// normals as the inverse transpose does (up to the length, which is
// normalised away, and the sign of det, applied by the caller).
std::array<double, 9> normal_matrix(const Matrix4& t) {
  auto a = [&t](int row, int column) { return t.at(row, column); };
  std::array<double, 9> c{};  // row-major
  for (int row = 0; row < 3; ++row)
    for (int column = 0; column < 3; ++column) {
      const int r1 = (row + 1) % 3, r2 = (row + 2) % 3, c1 = (column + 1) % 3, c2 = (column + 2) % 3;
      c[size_t(row * 3 + column)] = a(r1, c1) * a(r2, c2) - a(r1, c2) * a(r2, c1);
    }
  return c;
}

double determinant3(const Matrix4& t) {
  std::array<double, 9> c = normal_matrix(t);
  return t.at(0, 0) * c[0] + t.at(0, 1) * c[1] + t.at(0, 2) * c[2];
}

// One mesh primitive placed in the scene: the node, its mesh and primitive,
// and the node's world transform.
struct PrimitiveInstance {
  int node = -1, mesh = -1, primitive = -1;
  Matrix4 world;
};

// Every primitive of the default scene (scene 0 when none is named), in
// depth-first node order, children in the order listed.
std::vector<PrimitiveInstance> scene_instances(const tg::Model& model) {
  if (model.scenes.empty()) throw GltfProblem("has no scene to bake");
  const int scene_index = model.defaultScene >= 0 ? model.defaultScene : 0;
  if (size_t(scene_index) >= model.scenes.size())
    throw GltfProblem("its default scene " + std::to_string(scene_index) + " does not exist");
  struct Pending {
    int node;
    Matrix4 parent;
  };
  std::vector<Pending> stack;
  const std::vector<int>& roots = model.scenes[size_t(scene_index)].nodes;
  for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, Matrix4()});
  std::vector<uint8_t> visited(model.nodes.size(), 0);
  std::vector<PrimitiveInstance> instances;
  while (!stack.empty()) {
    Pending next = stack.back();
    stack.pop_back();
    if (next.node < 0 || size_t(next.node) >= model.nodes.size())
      throw GltfProblem("names node " + std::to_string(next.node) + ", which does not exist");
    if (visited[size_t(next.node)]++)
      throw GltfProblem("node " + std::to_string(next.node) + " is reached twice (the node hierarchy must be a tree)");
    const tg::Node& node = model.nodes[size_t(next.node)];
    Matrix4 world = next.parent * local_transform(node);
    if (node.mesh >= 0) {
      if (size_t(node.mesh) >= model.meshes.size())
        throw GltfProblem("node " + std::to_string(next.node) + " names mesh " + std::to_string(node.mesh) +
                          ", which does not exist");
      for (size_t p = 0; p < model.meshes[size_t(node.mesh)].primitives.size(); ++p)
        instances.push_back({next.node, node.mesh, int(p), world});
    }
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.push_back({*it, world});
  }
  return instances;
}

const tg::Primitive& primitive_of(const tg::Model& model, const PrimitiveInstance& instance) {
  return model.meshes[size_t(instance.mesh)].primitives[size_t(instance.primitive)];
}

std::string primitive_name(const PrimitiveInstance& instance) {
  return "mesh " + std::to_string(instance.mesh) + " primitive " + std::to_string(instance.primitive);
}

int attribute_accessor(const tg::Primitive& primitive, const std::string& name) {
  auto it = primitive.attributes.find(name);
  return it == primitive.attributes.end() ? -1 : it->second;
}

size_t instance_vertex_count(const tg::Model& model, const PrimitiveInstance& instance) {
  int position = attribute_accessor(primitive_of(model, instance), "POSITION");
  if (position < 0) throw GltfProblem(primitive_name(instance) + " has no POSITION");
  return size_t(accessor_at(model, position, primitive_name(instance) + " POSITION").count);
}

// --- Flattening ----------------------------------------------------------------------

// The triangles of a primitive's index list by its mode (glTF 2.0 section
// 3.7.2.1): lists as they are, strips with every other triangle's first two
// corners swapped so all keep the strip's winding, fans around the first.
std::vector<std::array<uint32_t, 3>> primitive_triangles(const std::vector<uint32_t>& index, int mode,
                                                         const std::string& what) {
  std::vector<std::array<uint32_t, 3>> triangles;
  if (mode == TINYGLTF_MODE_TRIANGLES) {
    for (size_t i = 0; i + 2 < index.size(); i += 3) triangles.push_back({index[i], index[i + 1], index[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
    for (size_t i = 0; i + 2 < index.size(); ++i)
      triangles.push_back(i % 2 == 0 ? std::array<uint32_t, 3>{index[i], index[i + 1], index[i + 2]}
                                     : std::array<uint32_t, 3>{index[i + 1], index[i], index[i + 2]});
  } else if (mode == TINYGLTF_MODE_TRIANGLE_FAN) {
    for (size_t i = 1; i + 1 < index.size(); ++i) triangles.push_back({index[0], index[i], index[i + 1]});
  } else {
    static const char* const kModeNames[] = {"POINTS", "LINES", "LINE_LOOP", "LINE_STRIP"};
    std::string name = mode >= 0 && mode < 4 ? kModeNames[mode] : std::to_string(mode);
    throw GltfProblem(what + " has mode " + name + "; aobox bakes triangles (TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN)");
  }
  return triangles;
}

std::vector<uint32_t> primitive_indices(const tg::Model& model, const tg::Primitive& primitive, size_t vertices,
                                        const std::string& what) {
  std::vector<uint32_t> index;
  if (primitive.indices < 0) {
    index.resize(vertices);
    for (size_t i = 0; i < vertices; ++i) index[i] = uint32_t(i);
    return index;
  }
  const int type = accessor_at(model, primitive.indices, what + " indices").componentType;
  if (type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      type != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    throw GltfProblem(what + " indices have component type " + std::to_string(type) +
                      " (8, 16 or 32-bit unsigned expected)");
  index = read_accessor<uint32_t>(model, primitive.indices, TINYGLTF_TYPE_SCALAR, what + " indices");
  for (uint32_t i : index)
    if (i >= vertices)
      throw GltfProblem(what + " uses vertex index " + std::to_string(i) + ", out of range for " +
                        std::to_string(vertices) + " vertices");
  return index;
}

// The flattened mesh as it grows, primitive by primitive.
struct FlatScene {
  Mesh mesh;
  std::vector<Vec3f> normals;  // per vertex; zero where a primitive has no NORMAL
  size_t primitives_with_normals = 0;
  size_t primitives = 0;
  std::vector<Vec2f> uvs;  // per vertex, of the chosen set
  std::vector<uint8_t> has_uv;
  size_t primitives_with_uvs = 0;
};

void append_normals(const tg::Model& model, const tg::Primitive& primitive, const Matrix4& world, size_t vertices,
                    const std::string& what, FlatScene& flat) {
  const int accessor = attribute_accessor(primitive, "NORMAL");
  flat.normals.resize(flat.mesh.vertex_count() + vertices);  // zeros unless the file has them
  if (accessor < 0) return;
  std::vector<float> n = read_accessor<float>(model, accessor, TINYGLTF_TYPE_VEC3, what + " NORMAL");
  if (n.size() != vertices * 3) throw GltfProblem(what + ": NORMAL and POSITION counts differ");
  const std::array<double, 9> c = normal_matrix(world);
  const double sign = determinant3(world) < 0 ? -1.0 : 1.0;
  const size_t base = flat.mesh.vertex_count();
  for (size_t v = 0; v < vertices; ++v) {
    Vec3d local(n[v * 3], n[v * 3 + 1], n[v * 3 + 2]);
    Vec3d out(c[0] * local.x + c[1] * local.y + c[2] * local.z, c[3] * local.x + c[4] * local.y + c[5] * local.z,
              c[6] * local.x + c[7] * local.y + c[8] * local.z);
    flat.normals[base + v] = Vec3f(normalize_or_zero(out * sign));
  }
  ++flat.primitives_with_normals;
}

// glTF's UV origin is the image's top-left corner (v down); aobox's, as
// OBJ's, is the bottom-left (v up): v is flipped, so that a lightmap's top
// row lands where glTF reads texel row 0.
void append_uvs(const tg::Model& model, const tg::Primitive& primitive, int uv_set, size_t vertices,
                const std::string& what, FlatScene& flat) {
  const int accessor = attribute_accessor(primitive, "TEXCOORD_" + std::to_string(uv_set));
  flat.uvs.resize(flat.mesh.vertex_count() + vertices);
  flat.has_uv.resize(flat.mesh.vertex_count() + vertices, 0);
  if (accessor < 0) return;
  std::string name = what + " TEXCOORD_" + std::to_string(uv_set);
  std::vector<float> t = read_accessor<float>(model, accessor, TINYGLTF_TYPE_VEC2, name);
  if (t.size() != vertices * 2) throw GltfProblem(name + " and POSITION counts differ");
  const size_t base = flat.mesh.vertex_count();
  for (size_t v = 0; v < vertices; ++v) {
    flat.uvs[base + v] = {t[v * 2], 1.0f - t[v * 2 + 1]};
    flat.has_uv[base + v] = 1;
  }
  ++flat.primitives_with_uvs;
}

void append_primitive(const tg::Model& model, const PrimitiveInstance& instance, int uv_set, FlatScene& flat) {
  const tg::Primitive& primitive = primitive_of(model, instance);
  const std::string what = primitive_name(instance);
  const int mode = primitive.mode < 0 ? TINYGLTF_MODE_TRIANGLES : primitive.mode;  // absent: triangles (3.7.2.1)
  const int position = attribute_accessor(primitive, "POSITION");
  if (position < 0) throw GltfProblem(what + " has no POSITION");
  std::vector<float> p = read_accessor<float>(model, position, TINYGLTF_TYPE_VEC3, what + " POSITION");
  const size_t vertices = p.size() / 3;
  std::vector<std::array<uint32_t, 3>> triangles =
      primitive_triangles(primitive_indices(model, primitive, vertices, what), mode, what);
  append_normals(model, primitive, instance.world, vertices, what, flat);
  append_uvs(model, primitive, uv_set, vertices, what, flat);
  const uint32_t base = uint32_t(flat.mesh.vertex_count());
  for (size_t v = 0; v < vertices; ++v)
    flat.mesh.positions.push_back(transform_point(instance.world, Vec3d(p[v * 3], p[v * 3 + 1], p[v * 3 + 2])));
  // A mirroring transform turns the triangles inside out (glTF 2.0 section
  // 3.7.4): their winding is reversed to keep the front faces in front.
  const bool mirrored = determinant3(instance.world) < 0;
  for (const auto& t : triangles)
    flat.mesh.add_face(mirrored ? std::vector<uint32_t>{base + t[0], base + t[2], base + t[1]}
                                : std::vector<uint32_t>{base + t[0], base + t[1], base + t[2]});
  ++flat.primitives;
}

// The UV set a bake reads: `requested`, or with kUvSetPreferSecond
// TEXCOORD_1 when any primitive has it.
int choose_uv_set(const tg::Model& model, const std::vector<PrimitiveInstance>& instances, int requested) {
  bool any_second = false;
  for (const PrimitiveInstance& instance : instances)
    any_second = any_second || attribute_accessor(primitive_of(model, instance), "TEXCOORD_1") >= 0;
  if (requested == 1 && !any_second) throw GltfProblem("has no TEXCOORD_1 for --uv-set 1 (use --uv-set 0)");
  if (requested == kUvSetPreferSecond) return any_second ? 1 : 0;
  return requested;
}

// Per-vertex attributes become the Mesh's: file normals when every primitive
// has NORMAL, per-corner UVs where a primitive has the chosen set.
void finish_flat_scene(FlatScene& flat, int uv_set) {
  Mesh& mesh = flat.mesh;
  mesh.uv_set = uv_set;
  if (flat.primitives_with_normals == flat.primitives) {
    mesh.file_normals = std::move(flat.normals);
  } else if (flat.primitives_with_normals > 0) {
    mesh.read_notes.push_back("NORMAL missing on " + std::to_string(flat.primitives - flat.primitives_with_normals) +
                              " of " + std::to_string(flat.primitives) + " primitives: normals computed for all");
  }
  if (flat.primitives_with_uvs == 0) return;
  mesh.texcoords = std::move(flat.uvs);
  mesh.corner_texcoord.resize(mesh.corner_count());
  for (size_t c = 0; c < mesh.corner_count(); ++c) {
    uint32_t v = mesh.face_vertices[c];
    mesh.corner_texcoord[c] = flat.has_uv[v] ? int32_t(v) : -1;
  }
}

Mesh flatten(const tg::Model& model, const std::vector<PrimitiveInstance>& instances, int uv_set) {
  FlatScene flat;
  for (const PrimitiveInstance& instance : instances) append_primitive(model, instance, uv_set, flat);
  if (flat.mesh.face_count() == 0) throw GltfProblem("has no triangles in its default scene");
  finish_flat_scene(flat, uv_set);
  return std::move(flat.mesh);
}

// Runs `body`, turning a GltfProblem into aobox's invalid_input error.
template <typename Body>
auto naming_file(const std::string& path, Body body) -> decltype(body()) {
  try {
    return body();
  } catch (const GltfProblem& problem) {
    throw file_error(ErrorCode::invalid_input, path, problem.what());
  } catch (const std::bad_alloc&) {
    throw file_error(ErrorCode::invalid_input, path, "claims more data than can be held in memory");
  }
}

// --- Writing ---------------------------------------------------------------------

// glTF's largest accessor component is 4 bytes, and accessor offsets must be
// multiples of their component size (glTF 2.0 section 3.6.2.4): data
// appended to the buffer starts 4-aligned.
constexpr size_t kBufferAlignment = 4;

void pad_buffer(std::vector<unsigned char>& data) {
  data.resize((data.size() + kBufferAlignment - 1) / kBufferAlignment * kBufferAlignment, 0);
}

// A new buffer view over `bytes` appended to buffer 0; returns its index.
int append_view(tg::Model& model, const unsigned char* bytes, size_t size, int target) {
  std::vector<unsigned char>& data = model.buffers[0].data;
  pad_buffer(data);
  tg::BufferView view;
  view.buffer = 0;
  view.byteOffset = data.size();
  view.byteLength = size;
  view.target = target;
  data.insert(data.end(), bytes, bytes + size);
  model.bufferViews.push_back(view);
  return int(model.bufferViews.size() - 1);
}

// One buffer for all: each buffer's bytes appended to the first (4-aligned),
// the views re-pointed, the URIs dropped (the writer embeds buffer 0); data:
// URI images moved into buffer views, as tinygltf cannot re-encode them.
void merge_buffers(tg::Model& model, LoadRecord& record) {
  if (model.buffers.empty()) model.buffers.emplace_back();
  std::vector<size_t> start(model.buffers.size(), 0);
  std::vector<unsigned char>& merged = model.buffers[0].data;
  for (size_t b = 1; b < model.buffers.size(); ++b) {
    pad_buffer(merged);
    start[b] = merged.size();
    merged.insert(merged.end(), model.buffers[b].data.begin(), model.buffers[b].data.end());
  }
  model.buffers.resize(1);
  model.buffers[0].uri.clear();
  for (tg::BufferView& view : model.bufferViews) {
    view.byteOffset += start[size_t(view.buffer)];
    view.buffer = 0;
  }
  for (auto& [index, bytes] : record.data_uri_images) {
    tg::Image& image = model.images[size_t(index)];
    image.bufferView = append_view(model, bytes.data(), bytes.size(), 0);
  }
}

// A float accessor over new data in buffer 0; returns its index.
int append_float_accessor(tg::Model& model, const std::vector<float>& values, int type) {
  tg::Accessor accessor;
  accessor.bufferView = append_view(model, reinterpret_cast<const unsigned char*>(values.data()),
                                    values.size() * sizeof(float), TINYGLTF_TARGET_ARRAY_BUFFER);
  accessor.componentType = TINYGLTF_COMPONENT_TYPE_FLOAT;
  accessor.type = type;
  accessor.count = values.size() / size_t(tg::GetNumComponentsInType(uint32_t(type)));
  model.accessors.push_back(accessor);
  return int(model.accessors.size() - 1);
}

// A mesh on several of the scene's nodes is one set of attributes, but each
// placement bakes differently: every further node gets a copy of the mesh.
void separate_instanced_meshes(tg::Model& model, std::vector<PrimitiveInstance>& instances, GltfWriteNotes& notes) {
  std::map<int, int> first_node;  // mesh -> the node that keeps it
  std::map<int, int> copy_of_node;
  size_t copies = 0;
  for (PrimitiveInstance& instance : instances) {
    auto [it, first] = first_node.emplace(instance.mesh, instance.node);
    if (first || it->second == instance.node) continue;
    auto [copy, made] = copy_of_node.emplace(instance.node, int(model.meshes.size()));
    if (made) {
      model.meshes.push_back(model.meshes[size_t(instance.mesh)]);
      model.nodes[size_t(instance.node)].mesh = copy->second;
      ++copies;
    }
    instance.mesh = copy->second;
  }
  if (copies > 0)
    notes.push_back(std::to_string(copies) +
                    " meshes used by more than one node were copied, so that each node carries its own values");
}

// The model as the output's format has it, through AtomicOutputFile.
void write_model(const tg::Model& model, const std::string& output) {
  tg::TinyGLTF writer;
  writer.SetImageWriter(nullptr, nullptr);  // images are kept as they are, never re-encoded
  std::ostringstream bytes;
  const bool binary = file_suffix(output) == "glb";
  if (!writer.WriteGltfSceneToStream(&model, bytes, /*prettyPrint=*/!binary, binary))
    throw file_error(ErrorCode::internal, output, "tinygltf could not serialise the scene");
  AtomicOutputFile out(output);
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    const std::string text = bytes.str();
    f.write(text.data(), std::streamsize(text.size()));
    f.close();
    if (!f) throw file_error(ErrorCode::io, output, "write failed (disk full?)");
  }
  out.commit();
}

struct LoadedScene {
  tg::Model model;
  LoadRecord record;
  std::vector<PrimitiveInstance> instances;
};

LoadedScene load_scene(const std::string& path) {
  LoadedScene scene;
  scene.model = load_model(path, scene.record);
  scene.instances = naming_file(path, [&] { return scene_instances(scene.model); });
  return scene;
}

// Returns true when the primitive had a COLOR_0 of its own (now replaced).
bool add_vertex_values(tg::Model& model, const PrimitiveInstance& instance, const float* accessibility,
                       size_t vertices) {
  std::vector<float> grey(vertices * 3), value(accessibility, accessibility + vertices);
  for (size_t v = 0; v < vertices; ++v) {
    // glTF requires float colours in [0, 1]; the value's own attribute keeps it as baked.
    const float g = std::clamp(accessibility[v], 0.0f, 1.0f);
    grey[v * 3] = grey[v * 3 + 1] = grey[v * 3 + 2] = g;
  }
  const int colour = append_float_accessor(model, grey, TINYGLTF_TYPE_VEC3);
  const int ao = append_float_accessor(model, value, TINYGLTF_TYPE_SCALAR);
  tg::Primitive& primitive = model.meshes[size_t(instance.mesh)].primitives[size_t(instance.primitive)];
  const bool replaced = primitive.attributes.count("COLOR_0") > 0;
  primitive.attributes["COLOR_0"] = colour;
  primitive.attributes["_AO"] = ao;
  return replaced;
}

}  // namespace

bool is_gltf_path(const std::string& path) {
  const std::string suffix = file_suffix(path);
  return suffix == "gltf" || suffix == "glb";
}

Mesh read_gltf_mesh(const std::string& path, int uv_set) {
  LoadedScene scene = load_scene(path);
  return naming_file(
      path, [&] { return flatten(scene.model, scene.instances, choose_uv_set(scene.model, scene.instances, uv_set)); });
}

std::vector<float> read_gltf_vertex_attribute(const std::string& path, const std::string& attribute, Mesh& mesh) {
  LoadedScene scene = load_scene(path);
  return naming_file(path, [&] {
    mesh = flatten(scene.model, scene.instances, 0);
    std::vector<float> values;
    for (const PrimitiveInstance& instance : scene.instances) {
      const std::string what = primitive_name(instance);
      const int accessor = attribute_accessor(primitive_of(scene.model, instance), attribute);
      if (accessor < 0) throw GltfProblem(what + " has no " + attribute + " attribute; not an aobox bake?");
      std::vector<float> v = read_accessor<float>(scene.model, accessor, TINYGLTF_TYPE_SCALAR, what + " " + attribute);
      if (v.size() != instance_vertex_count(scene.model, instance))
        throw GltfProblem(what + ": " + attribute + " and POSITION counts differ");
      values.insert(values.end(), v.begin(), v.end());
    }
    return values;
  });
}

GltfWriteNotes write_gltf_vertex_bake(const std::string& input, const std::string& output,
                                      const std::vector<float>& accessibility) {
  LoadedScene scene = load_scene(input);
  tg::Model& model = scene.model;
  GltfWriteNotes notes;
  naming_file(input, [&] {
    size_t total = 0;
    for (const PrimitiveInstance& instance : scene.instances) total += instance_vertex_count(model, instance);
    if (total != accessibility.size())
      throw Error(ErrorCode::internal, "write_gltf_vertex_bake: one value per vertex of the flattened scene expected");
    merge_buffers(model, scene.record);
    separate_instanced_meshes(model, scene.instances, notes);
    size_t first = 0, replaced = 0;
    for (const PrimitiveInstance& instance : scene.instances) {
      const size_t vertices = instance_vertex_count(model, instance);
      replaced += add_vertex_values(model, instance, accessibility.data() + first, vertices);
      first += vertices;
    }
    if (replaced > 0)
      notes.push_back("the COLOR_0 of " + std::to_string(replaced) + " primitives replaced by the bake's");
  });
  write_model(model, output);
  return notes;
}

namespace {

// The materials of the primitives baked into the lightmap (those with the
// UV set); primitives without a material share a new default one.
std::set<int> lightmap_materials(tg::Model& model, const std::vector<PrimitiveInstance>& instances, int uv_set,
                                 GltfWriteNotes& notes) {
  std::set<int> materials;
  int default_material = -1;
  size_t without_uvs = 0;
  for (const PrimitiveInstance& instance : instances) {
    tg::Primitive& primitive = model.meshes[size_t(instance.mesh)].primitives[size_t(instance.primitive)];
    if (attribute_accessor(primitive, "TEXCOORD_" + std::to_string(uv_set)) < 0) {
      ++without_uvs;  // not in the lightmap: a texCoord naming a set it lacks would be invalid glTF
      continue;
    }
    if (primitive.material < 0 || size_t(primitive.material) >= model.materials.size()) {
      if (default_material < 0) {
        tg::Material material;
        material.name = "aobox_default_with_occlusion";
        model.materials.push_back(material);
        default_material = int(model.materials.size() - 1);
        notes.push_back("primitives without a material got a new default material carrying the occlusion texture");
      }
      primitive.material = default_material;
    }
    materials.insert(primitive.material);
  }
  if (without_uvs > 0)
    notes.push_back(std::to_string(without_uvs) + " primitives without TEXCOORD_" + std::to_string(uv_set) +
                    " are not in the lightmap and keep their material as it was");
  return materials;
}

// Points the baked primitives' materials at `texture` as their occlusion
// texture, read through UV set `uv_set`; the strength is kept, an earlier
// occlusion texture's extensions (a texture transform) are not.
void set_occlusion_texture(tg::Model& model, const std::vector<PrimitiveInstance>& instances, int texture, int uv_set,
                           GltfWriteNotes& notes) {
  for (int m : lightmap_materials(model, instances, uv_set, notes)) {
    tg::OcclusionTextureInfo& occlusion = model.materials[size_t(m)].occlusionTexture;
    if (occlusion.index >= 0)
      notes.push_back("material " + std::to_string(m) + " ('" + model.materials[size_t(m)].name +
                      "'): its occlusion texture (texture " + std::to_string(occlusion.index) +
                      ", maybe packed with roughness and metallic) is kept in the file unchanged; the material's "
                      "occlusionTexture now names the new aobox lightmap");
    tg::OcclusionTextureInfo baked;
    baked.index = texture;
    baked.texCoord = uv_set;
    baked.strength = occlusion.strength;
    occlusion = baked;
  }
}

}  // namespace

GltfWriteNotes write_gltf_occlusion_map(const std::string& input, const std::string& output,
                                        const std::vector<uint8_t>& png, int uv_set) {
  LoadedScene scene = load_scene(input);
  tg::Model& model = scene.model;
  GltfWriteNotes notes;
  naming_file(input, [&] {
    merge_buffers(model, scene.record);
    tg::Image image;
    image.name = "aobox_occlusion";
    image.mimeType = "image/png";
    image.bufferView = append_view(model, png.data(), png.size(), 0);
    model.images.push_back(image);
    tg::Texture texture;
    texture.source = int(model.images.size() - 1);
    model.textures.push_back(texture);
    set_occlusion_texture(model, scene.instances, int(model.textures.size() - 1), uv_set, notes);
  });
  write_model(model, output);
  return notes;
}

}  // namespace aobox
