#include "metrics/baked_values.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "mesh/obj_vertex_lines.h"
#include "metrics/ply_vertex_colours.h"
#include "output/lightmap.h"

namespace aobox {

namespace {

// The value of every `v` line of an OBJ: its fourth number (r of
// `v x y z r g b`). OpenMesh's OBJ reader hands vertex colours only for
// vertices that faces use, so the lines are read here, in file order.
// True when the comments before the first vertex say the colours are
// sRGB-encoded ("# vertex colours: ..., sRGB-encoded", mesh_writer.cpp).
bool obj_colours_srgb(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line) && line.rfind("v ", 0) != 0)
    if (line.rfind("# vertex colours:", 0) == 0) return line.find("sRGB-encoded") != std::string::npos;
  return false;
}

double srgb_decoded(double x) { return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4); }

std::vector<float> read_obj_vertex_red(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be opened for reading");
  const bool srgb = obj_colours_srgb(path);
  std::vector<float> red;
  for_each_obj_vertex_line(in, [&](size_t number, std::istringstream& fields) {
    std::string token;
    std::vector<double> numbers;
    while (numbers.size() < 6 && fields >> token) {
      char* end = nullptr;
      double value = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size()) break;
      numbers.push_back(value);
    }
    if (numbers.size() < 6)
      throw file_error(ErrorCode::invalid_input, path,
                       "line " + std::to_string(number) + ": vertex " + std::to_string(red.size()) +
                           " has no colour ('v x y z r g b' expected, r = accessibility); not a bake?");
    red.push_back(float(srgb ? srgb_decoded(numbers[3]) : numbers[3]));
    return true;
  });
  return red;
}

}  // namespace

BakedMesh read_baked_accessibility(const std::string& path) {
  std::string suffix = file_suffix(path);
  BakedMesh baked;
  if (is_gltf_path(path)) {
    baked.accessibility = read_gltf_vertex_attribute(path, "_AO", baked.mesh);
    baked.value_source = "_AO";
    return baked;
  }
  if (suffix != "ply" && suffix != "obj")
    throw file_error(ErrorCode::usage, path,
                     "not a baked mesh (aobox reads values back from .ply, .obj, .gltf and .glb)");
  if (suffix == "ply") {
    baked.mesh = read_mesh_with_vertex_property(path, "ao", baked.accessibility);
    baked.value_source = "ao";
    if (baked.accessibility.empty()) {
      PlyVertexColours colours = read_ply_vertex_colours(path);
      if (colours.red.empty())
        throw file_error(ErrorCode::invalid_input, path,
                         "has neither a per-vertex 'ao' property nor vertex colours; not a bake?");
      value_from_channels(colours.red, colours.green, colours.blue, baked.accessibility, baked.value_source);
      baked.value_source += " (" + colours.red_type + " red)";
      if (!colours.alpha.empty()) {
        baked.covered.resize(colours.alpha.size());
        for (size_t v = 0; v < colours.alpha.size(); ++v) baked.covered[v] = colours.alpha[v] > 0.5f;
      }
    }
  } else {
    baked.mesh = read_mesh(path);
    baked.accessibility = read_obj_vertex_red(path);
    baked.value_source = "r";
  }
  if (baked.accessibility.size() != baked.mesh.vertex_count() ||
      (!baked.covered.empty() && baked.covered.size() != baked.mesh.vertex_count()))
    throw file_error(ErrorCode::invalid_input, path,
                     std::to_string(baked.accessibility.size()) + " values for " +
                         std::to_string(baked.mesh.vertex_count()) + " vertices");
  for (size_t v = 0; v < baked.accessibility.size(); ++v)
    if (!std::isfinite(baked.accessibility[v]))
      throw file_error(ErrorCode::invalid_input, path,
                       "vertex " + std::to_string(v) + " has a non-finite value (NaN or Inf)");
  return baked;
}

void require_same_vertex_count(const std::string& path_a, const Mesh& a, const std::string& path_b, const Mesh& b) {
  if (a.vertex_count() == b.vertex_count()) return;
  throw Error(ErrorCode::invalid_input, path_a + " has " + std::to_string(a.vertex_count()) + " vertices but " +
                                            path_b + " has " + std::to_string(b.vertex_count()) +
                                            ": not bakes of the same mesh");
}

double max_vertex_distance(const Mesh& a, const Mesh& b) {
  double worst = 0;
  size_t n = std::min(a.vertex_count(), b.vertex_count());
  for (size_t v = 0; v < n; ++v) worst = std::fmax(worst, length(a.positions[v] - b.positions[v]));
  return worst;
}

}  // namespace aobox
