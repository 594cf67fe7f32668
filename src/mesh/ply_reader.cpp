// aobox's own PLY reader, for the dialects OpenMesh cannot read (prescan.h):
// integer coordinates, list types other than uchar/int and int/uint, faces
// before vertices, triangle strips, header lines without a keyword, NaN
// beside the coordinates. It runs after prescan_ply, so every entry is
// known to fit in the file and every ascii word to be a number.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "mesh/byte_reader.h"
#include "mesh/prescan.h"

namespace aobox {

namespace {

// Reads the values of a PLY body, ascii words or binary scalars, as double
// (exact for every PLY type up to 32-bit integers).
class PlyValues {
 public:
  PlyValues(std::istream& in, PlyFormat format) : in_(in), bytes_(in), format_(format) {}

  double next(PlyType type) {
    if (format_ == PlyFormat::ascii) {
      in_ >> word_;  // the pre-scan checked every word
      return std::strtod(word_.c_str(), nullptr);
    }
    unsigned char raw[8] = {};
    const int n = ply_type_bytes(type);
    bytes_.read(reinterpret_cast<char*>(raw), uint64_t(n));  // the pre-scan checked the length
    if (format_ == PlyFormat::binary_big_endian) std::reverse(raw, raw + n);
    switch (type) {
      case PlyType::int8:
        return double(int8_t(raw[0]));
      case PlyType::uint8:
        return double(raw[0]);
      case PlyType::int16:
        return double(load<int16_t>(raw));
      case PlyType::uint16:
        return double(load<uint16_t>(raw));
      case PlyType::int32:
        return double(load<int32_t>(raw));
      case PlyType::uint32:
        return double(load<uint32_t>(raw));
      case PlyType::float32:
        return double(load<float>(raw));
      case PlyType::float64:
        return load<double>(raw);
      case PlyType::none:
        break;
    }
    return 0;
  }

 private:
  template <typename T>
  static T load(const unsigned char* raw) {
    T value;
    std::memcpy(&value, raw, sizeof value);
    return value;
  }
  std::istream& in_;
  ByteReader bytes_;
  PlyFormat format_;
  std::string word_;
};

// Where each vertex property goes: -1 = skipped.
struct VertexSlots {
  int position[3] = {-1, -1, -1}, normal[3] = {-1, -1, -1}, uv[2] = {-1, -1}, property = -1;
};

VertexSlots vertex_slots(const PlyElement& e, const std::string* property) {
  VertexSlots s;
  for (size_t k = 0; k < e.properties.size(); ++k) {
    const std::string& name = e.properties[k].name;
    if (e.properties[k].list) continue;
    int i = int(k);
    if (name == "x") s.position[0] = i;
    if (name == "y") s.position[1] = i;
    if (name == "z") s.position[2] = i;
    if (name == "nx") s.normal[0] = i;
    if (name == "ny") s.normal[1] = i;
    if (name == "nz") s.normal[2] = i;
    // The names OpenMesh's PLY reader takes for UVs.
    if (name == "u" || name == "s" || name == "texture_u" || name == "texture_s") s.uv[0] = i;
    if (name == "v" || name == "t" || name == "texture_v" || name == "texture_t") s.uv[1] = i;
    if (property && name == *property) s.property = i;
  }
  return s;
}

void read_vertices(PlyValues& values, const PlyElement& e, const std::string* property, Mesh& mesh,
                   std::vector<float>* property_values, bool& has_normals, bool& has_uvs) {
  const VertexSlots s = vertex_slots(e, property);
  if (s.position[0] < 0 || s.position[1] < 0 || s.position[2] < 0)
    throw InputProblem("PLY element 'vertex' has no x, y and z properties");
  if (property)
    for (const PlyProperty& p : e.properties)
      if (p.list && p.name == *property)
        throw InputProblem("vertex property '" + *property + "' is a list; one number per vertex expected");
  has_normals = s.normal[0] >= 0 && s.normal[1] >= 0 && s.normal[2] >= 0;
  has_uvs = s.uv[0] >= 0 && s.uv[1] >= 0;
  std::vector<double> row(e.properties.size());
  for (uint64_t v = 0; v < e.count; ++v) {
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (!p.list) {
        row[k] = values.next(p.type);
        continue;
      }
      auto n = uint64_t(values.next(p.count_type));
      for (uint64_t i = 0; i < n; ++i) values.next(p.type);
    }
    mesh.positions.push_back({row[size_t(s.position[0])], row[size_t(s.position[1])], row[size_t(s.position[2])]});
    if (has_normals)
      mesh.file_normals.push_back(
          {float(row[size_t(s.normal[0])]), float(row[size_t(s.normal[1])]), float(row[size_t(s.normal[2])])});
    if (has_uvs) mesh.texcoords.push_back({float(row[size_t(s.uv[0])]), float(row[size_t(s.uv[1])])});
    if (s.property >= 0 && property_values) property_values->push_back(float(row[size_t(s.property)]));
  }
}

// The faces (or strips) of element `e`: its vertex_indices (or vertex_index)
// list as polygons, or as triangle strips when `strips`.
void read_faces(PlyValues& values, const PlyElement& e, bool strips, std::vector<std::vector<int64_t>>& faces) {
  int list = -1;
  for (size_t k = 0; k < e.properties.size(); ++k)
    if (e.properties[k].list && (e.properties[k].name == "vertex_indices" || e.properties[k].name == "vertex_index"))
      list = int(k);
  std::vector<int64_t> indices;
  for (uint64_t f = 0; f < e.count; ++f) {
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const PlyProperty& p = e.properties[k];
      if (!p.list) {
        values.next(p.type);
        continue;
      }
      auto n = uint64_t(values.next(p.count_type));
      indices.clear();
      for (uint64_t i = 0; i < n; ++i) indices.push_back(int64_t(values.next(p.type)));
      if (int(k) != list) continue;
      if (!strips) {
        faces.push_back(indices);
        continue;
      }
      // A strip: triangle i is (i, i+1, i+2), every second one reversed to
      // keep the winding; -1 starts a new strip. Triangles with a repeated
      // vertex join strips and are no surface: skipped.
      size_t start = 0;
      for (size_t i = 0; i <= indices.size(); ++i) {
        if (i < indices.size() && indices[i] >= 0) continue;
        for (size_t t = start; t + 2 < i; ++t) {
          int64_t a = indices[t], b = indices[t + 1], c = indices[t + 2];
          if (a == b || b == c || a == c) continue;
          if ((t - start) % 2) std::swap(a, b);
          faces.push_back({a, b, c});
        }
        start = i + 1;
      }
    }
  }
}

