// A PLY vertex element walked record by record for its colour properties.
// Not through OpenMesh: the mesh adapter (src/mesh/mesh_io_openmesh.cpp)
// gives aobox positions, normals and faces and drops colours, and keeping
// this reader apart keeps the adapter as it is. The mesh itself is still
// read, and checked, by read_mesh.
#include "metrics/ply_vertex_colours.h"

#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <sstream>

#include "core/error.h"

namespace aobox {

namespace {

struct Property {
  std::string name, type;  // scalar type; for a list, the item type
  bool list = false;
  std::string count_type;  // list length type
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

size_t type_bytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// [0, 1] from a colour sample: unsigned integers over their full range
// (divided, so k/255 is the float nearest k/255, as a float `ao` of it is).
double colour_value(double sample, const std::string& t) {
  if (t == "uchar" || t == "uint8") return sample / 255.0;
  if (t == "ushort" || t == "uint16") return sample / 65535.0;
  if (t == "uint" || t == "uint32") return sample / 4294967295.0;
  return sample;
}

double decode_binary(const unsigned char* p, const std::string& t, bool big_endian) {
  unsigned char b[8];
  size_t n = type_bytes(t);
  for (size_t i = 0; i < n; ++i) b[i] = big_endian ? p[n - 1 - i] : p[i];
  auto as = [&](auto v) {
    std::memcpy(&v, b, sizeof v);
    return double(v);
  };
  if (t == "char" || t == "int8") return as(int8_t());
  if (t == "uchar" || t == "uint8") return as(uint8_t());
  if (t == "short" || t == "int16") return as(int16_t());
  if (t == "ushort" || t == "uint16") return as(uint16_t());
  if (t == "int" || t == "int32") return as(int32_t());
  if (t == "uint" || t == "uint32") return as(uint32_t());
  if (t == "float" || t == "float32") return as(float());
  return as(double());
}

}  // namespace

PlyVertexColours read_ply_vertex_colours(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be opened for reading");
  auto bad = [&](const std::string& why) { return file_error(ErrorCode::invalid_input, path, why); };
  std::string line, format;
  std::vector<Element> elements;
  if (!std::getline(in, line) || line.rfind("ply", 0) != 0) throw bad("not a PLY file");
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream words(line);
    std::string keyword;
    words >> keyword;
    if (keyword == "end_header") break;
    if (keyword == "format") {
      words >> format;
    } else if (keyword == "element") {
      Element e;
      words >> e.name >> e.count;
      elements.push_back(e);
    } else if (keyword == "property") {
      if (elements.empty()) throw bad("a property before any element");
      Property p;
      std::string type;
      words >> type;
      if (type == "list") {
        p.list = true;
        words >> p.count_type >> p.type >> p.name;
      } else {
        p.type = type;
        words >> p.name;
      }
      if (type_bytes(p.type) == 0 || (p.list && type_bytes(p.count_type) == 0))
        throw bad("property '" + p.name + "' has a type that is not a PLY type");
      elements.back().properties.push_back(p);
    }
  }
  if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
    throw bad("unknown PLY format '" + format + "'");
  const bool ascii = format == "ascii", big = format == "binary_big_endian";

  PlyVertexColours out;
  for (const Element& e : elements) {
    if (e.name != "vertex") {
      // Elements before the vertices are skipped record by record.
      for (uint64_t r = 0; r < e.count; ++r) {
        if (ascii) {
          if (!std::getline(in, line)) throw bad("ends inside element '" + e.name + "'");
          continue;
        }
        for (const Property& p : e.properties) {
          unsigned char buf[8];
          if (!p.list) {
            in.read(reinterpret_cast<char*>(buf), std::streamsize(type_bytes(p.type)));
            continue;
          }
          in.read(reinterpret_cast<char*>(buf), std::streamsize(type_bytes(p.count_type)));
          double count = decode_binary(buf, p.count_type, big);
          in.ignore(std::streamsize(count * double(type_bytes(p.type))));
        }
        if (!in) throw bad("ends inside element '" + e.name + "'");
      }
      continue;
    }
    // Which property fills which colour.
    const char* kNames[3][4] = {{"red", "green", "blue", "alpha"},
                                {"r", "g", "b", "a"},
                                {"diffuse_red", "diffuse_green", "diffuse_blue", "diffuse_alpha"}};
    std::vector<int> slots(e.properties.size(), -1);
    for (const auto& names : kNames) {
      bool found = false;
      for (size_t i = 0; i < e.properties.size(); ++i)
        for (int k = 0; k < 4; ++k)
          if (e.properties[i].name == names[k]) {
            if (e.properties[i].list) throw bad("vertex property '" + e.properties[i].name + "' is a list");
            slots[i] = k;
            found |= k == 0;
          }
      if (found) break;
      std::fill(slots.begin(), slots.end(), -1);
    }
    std::vector<float>* target[4] = {&out.red, &out.green, &out.blue, &out.alpha};
    for (size_t i = 0; i < slots.size(); ++i)
      if (slots[i] >= 0) {
        target[slots[i]]->resize(e.count);
        if (slots[i] == 0) out.red_type = e.properties[i].type;
      }
    if (out.red_type.empty()) return out;
    for (uint64_t r = 0; r < e.count; ++r) {
      if (ascii) {
        if (!std::getline(in, line)) throw bad("ends inside the vertex element (vertex " + std::to_string(r) + ")");
        std::istringstream fields(line);
        for (size_t i = 0; i < e.properties.size(); ++i) {
          const Property& p = e.properties[i];
          double v = 0;
          if (p.list) {
            double count = 0;
            fields >> count;
            for (double c = 0; c < count; ++c) fields >> v;
          } else {
            fields >> v;
          }
          if (!fields) throw bad("vertex " + std::to_string(r) + ": too few or unreadable numbers");
          if (slots[i] >= 0) (*target[slots[i]])[r] = float(colour_value(v, p.type));
        }
        continue;
      }
      for (size_t i = 0; i < e.properties.size(); ++i) {
        const Property& p = e.properties[i];
        unsigned char buf[8];
        if (p.list) {
          in.read(reinterpret_cast<char*>(buf), std::streamsize(type_bytes(p.count_type)));
          double count = decode_binary(buf, p.count_type, big);
          in.ignore(std::streamsize(count * double(type_bytes(p.type))));
          continue;
        }
        in.read(reinterpret_cast<char*>(buf), std::streamsize(type_bytes(p.type)));
        if (slots[i] >= 0) (*target[slots[i]])[r] = float(colour_value(decode_binary(buf, p.type, big), p.type));
      }
      if (!in) throw bad("ends inside the vertex element (vertex " + std::to_string(r) + ")");
    }
    return out;
  }
  return out;
}

}  // namespace aobox
