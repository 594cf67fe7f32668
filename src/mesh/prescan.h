// Library-free pre-scans of the four mesh formats, run before OpenMesh reads
// a file (mesh_io_openmesh.cpp).
//
// OpenMesh's readers trust what a file says: counts, list lengths, the words
// of a header. On a corrupt file they loop, grow memory without bound, crash
// or read the wrong thing without a word (each case is in fuzz/corpus and
// tests/test_bad_input.cpp). A pre-scan walks the file's structure first and
// either names the first problem, or says how the file must be handed to
// OpenMesh: as it is, normalised in memory (a dialect OpenMesh misreads), or
// to aobox's own small reader (PLY dialects OpenMesh cannot read, and STL:
// OpenMesh drops facets with two equal corners). The input file is never
// modified.
//
// Every function here reads only its stream and throws InputProblem, whose
// message is the problem without the file name; fuzz/fuzz_prescan.cpp feeds
// each one arbitrary bytes.
#pragma once

#include <cstdint>
#include <istream>
#include <stdexcept>
#include <string>
#include <vector>

#include "mesh/mesh.h"

namespace aobox {

// The input is unusable; what() is the problem ("line 5: ..."), which the
// adapter prefixes with the file's path.
class InputProblem : public std::runtime_error {
 public:
  explicit InputProblem(const std::string& problem) : std::runtime_error(problem) {}
};

// --- Tokens (prescan_common.cpp) -----------------------------------------------

// True when strtod reads all of `token` and the value is finite.
bool is_finite_number(const std::string& token);

// True when `t` is one whole decimal number as std::istream reads it,
// finite, and for an integer within 32 bits: [+-]digits, or with a fraction
// and an exponent when not `integer`. Words a stream would split ("0+0" is
// 0 and +0, "0x10" is 0 and x10) or fail on (inf, nan, 1e999) are not.
bool is_stream_number(const std::string& t, bool integer);

// --- OFF (prescan_off.cpp) -----------------------------------------------------

// The OFF text OpenMesh should read: the keyword line (OFF added when the
// file has none), the counts, one line per vertex and one per face, with
// comments and face colours (RGB(A) or a colour-map index after a face's
// indices) removed. `vertex_colours` in COFF/CNOFF keep their place on the
// vertex lines, where OpenMesh reads them. Throws InputProblem.
struct OffScan {
  std::string normalised;
  uint64_t vertices = 0, faces = 0;
  bool keyword_added = false;  // the file had no OFF keyword
  uint64_t face_colours = 0;   // faces whose colour was dropped
  uint64_t extra_lines = 0;    // lines after the header's faces (ignored; a warning)
};
OffScan prescan_off(std::istream& in);

// --- PLY (prescan_ply.cpp, ply_reader.cpp) -------------------------------------

enum class PlyType : uint8_t { none, int8, uint8, int16, uint16, int32, uint32, float32, float64 };
PlyType ply_type(const std::string& name);  // none for a name PLY does not define
int ply_type_bytes(PlyType type);
bool ply_type_integer(PlyType type);

struct PlyProperty {
  std::string name;
  bool list = false;
  PlyType count_type = PlyType::none;  // lists only
  PlyType type = PlyType::none;        // the scalar, or the list's items
};
struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};
enum class PlyFormat { ascii, binary_little_endian, binary_big_endian };

// The header and what the body holds, checked against the file's size: every
// entry and list fits in the file, every ascii word is a number of its
// property's kind. `openmesh_reads` is false for the dialects OpenMesh cannot
// read (integer coordinates, list types other than uchar/int and int/uint, faces before
// vertices, triangle strips, bare header lines, non-finite values beside the
// coordinates in ascii); read_ply_with_own_reader reads them.
struct PlyLayout {
  PlyFormat format = PlyFormat::ascii;
  std::vector<PlyElement> elements;
  uint64_t body_offset = 0;        // bytes of the header, end_header's line included
  uint64_t bare_header_lines = 0;  // header lines without a keyword, read as comments
  bool trailing_data = false;      // data after the header's elements (ignored; a warning)
  bool openmesh_reads = true;
  std::string dialect;  // why not, in words ("integer coordinates", ...)
};
PlyLayout prescan_ply(std::istream& in, uint64_t file_bytes);

// Reads the PLY `in` laid out as `layout` (from prescan_ply of the same
// bytes) into a Mesh: positions, normals (nx ny nz), UVs (u v, s t or
// texture_u texture_v), faces (vertex_indices or vertex_index) and triangle
// strips (tristrips, -1 restarts a strip). When `property` is set, also that
// per-vertex scalar property into `values` (empty when there is none).
// Throws InputProblem on an index out of range or a face of fewer than 3.
Mesh read_ply_with_own_reader(std::istream& in, const PlyLayout& layout, const std::string* property = nullptr,
                              std::vector<float>* values = nullptr);

// --- STL (prescan_stl.cpp) -----------------------------------------------------

// Binary or ascii by content, not by size: an ascii STL starts with "solid"
// (after any blank lines, keywords in any case); a binary one is 84 bytes of
// header and count plus 50 per triangle (a count of 0 over whole facets: the
// facets the size holds, as Blender reads it). An ascii STL must end with
// endsolid after whole facets (else "truncated"). `corners` holds every
// facet's three corners (9 floats a facet), for stl_mesh.
struct StlScan {
  bool binary = false;
  uint64_t triangles = 0;
  std::vector<float> corners;
};
StlScan prescan_stl(std::istream& in, uint64_t file_bytes);

// The mesh of the scan's facets: every facet kept, corners at one position
// one vertex (in order of first use, as OpenMesh numbered them).
Mesh stl_mesh(const StlScan& scan);

// What the first bytes of a file that was meant to be text look like
// (prescan_common.cpp): ASCII saved as UTF-16 without a byte-order mark (every
// other byte zero), or binary data (control bytes that text does not have).
bool looks_like_utf16_without_bom(const std::string& head);
bool looks_like_binary(const std::string& head);

// --- OBJ (prescan_obj.cpp) -----------------------------------------------------

// A file that starts with a UTF-8 byte-order mark (OpenMesh then loses the
// first line), is UTF-16 with one, or ends its lines with CR alone (classic
// Mac OS; OpenMesh reads it as one line): its text as UTF-8 without the mark,
// lines ending in LF, to be read from memory. Empty when the file is plain.
// Throws InputProblem on UTF-16 that is not text (an odd length, a broken
// surrogate pair).
std::string obj_text_normalised(std::istream& in);

// Why an OBJ that gave no mesh is not OBJ text ("looks like UTF-16 text
// without a byte-order mark", "looks like binary data"), from its first
// bytes; "" when it looks like text.
std::string obj_not_text_problem(std::istream& in);

// The first face line with a corner without a vertex index, or with fewer
// than 3 corners, as a problem message; "" when there is none. OpenMesh
// drops the second silently and aborts on the first.
std::string find_bad_obj_face_line(std::istream& in);

// The first `v` line whose coordinates do not parse or are not finite; "".
std::string find_bad_obj_vertex_line(std::istream& in);

}  // namespace aobox
