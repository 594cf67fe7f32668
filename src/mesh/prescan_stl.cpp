// STL pre-scan and reader (prescan.h): binary or ascii by content, every
// coordinate checked, every facet kept.
//
// OpenMesh tells binary from ascii by the file size, so a truncated binary
// STL was read as ascii and reported "has no vertices", and a NaN vertex
// silently dropped its triangle ("has no faces"). Its ascii reader stops
// quietly where a file is cut (a facet missing its last corner was baked as
// if the file were whole), and it reads neither blank lines before `solid`
// nor upper-case keywords (`SOLID`, `FACET`), which Assimp and Blender read.
// Blender also reads a binary STL whose count field is 0 over whole facets.
// And OpenMesh drops a facet with two equal corners without a word (56 of
// the 1368 of assimp-testmodels' Spider_binary.stl), though aobox keeps the
// input's faces. So aobox reads STL itself: the facets are collected here
// and stl_mesh() merges their corners as OpenMesh did.
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <unordered_map>

#include "mesh/prescan.h"

namespace aobox {

namespace {

struct CornerHash {
  size_t operator()(const std::array<uint32_t, 3>& k) const {
    uint64_t h = (uint64_t(k[0]) * 0x9E3779B97F4A7C15ull) ^ (uint64_t(k[1]) * 0xC2B2AE3D27D4EB4Full) ^ k[2];
    return size_t(h ^ (h >> 29));
  }
};

constexpr uint64_t kBinaryHeaderBytes = 84;  // 80 bytes of text, a uint32 triangle count
constexpr uint64_t kBinaryFacetBytes = 50;   // normal, 3 corners (12 floats), a uint16 attribute

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// The first non-blank bytes start "solid", in any case.
bool starts_with_solid(std::istream& in) {
  in.clear();
  in.seekg(0);
  char c = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c))) {
  }
  char word[5] = {c, 0, 0, 0, 0};
  in.read(word + 1, 4);
  return in.gcount() == 4 && lower(std::string(word, 5)) == "solid";
}

void scan_binary(std::istream& in, uint64_t triangles, StlScan& scan) {
  in.clear();
  in.seekg(std::streamoff(kBinaryHeaderBytes));
  char record[kBinaryFacetBytes];
  for (uint64_t t = 0; t < triangles && in.read(record, sizeof record); ++t) {
    float xyz[9];
    std::memcpy(xyz, record + 12, sizeof xyz);  // after the facet normal
    for (float c : xyz)
      if (!std::isfinite(c))
        throw InputProblem("triangle " + std::to_string(t) + " has a non-finite vertex coordinate (NaN or Inf)");
    scan.corners.insert(scan.corners.end(), xyz, xyz + 9);
  }
  scan.binary = true;
  scan.triangles = triangles;
}

// The ascii grammar: solid, then facets of (facet normal, outer loop, three
// vertices, endloop, endfacet), then endsolid; more solids may follow.
// Keywords in any case, blank lines anywhere.
void scan_ascii(std::istream& in, StlScan& scan) {
  in.clear();
  in.seekg(0);
  enum class Want { solid, facet, loop, vertex, endloop, endfacet } want = Want::solid;
  int corners = 0;
  std::string line;
  size_t number = 0;
  auto fail = [&](const std::string& problem) {
    throw InputProblem("line " + std::to_string(number) + ": " + problem);
  };
  while (std::getline(in, line)) {
    ++number;
    std::istringstream fields(line);
    std::string word;
    if (!(fields >> word)) continue;
    std::string keyword = lower(word);
    std::string rest;
    std::getline(fields, rest);
    if (want == Want::solid && keyword == "solid") {
      want = Want::facet;
    } else if (want == Want::facet && keyword == "endsolid") {
      want = Want::solid;
    } else if (want == Want::facet && keyword == "facet") {
      want = Want::loop;
    } else if (want == Want::loop && keyword == "outer") {
      want = Want::vertex;
      corners = 0;
    } else if (want == Want::vertex && keyword == "vertex") {
      std::istringstream xyz(rest);
      std::string token;
      for (int k = 0; k < 3; ++k) {
        if (!(xyz >> token) || !is_finite_number(token))
          fail("vertex coordinate '" + token + "' is not a finite number");
        scan.corners.push_back(std::strtof(token.c_str(), nullptr));  // float, as in binary STL and OpenMesh
      }
      if (++corners == 3) want = Want::endloop;
    } else if (want == Want::endloop && keyword == "endloop") {
      want = Want::endfacet;
    } else if (want == Want::endfacet && keyword == "endfacet") {
      ++scan.triangles;
      want = Want::facet;
    } else if (want == Want::solid) {
      fail("'" + word + "' after endsolid; another solid or the end of the file expected");
    } else {
      fail("'" + word + "' where an ascii STL facet " +
           (want == Want::vertex ? std::string("has 3 vertices") : "continues") + " (corrupt)");
    }
  }
  if (want != Want::solid)
    throw InputProblem("ends " + std::string(want == Want::facet ? "without endsolid" : "inside a facet") + " after " +
                       std::to_string(scan.triangles) + " whole facets (truncated)");
}

}  // namespace