void skip_element(PlyValues& values, const PlyElement& e) {
  for (uint64_t f = 0; f < e.count; ++f)
    for (const PlyProperty& p : e.properties) {
      if (!p.list) {
        values.next(p.type);
        continue;
      }
      auto n = uint64_t(values.next(p.count_type));
      for (uint64_t i = 0; i < n; ++i) values.next(p.type);
    }
}

// Faces are checked after all elements: a file may list them before the vertices.
void add_faces(const std::vector<std::vector<int64_t>>& faces, Mesh& mesh) {
  std::vector<uint32_t> corners;
  for (size_t f = 0; f < faces.size(); ++f) {
    if (faces[f].size() < 3)
      throw InputProblem("face " + std::to_string(f) + " has " + std::to_string(faces[f].size()) +
                         " vertices (at least 3 needed)");
    corners.clear();
    for (int64_t index : faces[f]) {
      if (index < 0 || uint64_t(index) >= mesh.vertex_count())
        throw InputProblem("face " + std::to_string(f) + " uses vertex index " + std::to_string(index) +
                           ", out of range for " + std::to_string(mesh.vertex_count()) + " vertices");
      corners.push_back(uint32_t(index));
    }
    mesh.add_face(corners);
  }
}

}  // namespace

Mesh read_ply_with_own_reader(std::istream& in, const PlyLayout& layout, const std::string* property,
                              std::vector<float>* values) {
  in.clear();
  in.seekg(std::streamoff(layout.body_offset));
  if (values) values->clear();
  PlyValues reader(in, layout.format);
  Mesh mesh;
  bool has_normals = false, has_uvs = false, vertices_read = false;
  std::vector<std::vector<int64_t>> faces;
  for (const PlyElement& e : layout.elements) {
    if (e.name == "vertex" && !vertices_read) {
      read_vertices(reader, e, property, mesh, values, has_normals, has_uvs);
      vertices_read = true;
    } else if (e.name == "face" || e.name == "tristrips") {
      read_faces(reader, e, e.name == "tristrips", faces);
    } else {
      skip_element(reader, e);
    }
  }
  add_faces(faces, mesh);
  if (!has_normals) mesh.file_normals.clear();
  if (has_uvs) {
    // Per-vertex UVs become per-corner UVs, the one form aobox keeps.
    mesh.corner_texcoord.assign(mesh.face_vertices.begin(), mesh.face_vertices.end());
  } else {
    mesh.texcoords.clear();
  }
  return mesh;
}

}  // namespace aobox
