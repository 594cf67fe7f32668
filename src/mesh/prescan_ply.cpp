// PLY pre-scan: the header and every entry of the body checked against the
// file, and the dialects OpenMesh cannot read recognised (prescan.h).
//
// OpenMesh's PLY reader trusts the file's counts and loops, growing memory,
// wherever one is absurd: an element count that does not fit in 32 bits or
// is not a number ("element vertex 1000000000000": 4.8 GB in a minute, in
// the header parser), a header cut off before end_header ("Unsupported entry
// type" printed millions of times), a face list of -1 or 1e8 entries (4 GB,
// found by fuzz/fuzz_load_bake), a property before any element (segfault).
// So the file's structure is walked first, ascii or binary, and the first
// element entry that does not fit in the file is named.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <sstream>

#include "mesh/byte_reader.h"
#include "mesh/prescan.h"

namespace aobox {

PlyType ply_type(const std::string& t) {
  if (t == "char" || t == "int8") return PlyType::int8;
  if (t == "uchar" || t == "uint8") return PlyType::uint8;
  if (t == "short" || t == "int16") return PlyType::int16;
  if (t == "ushort" || t == "uint16") return PlyType::uint16;
  if (t == "int" || t == "int32") return PlyType::int32;
  if (t == "uint" || t == "uint32") return PlyType::uint32;
  if (t == "float" || t == "float32") return PlyType::float32;
  if (t == "double" || t == "float64") return PlyType::float64;
  return PlyType::none;
}

int ply_type_bytes(PlyType type) {
  switch (type) {
    case PlyType::int8:
    case PlyType::uint8:
      return 1;
    case PlyType::int16:
    case PlyType::uint16:
      return 2;
    case PlyType::int32:
    case PlyType::uint32:
    case PlyType::float32:
      return 4;
    case PlyType::float64:
      return 8;
    case PlyType::none:
      return 0;
  }
  return 0;
}

bool ply_type_integer(PlyType type) { return type != PlyType::float32 && type != PlyType::float64; }

namespace {

// Header lines past this many bytes, comments aside, are not a header: a
// real one is a few hundred bytes. Comments may be long: a 1.5 MB one was
// refused when they counted, though other tools (and OpenMesh) read it.
constexpr size_t kMaxHeaderBytes = size_t(1) << 20;

void header_error(size_t line_number, const std::string& problem) {
  throw InputProblem("PLY header line " + std::to_string(line_number) + ": " + problem + " (corrupt)");
}

// The words of one header line, counted: OpenMesh reads the header as a
// stream of words, so a missing or extra word shifts everything after it.
struct HeaderLine {
  std::string keyword, a, b, c, d, extra;
  int words = 0;
  explicit HeaderLine(const std::string& line) {
    std::istringstream fields(line);
    fields >> keyword >> a >> b >> c >> d >> extra;
    words = keyword.empty() ? 0 : a.empty() ? 1 : b.empty() ? 2 : c.empty() ? 3 : d.empty() ? 4 : extra.empty() ? 5 : 6;
  }
};

void parse_format_line(const HeaderLine& h, size_t line_number, PlyLayout& layout, bool& has_format) {
  if (h.a == "ascii")
    layout.format = PlyFormat::ascii;
  else if (h.a == "binary_little_endian")
    layout.format = PlyFormat::binary_little_endian;
  else if (h.a == "binary_big_endian")
    layout.format = PlyFormat::binary_big_endian;
  else
    header_error(line_number, "format '" + h.a + "' is not ascii, binary_little_endian or binary_big_endian");
  // The version too: a 90-digit one overflows OpenMesh's float and fails
  // its stream (another loop, found by fuzz/fuzz_load_bake). PLY is 1.0.
  if (h.words != 3 || !is_stream_number(h.b, false) || !(std::fabs(std::strtod(h.b.c_str(), nullptr)) < 100))
    header_error(line_number, "format line is not 'format " + h.a + " 1.0'");
  has_format = true;
}

void parse_property_line(const HeaderLine& h, size_t line_number, PlyLayout& layout) {
  // OpenMesh dereferences the last element for a property line: a segfault
  // before any element (found by fuzz/fuzz_load_bake).
  if (layout.elements.empty()) header_error(line_number, "a property before any element");
  PlyProperty p;
  p.list = h.a == "list";
  if (h.words != (p.list ? 5 : 3)) header_error(line_number, "property line has " + std::to_string(h.words) + " words");
  const std::string& type = p.list ? h.c : h.a;
  p.type = ply_type(type);
  p.name = p.list ? h.d : h.b;
  if (p.type == PlyType::none) header_error(line_number, "property type '" + type + "' is not a PLY type");
  if (p.list) {
    p.count_type = ply_type(h.b);
    if (p.count_type == PlyType::none || !ply_type_integer(p.count_type))
      header_error(line_number, "list count type '" + h.b + "' is not a PLY integer type");
  }
  layout.elements.back().properties.push_back(p);
}

void parse_element_line(const HeaderLine& h, size_t line_number, uint64_t file_bytes, PlyLayout& layout) {
  if (h.words != 3) header_error(line_number, "element line has " + std::to_string(h.words) + " words");
  const std::string& count = h.b;
  bool digits = !count.empty() && count.size() <= 19 &&
                std::all_of(count.begin(), count.end(), [](unsigned char ch) { return std::isdigit(ch); });
  if (!digits) throw InputProblem("PLY header: element '" + h.a + "' has count '" + count + "', not a number");
  if (std::stoull(count) > file_bytes)
    throw InputProblem("PLY header: element '" + h.a + "' claims " + count + " entries, more than the file's " +
                       std::to_string(file_bytes) + " bytes can hold (truncated or corrupt)");
  layout.elements.push_back({h.a, std::stoull(count), {}});
}

// The magic word as OpenMesh finds it: after any whitespace, in any case
// (" ply" and "PLY" are PLY to it, and its header parser looped on both:
// found by fuzz/fuzz_load_bake). A .ply file without it is refused here.
void read_magic(std::istream& in) {
  char magic[3] = {};
  in >> std::ws;
  in.read(magic, 3);
  std::string word(magic, size_t(std::max<std::streamsize>(in.gcount(), 0)));
  std::transform(word.begin(), word.end(), word.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  if (word != "ply") throw InputProblem("does not start with 'ply' (not a PLY file)");
  std::string rest;
  std::getline(in, rest);
}

void parse_header(std::istream& in, uint64_t file_bytes, PlyLayout& layout) {
  read_magic(in);
  bool ended = false, has_format = false;
  size_t line_number = 1, header_bytes = 0;
  for (std::string line; header_bytes < kMaxHeaderBytes && std::getline(in, line);) {
    ++line_number;
    HeaderLine h(line);
    if (h.keyword == "end_header") {
      ended = true;
      break;
    }
    if (h.keyword == "comment" || h.keyword == "obj_info") continue;
    header_bytes += line.size() + 1;
    if (h.keyword.empty()) continue;
    if (h.keyword == "format")
      parse_format_line(h, line_number, layout, has_format);
    else if (h.keyword == "property")
      parse_property_line(h, line_number, layout);
    else if (h.keyword == "element")
      parse_element_line(h, line_number, file_bytes, layout);
    else {
      // A header line without a keyword (Blender 2.47 wrote one, in
      // assimp-testmodels' PLY/Wuson.ply): other tools read it as a
      // comment. OpenMesh's header parser loops forever on it (found by
      // fuzz/fuzz_load_bake), so aobox's own reader takes the file.
      ++layout.bare_header_lines;
      layout.openmesh_reads = false;
      layout.dialect = "a header line without a keyword ('" + h.keyword + "')";
    }
  }
  if (!ended) throw InputProblem("PLY header has no end_header (truncated or corrupt)");
  if (!has_format) throw InputProblem("PLY header has no format line (corrupt)");
  std::streamoff body = in.tellg();  // -1 when end_header ends the file
  layout.body_offset = body < 0 ? file_bytes : uint64_t(body);
}

[[noreturn]] void truncated(const PlyElement& e, uint64_t entry) {
  throw InputProblem("PLY element '" + e.name + "' ends at entry " + std::to_string(entry) + " of " +
                     std::to_string(e.count) + " (truncated)");
}
[[noreturn]] void bad_list(const PlyElement& e, uint64_t entry, const std::string& length) {
  throw InputProblem("PLY element '" + e.name + "' entry " + std::to_string(entry) + " has a list of " + length +
                     " entries, more than the rest of the file holds (corrupt)");
}

bool is_coordinate(const PlyElement& e, const PlyProperty& p) {
  return e.name == "vertex" && !p.list && (p.name == "x" || p.name == "y" || p.name == "z");
}

// OpenMesh reads ascii PLY as a stream of numbers: every word must be one
// whole number of its property's kind, or the stream shifts (the fuzzer's
// "0+0" became a list of 4294967295 entries) or fails. A NaN or Inf beside
// the coordinates (a NaN normal) is a number to aobox's own reader, which
// then takes the file; the normal is replaced when baking.
void scan_ascii_body(std::istream& in, uint64_t file_bytes, PlyLayout& layout) {
  std::string token;
  auto number = [&](const PlyElement& e, uint64_t i, bool integer, bool finite) {
    if (!(in >> token)) truncated(e, i);
    if (is_stream_number(token, integer)) return;
    char* end = nullptr;
    std::strtod(token.c_str(), &end);
    if (!integer && !finite && !token.empty() && end == token.c_str() + token.size()) {
      layout.openmesh_reads = false;
      layout.dialect = "a non-finite value ('" + token + "') beside the coordinates";
      return;
    }
    throw InputProblem("PLY element '" + e.name + "' entry " + std::to_string(i) + ": '" + token +
                       "' is not a finite " + (integer ? "integer" : "number"));
  };
  for (const PlyElement& e : layout.elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.properties) {
        if (!p.list) {
          number(e, i, ply_type_integer(p.type), is_coordinate(e, p));
          continue;
        }
        number(e, i, true, true);
        long long n = std::strtoll(token.c_str(), nullptr, 10);
        if (n < 0 || uint64_t(n) > file_bytes) bad_list(e, i, token);
        for (long long k = 0; k < n; ++k) number(e, i, ply_type_integer(p.type), true);
      }
  layout.trailing_data = bool(in >> token);
}

// True when bytes follow the last element.
bool scan_binary_body(std::istream& in, uint64_t file_bytes, const PlyLayout& layout) {
  const bool swap = layout.format == PlyFormat::binary_big_endian;  // x86: little-endian host
  ByteReader data(in);
  const uint64_t body_bytes = file_bytes - layout.body_offset;
  for (const PlyElement& e : layout.elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const PlyProperty& p : e.properties) {
        const uint64_t item_bytes = uint64_t(ply_type_bytes(p.type));
        if (!p.list) {
          if (!data.read(nullptr, item_bytes)) truncated(e, i);
          continue;
        }
        const int count_bytes = ply_type_bytes(p.count_type);
        unsigned char raw[4] = {};
        if (!data.read(reinterpret_cast<char*>(raw), uint64_t(count_bytes))) truncated(e, i);
        if (swap) std::reverse(raw, raw + count_bytes);
        uint32_t bits = 0;
        std::memcpy(&bits, raw, 4);  // little-endian now; the unused high bytes are zero
        int64_t n = int64_t(bits);
        bool count_signed =
            p.count_type == PlyType::int8 || p.count_type == PlyType::int16 || p.count_type == PlyType::int32;
        if (count_signed && (raw[count_bytes - 1] & 0x80))  // sign-extend
          n = int64_t(bits) - (int64_t(1) << (8 * count_bytes));
        if (n < 0 || uint64_t(n) * item_bytes > body_bytes - data.consumed()) bad_list(e, i, std::to_string(n));
        if (!data.read(nullptr, uint64_t(n) * item_bytes)) truncated(e, i);
      }
  return data.consumed() < body_bytes;
}

// The layouts OpenMesh 9.0 reads right, found by trying each dialect of
// issue 18 with it: float or double coordinates (int ones: "unsupported
// conversion type to float", no faces), face lists of uchar or int counts
// and int or uint indices (char, short, ushort: "Unsupported Index type"),
// the vertices first (faces first: no vertices, no faces), no tristrips
// (read as nothing), no other element before the faces.
void classify_for_openmesh(PlyLayout& layout) {
  auto own = [&](const std::string& why) {
    layout.openmesh_reads = false;
    if (layout.dialect.empty()) layout.dialect = why;
  };
  bool vertices_seen = false;
  for (const PlyElement& e : layout.elements) {
    if (e.name == "vertex") {
      vertices_seen = true;
      for (const PlyProperty& p : e.properties)
        if (is_coordinate(e, p) && p.type != PlyType::float32 && p.type != PlyType::float64) own("integer coordinates");
    } else if (e.name == "face") {
      if (!vertices_seen) own("faces before vertices");
      for (const PlyProperty& p : e.properties)
        if (p.list && (p.name == "vertex_indices" || p.name == "vertex_index") &&
            ((p.count_type != PlyType::uint8 && p.count_type != PlyType::int32) ||
             (p.type != PlyType::int32 && p.type != PlyType::uint32)))
          own("a face list of other types than uchar/int and int/uint");
    } else if (e.name == "tristrips") {
      own("triangle strips");
    } else if (!vertices_seen) {
      own("an element before the vertices");
    }
  }
}

}  // namespace

PlyLayout prescan_ply(std::istream& in, uint64_t file_bytes) {
  PlyLayout layout;
  parse_header(in, file_bytes, layout);
  if (layout.format == PlyFormat::ascii)
    scan_ascii_body(in, file_bytes, layout);
  else
    layout.trailing_data = scan_binary_body(in, file_bytes, layout);
  classify_for_openmesh(layout);
  return layout;
}

}  // namespace aobox