StlScan prescan_stl(std::istream& in, uint64_t file_bytes) {
  StlScan scan;
  char head[kBinaryHeaderBytes] = {};
  in.read(head, sizeof head);
  const bool whole_head = uint64_t(in.gcount()) == kBinaryHeaderBytes;
  uint32_t count = 0;
  if (whole_head) std::memcpy(&count, head + 80, 4);
  const uint64_t binary_bytes = kBinaryHeaderBytes + kBinaryFacetBytes * uint64_t(count);
  // The size decides first, as in OpenMesh: binary files often start with
  // "solid" in their free-text header.
  if (whole_head && file_bytes == binary_bytes) {
    scan_binary(in, count, scan);
    return scan;
  }
  if (starts_with_solid(in)) {
    scan_ascii(in, scan);
    return scan;
  }
  const uint64_t body = file_bytes - std::min(file_bytes, kBinaryHeaderBytes);
  if (whole_head && count == 0 && body > 0 && body % kBinaryFacetBytes == 0) {
    scan_binary(in, body / kBinaryFacetBytes, scan);  // Blender's reading: the facets the size holds
    return scan;
  }
  if ((head[0] == '\xff' && head[1] == '\xfe') || (head[0] == '\xfe' && head[1] == '\xff'))
    throw InputProblem("is UTF-16 text, not an STL (save it as ascii STL)");
  if (whole_head && looks_like_utf16_without_bom(std::string(head, sizeof head)))
    throw InputProblem("looks like UTF-16 text without a byte-order mark, not an STL (save it as ascii STL)");
  if (!whole_head)
    throw InputProblem("is neither an ascii STL nor long enough for a binary STL (" + std::to_string(file_bytes) +
                       " bytes)");
  throw InputProblem("binary STL header claims " + std::to_string(count) + " triangles (" +
                     std::to_string(binary_bytes) + " bytes), the file has " + std::to_string(file_bytes) +
                     " (truncated or corrupt)");
}

Mesh stl_mesh(const StlScan& scan) {
  Mesh mesh;
  // Corners at one position become one vertex, numbered in order of first
  // use, as OpenMesh's STL reader numbered them (its comparison, within
  // FLT_MIN, tells apart from exact only -0 and 0 and denormals: -0 is 0 here).
  std::unordered_map<std::array<uint32_t, 3>, uint32_t, CornerHash> index;
  std::vector<uint32_t> face(3);
  for (size_t t = 0; t < scan.corners.size() / 9; ++t) {
    for (size_t k = 0; k < 3; ++k) {
      const float* p = &scan.corners[9 * t + 3 * k];
      std::array<uint32_t, 3> key;
      for (size_t d = 0; d < 3; ++d) {
        float c = p[d] == 0.0f ? 0.0f : p[d];
        std::memcpy(&key[d], &c, 4);
      }
      auto [it, inserted] = index.emplace(key, uint32_t(mesh.vertex_count()));
      if (inserted) mesh.positions.push_back({double(p[0]), double(p[1]), double(p[2])});
      face[k] = it->second;
    }
    mesh.add_face(face);  // two equal corners: kept, and counted as degenerate by check_mesh
  }
  return mesh;
}

}  // namespace aobox
