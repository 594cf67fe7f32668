// STL pre-scan (prescan.h): binary or ascii by content, every coordinate
// checked, the dialects other tools read normalised for OpenMesh.
//
// OpenMesh tells binary from ascii by the file size, so a truncated binary
// STL was read as ascii and reported "has no vertices", and a NaN vertex
// silently dropped its triangle ("has no faces"). Its ascii reader stops
// quietly where a file is cut (a facet missing its last corner was baked as
// if the file were whole), and it reads neither blank lines before `solid`
// nor upper-case keywords (`SOLID`, `FACET`), which Assimp and Blender read.
// Blender also reads a binary STL whose count field is 0 over whole facets.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <sstream>

#include "mesh/prescan.h"

namespace aobox {

namespace {

constexpr uint64_t kBinaryHeaderBytes = 84;  // 80 bytes of text, a uint32 triangle count
constexpr uint64_t kBinaryFacetBytes = 50;   // normal, 3 corners (12 floats), a uint16 attribute

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

// The first non-blank bytes start "solid", in any case.
bool starts_with_solid(std::istream& in, bool& leading_blanks) {
  in.clear();
  in.seekg(0);
  char c = 0;
  uint64_t skipped = 0;
  while (in.get(c) && std::isspace(static_cast<unsigned char>(c))) ++skipped;
  char word[5] = {c, 0, 0, 0, 0};
  in.read(word + 1, 4);
  leading_blanks = skipped > 0;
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
  }
  scan.binary = true;
  scan.triangles = triangles;
}

// The ascii grammar: solid, then facets of (facet normal, outer loop, three
// vertices, endloop, endfacet), then endsolid; more solids may follow.
// `plain` turns false when a keyword is not lower case; then the file is
// written out again in the form OpenMesh reads.
void scan_ascii(std::istream& in, bool leading_blanks, StlScan& scan) {
  in.clear();
  in.seekg(0);
  enum class Want { solid, facet, loop, vertex, endloop, endfacet } want = Want::solid;
  bool plain = !leading_blanks;
  int corners = 0;
  std::ostringstream text;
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
    if (keyword != word) plain = false;
    std::string rest;
    std::getline(fields, rest);
    if (want == Want::solid && keyword == "solid") {
      text << "solid" << rest << '\n';
      want = Want::facet;
    } else if (want == Want::facet && keyword == "endsolid") {
      text << "endsolid" << rest << '\n';
      want = Want::solid;
    } else if (want == Want::facet && keyword == "facet") {
      text << "facet" << lower(rest) << '\n';
      want = Want::loop;
    } else if (want == Want::loop && keyword == "outer") {
      text << "outer loop\n";
      want = Want::vertex;
      corners = 0;
    } else if (want == Want::vertex && keyword == "vertex") {
      std::istringstream xyz(rest);
      std::string token;
      for (int k = 0; k < 3; ++k)
        if (!(xyz >> token) || !is_finite_number(token))
          fail("vertex coordinate '" + token + "' is not a finite number");
      text << "vertex" << rest << '\n';
      if (++corners == 3) want = Want::endloop;
    } else if (want == Want::endloop && keyword == "endloop") {
      text << "endloop\n";
      want = Want::endfacet;
    } else if (want == Want::endfacet && keyword == "endfacet") {
      text << "endfacet\n";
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
  if (!plain) scan.normalised = text.str();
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
  bool leading_blanks = false;
  if (starts_with_solid(in, leading_blanks)) {
    scan_ascii(in, leading_blanks, scan);
    return scan;
  }
  const uint64_t body = file_bytes - std::min(file_bytes, kBinaryHeaderBytes);
  if (whole_head && count == 0 && body > 0 && body % kBinaryFacetBytes == 0) {
    // Blender's reading: the facets the size holds. Handed to OpenMesh with
    // that count written in.
    scan_binary(in, body / kBinaryFacetBytes, scan);
    in.clear();
    in.seekg(0);
    scan.normalised.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    uint32_t triangles = uint32_t(scan.triangles);
    std::memcpy(&scan.normalised[80], &triangles, 4);
    return scan;
  }
  if ((head[0] == '\xff' && head[1] == '\xfe') || (head[0] == '\xfe' && head[1] == '\xff'))
    throw InputProblem("is UTF-16 text, not an STL (save it as ascii STL)");
  if (!whole_head)
    throw InputProblem("is neither an ascii STL nor long enough for a binary STL (" + std::to_string(file_bytes) +
                       " bytes)");
  throw InputProblem("binary STL header claims " + std::to_string(count) + " triangles (" +
                     std::to_string(binary_bytes) + " bytes), the file has " + std::to_string(file_bytes) +
                     " (truncated or corrupt)");
}

}  // namespace aobox
