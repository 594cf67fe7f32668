// Adapter: OpenMesh's file readers -> aobox::Mesh.
//
// OpenMesh parses the formats; aobox receives the raw stream through its own
// BaseImporter, so no halfedge structure is built. That matters: OpenMesh's
// PolyMesh would silently duplicate vertices of non-manifold faces (changing
// vertex indices the output must keep) and costs memory we do not need.
#include <sys/stat.h>

#include <OpenMesh/Core/IO/IOManager.hh>
#include <OpenMesh/Core/IO/importer/BaseImporter.hh>
#include <OpenMesh/Core/Mesh/BaseKernel.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "mesh/mesh_io.h"
#include "mesh/obj_vertex_lines.h"

namespace aobox {

namespace {

namespace OM = OpenMesh;

// Cap on what a header may make us reserve up front: a file claiming 1e12
// vertices must fail when the data runs out, not when memory does.
constexpr size_t kMaxReserve = size_t(1) << 24;

// Thrown by the importer when a file hands over more vertices and faces than
// it has bytes (see MeshImporter::limit_elements).
struct TooManyElements {};

// OpenMesh's PLY reader stores custom properties (Options::Custom) in the
// importer's kernel, indexed by vertex and face handle. This bare kernel only
// holds those properties, grown as the importer adds elements.
class PropertyKernel final : public OM::BaseKernel {
 public:
  size_t n_vertices() const override { return vertices_; }
  size_t n_faces() const override { return faces_; }
  void add_vertex() { vprops_resize(++vertices_); }
  void add_face() { fprops_resize(++faces_); }

 private:
  size_t vertices_ = 0, faces_ = 0;
};

class MeshImporter final : public OM::IO::BaseImporter {
 public:
  explicit MeshImporter(Mesh& mesh) : mesh_(mesh) {}

  // Every vertex and face of a file takes at least one byte, so a file of N
  // bytes holds at most N of them. OpenMesh's ascii PLY and OFF readers trust
  // the header's counts and keep adding elements after the end of the file:
  // a header claiming 1e12 vertices ran for minutes and grew without bound.
  // Past `limit` elements the importer throws TooManyElements.
  void limit_elements(size_t limit) { element_limit_ = limit; }

  // Keep the file's custom properties (read with Options::Custom) in `kernel`.
  void keep_custom_properties(PropertyKernel* kernel) { kernel_ = kernel; }
  OM::BaseKernel* kernel() override { return kernel_; }

  std::string first_problem;  // the first structural problem found while reading
  std::vector<Vec2f> vertex_texcoords;
  std::vector<bool> vertex_has_texcoord;
  bool any_vertex_texcoord = false;

  OM::VertexHandle add_vertex(const OM::Vec3f& p) override { return push_vertex(Vec3d(p[0], p[1], p[2])); }
  OM::VertexHandle add_vertex(const OM::Vec3d& p) override { return push_vertex(Vec3d(p[0], p[1], p[2])); }
  OM::VertexHandle add_vertex() override { return push_vertex(Vec3d()); }
  OM::HalfedgeHandle add_edge(OM::VertexHandle, OM::VertexHandle) override { return OM::HalfedgeHandle(); }

  OM::FaceHandle add_face(const VHandles& handles) override {
    count_element();
    size_t face = mesh_.face_count();
    if (handles.size() < 3) {
      note_problem("face " + std::to_string(face) + " has " + std::to_string(handles.size()) +
                   " vertices (at least 3 needed)");
      return OM::FaceHandle();
    }
    scratch_.clear();
    for (const OM::VertexHandle& vh : handles) {
      if (!vh.is_valid() || size_t(vh.idx()) >= mesh_.vertex_count()) {
        note_problem("face " + std::to_string(face) + " uses vertex index " + std::to_string(vh.idx()) +
                     ", out of range for " + std::to_string(mesh_.vertex_count()) + " vertices");
        return OM::FaceHandle();
      }
      scratch_.push_back(uint32_t(vh.idx()));
    }
    mesh_.add_face(scratch_);
    if (kernel_) kernel_->add_face();
    if (!mesh_.corner_texcoord.empty()) mesh_.corner_texcoord.resize(mesh_.corner_count(), -1);
    return OM::FaceHandle(int(face));
  }
  OM::FaceHandle add_face(OM::HalfedgeHandle) override { return OM::FaceHandle(); }

  // OpenMesh hands the texture coordinates of a face in corner order,
  // starting at the corner of vertex `vh`.
  void add_face_texcoords(OM::FaceHandle fh, OM::VertexHandle vh, const std::vector<OM::Vec2f>& tc) override {
    if (!fh.is_valid() || size_t(fh.idx()) >= mesh_.face_count() || tc.empty()) return;
    size_t f = size_t(fh.idx());
    uint32_t begin = mesh_.face_offsets[f], n = mesh_.face_size(f);
    uint32_t start = 0;
    for (uint32_t k = 0; k < n; ++k)
      if (int(mesh_.face_vertices[begin + k]) == vh.idx()) start = k;
    if (mesh_.corner_texcoord.empty()) mesh_.corner_texcoord.assign(mesh_.corner_count(), -1);
    // OpenMesh may hand the same face's coordinates more than once; equal
    // values share one entry, so the pool stays as compact as the file's.
    for (uint32_t k = 0; k < n && k < tc.size(); ++k)
      mesh_.corner_texcoord[begin + (start + k) % n] = texcoord_index(tc[k][0], tc[k][1]);
  }
  void add_face_texcoords(OM::FaceHandle fh, OM::VertexHandle vh, const std::vector<OM::Vec3f>& tc) override {
    std::vector<OM::Vec2f> uv;
    for (const auto& t : tc) uv.emplace_back(t[0], t[1]);
    add_face_texcoords(fh, vh, uv);
  }

  void set_normal(OM::VertexHandle vh, const OM::Vec3f& n) override {
    if (!valid_vertex(vh)) return;
    if (mesh_.file_normals.empty()) mesh_.file_normals.assign(mesh_.vertex_count(), Vec3f());
    mesh_.file_normals.resize(mesh_.vertex_count());
    mesh_.file_normals[size_t(vh.idx())] = {n[0], n[1], n[2]};
  }
  void set_normal(OM::VertexHandle vh, const OM::Vec3d& n) override {
    set_normal(vh, OM::Vec3f(float(n[0]), float(n[1]), float(n[2])));
  }
  void set_texcoord(OM::VertexHandle vh, const OM::Vec2f& t) override {
    if (!valid_vertex(vh)) return;
    vertex_texcoords.resize(mesh_.vertex_count());
    vertex_has_texcoord.resize(mesh_.vertex_count(), false);
    vertex_texcoords[size_t(vh.idx())] = {t[0], t[1]};
    vertex_has_texcoord[size_t(vh.idx())] = true;
    any_vertex_texcoord = true;
  }
  void set_texcoord(OM::VertexHandle vh, const OM::Vec3f& t) override {
    set_texcoord(vh, OM::Vec2f(t[0], t[1]));
  }
  void set_point(OM::VertexHandle vh, const OM::Vec3f& p) override {
    if (valid_vertex(vh)) mesh_.positions[size_t(vh.idx())] = Vec3d(p[0], p[1], p[2]);
  }

  // Attributes aobox does not use.
  void set_face_texindex(OM::FaceHandle, int) override {}
  void set_halfedge(OM::VertexHandle, OM::HalfedgeHandle) override {}
  void set_color(OM::VertexHandle, const OM::Vec3uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4uc&) override {}
  void set_color(OM::VertexHandle, const OM::Vec3f&) override {}
  void set_color(OM::VertexHandle, const OM::Vec4f&) override {}
  void set_status(OM::VertexHandle, const OM::Attributes::StatusInfo&) override {}
  void set_next(OM::HalfedgeHandle, OM::HalfedgeHandle) override {}
  void set_face(OM::HalfedgeHandle, OM::FaceHandle) override {}
  void request_face_texcoords2D() override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec2f&) override {}
  void set_texcoord(OM::HalfedgeHandle, const OM::Vec3f&) override {}
  void set_status(OM::HalfedgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4uc&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec3f&) override {}
  void set_color(OM::EdgeHandle, const OM::Vec4f&) override {}
  void set_status(OM::EdgeHandle, const OM::Attributes::StatusInfo&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_normal(OM::FaceHandle, const OM::Vec3d&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4uc&) override {}
  void set_color(OM::FaceHandle, const OM::Vec3f&) override {}
  void set_color(OM::FaceHandle, const OM::Vec4f&) override {}
  void set_status(OM::FaceHandle, const OM::Attributes::StatusInfo&) override {}
  void add_texture_information(int, std::string) override {}

  void reserve(unsigned int nv, unsigned int, unsigned int nf) override {
    mesh_.positions.reserve(std::min<size_t>(nv, kMaxReserve));
    mesh_.face_offsets.reserve(std::min<size_t>(size_t(nf) + 1, kMaxReserve));
  }
  size_t n_vertices() const override { return mesh_.vertex_count(); }
  size_t n_faces() const override { return mesh_.face_count(); }
  size_t n_edges() const override { return 0; }

 private:
  void count_element() {
    if (++elements_ > element_limit_) throw TooManyElements();
  }
  OM::VertexHandle push_vertex(const Vec3d& p) {
    count_element();
    mesh_.positions.push_back(p);
    if (kernel_) kernel_->add_vertex();
    if (!mesh_.file_normals.empty()) mesh_.file_normals.resize(mesh_.vertex_count());
    return OM::VertexHandle(int(mesh_.vertex_count() - 1));
  }
  bool valid_vertex(OM::VertexHandle vh) const {
    return vh.is_valid() && size_t(vh.idx()) < mesh_.vertex_count();
  }
  void note_problem(const std::string& problem) {
    if (first_problem.empty()) first_problem = problem;
  }

  int32_t texcoord_index(float u, float v) {
    uint64_t key;
    uint32_t bu, bv;
    std::memcpy(&bu, &u, 4);
    std::memcpy(&bv, &v, 4);
    key = (uint64_t(bu) << 32) | bv;
    auto [it, inserted] = texcoord_lookup_.emplace(key, int32_t(mesh_.texcoords.size()));
    if (inserted) mesh_.texcoords.push_back({u, v});
    return it->second;
  }

  Mesh& mesh_;
  size_t elements_ = 0, element_limit_ = SIZE_MAX;
  PropertyKernel* kernel_ = nullptr;
  std::vector<uint32_t> scratch_;
  std::unordered_map<uint64_t, int32_t> texcoord_lookup_;
};

// OpenMesh reports why a read failed only on its log streams; collect them so
// the reason can go into aobox's one-line error instead of a stray log line.
class OpenMeshLogCapture {
 public:
  // OpenMesh reports through omerr(), a multiplexer that writes to
  // std::cerr, and some readers write to std::cerr directly ("Unsupported
  // entry type" for a bad PLY property type). Both land in the capture
  // because std::cerr points at it while a file is read (before any thread
  // starts), so an error stays one line. Not by connecting a stream of our
  // own to omerr(): OpenMesh's disconnect() never frees what connect()
  // allocated (16 bytes a read, found by LeakSanitizer).
  OpenMeshLogCapture() : saved_cerr_(std::cerr.rdbuf(captured_.rdbuf())) {
    ::omout().disable();
    ::omlog().disable();
  }
  ~OpenMeshLogCapture() {
    ::omerr().flush();  // nothing buffered may reach the real stderr later
    std::cerr.rdbuf(saved_cerr_);
  }
  std::string first_line() {
    ::omerr().flush();
    std::string text = captured_.str(), line;
    std::istringstream in(text);
    while (std::getline(in, line)) {
      line.erase(0, line.find_first_not_of(" \t\r"));
      while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\n')) line.pop_back();
      if (!line.empty()) return line;
    }
    return {};
  }

 private:
  std::ostringstream captured_;
  std::streambuf* saved_cerr_;
};

// OpenMesh's OBJ reader drops a `v` line whose numbers do not parse (nan,
// inf, garbage), which would surface later as a misleading index error. On
// that path only, find the first such line to name it.
std::string find_bad_obj_vertex_line(const std::string& path) {
  std::ifstream in(path);
  std::string bad;
  for_each_obj_vertex_line(in, [&](size_t number, std::istringstream& fields) {
    std::string token;
    int parsed = 0;
    for (; parsed < 3 && fields >> token; ++parsed) {
      char* end = nullptr;
      double value = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size()) {
        bad = "line " + std::to_string(number) + ": vertex coordinate '" + token + "' is not a number";
        return false;
      }
      if (!std::isfinite(value)) {
        bad = "line " + std::to_string(number) + ": vertex has a non-finite coordinate (" + token + ")";
        return false;
      }
    }
    if (parsed < 3) {
      bad = "line " + std::to_string(number) + ": vertex has fewer than 3 coordinates";
      return false;
    }
    return true;
  });
  return bad;
}

// True when strtod reads all of `token` and the value is finite.
bool is_finite_number(const std::string& token) {
  char* end = nullptr;
  double value = std::strtod(token.c_str(), &end);
  return !token.empty() && end == token.c_str() + token.size() && std::isfinite(value);
}

// True when `t` is one whole decimal number as std::istream reads it,
// finite, and for an integer within 32 bits: [+-]digits, or with a fraction
// and an exponent when not `integer`. Words a stream would split ("0+0" is
// 0 and +0, "0x10" is 0 and x10) or fail on (inf, nan, 1e999) are not.
bool is_stream_number(const std::string& t, bool integer) {
  size_t i = 0, n = t.size(), digits = 0;
  auto digit = [&](size_t k) { return k < n && std::isdigit(static_cast<unsigned char>(t[k])); };
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  for (; digit(i); ++i) ++digits;
  if (integer) {
    if (digits == 0 || i != n) return false;
    long long value = std::strtoll(t.c_str(), nullptr, 10);
    return digits <= 10 && value >= INT32_MIN && value <= INT32_MAX;
  }
  if (i < n && t[i] == '.')
    for (++i; digit(i); ++i) ++digits;
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    if (!digit(i)) return false;
    while (digit(i)) ++i;
  }
  return i == n && std::isfinite(std::strtod(t.c_str(), nullptr));
}

// Bytes of a PLY scalar type; 0 for a name PLY does not define.
int ply_type_bytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

// Reads a file in blocks, counting what it consumed.
class ByteReader {
 public:
  explicit ByteReader(std::istream& in) : in_(in), buffer_(size_t(1) << 16) {}
  // Copies the next n bytes to `out` (or skips them when out is null); false at the end of the file.
  bool read(char* out, uint64_t n) {
    while (n > 0) {
      if (pos_ == size_ && !fill()) return false;
      size_t k = size_t(std::min<uint64_t>(n, size_ - pos_));
      if (out) {
        std::memcpy(out, buffer_.data() + pos_, k);
        out += k;
      }
      pos_ += k;
      consumed_ += k;
      n -= k;
    }
    return true;
  }
  uint64_t consumed() const { return consumed_; }

 private:
  bool fill() {
    in_.read(buffer_.data(), std::streamsize(buffer_.size()));
    size_ = size_t(in_.gcount());
    pos_ = 0;
    return size_ > 0;
  }
  std::istream& in_;
  std::vector<char> buffer_;
  size_t pos_ = 0, size_ = 0;
  uint64_t consumed_ = 0;
};

// OpenMesh's PLY reader trusts the file's counts and loops, growing memory,
// wherever one is absurd: an element count that does not fit in 32 bits or
// is not a number ("element vertex 1000000000000": 4.8 GB in a minute, in
// the header parser), a header cut off before end_header ("Unsupported entry
// type" printed millions of times), a face list of -1 or 1e8 entries (4 GB,
// found by fuzz/fuzz_load_bake), a property before any element (segfault). So aobox walks the file's structure first,
// ascii or binary, and names the first element entry that does not fit in
// the file.
void check_ply(const std::string& path, uint64_t file_bytes) {
  struct Property {
    bool list = false;
    int count_bytes = 0, item_bytes = 0;  // item_bytes: the scalar's size for a non-list
    bool count_signed = false;
    bool item_integer = false;  // the scalar (or list item) is an integer type
  };
  struct Element {
    std::string name;
    uint64_t count = 0;
    std::vector<Property> properties;
  };
  auto fail = [&](const std::string& problem) { throw file_error(ErrorCode::invalid_input, path, problem); };
  std::ifstream in(path, std::ios::binary);
  std::string line, format;
  // The magic word as OpenMesh finds it: after any whitespace, in any case
  // (" ply" and "PLY" are PLY to it, and its header parser looped on both:
  // found by fuzz/fuzz_load_bake). A .ply file without it is refused here.
  char magic[3] = {};
  in >> std::ws;
  in.read(magic, 3);
  std::string word(magic, size_t(std::max<std::streamsize>(in.gcount(), 0)));
  std::transform(word.begin(), word.end(), word.begin(), [](unsigned char ch) { return char(std::tolower(ch)); });
  if (word != "ply") fail("does not start with 'ply' (not a PLY file)");
  std::getline(in, line);  // the rest of the magic line
  std::vector<Element> elements;
  bool ended = false;
  // A header is a few hundred bytes: end_header must come within 1 MiB.
  constexpr size_t kMaxHeaderBytes = size_t(1) << 20;
  size_t line_number = 1;
  for (size_t read = size_t(std::max<std::streamoff>(in.tellg(), 0)); read < kMaxHeaderBytes && std::getline(in, line);
       read += line.size() + 1) {
    ++line_number;
    std::istringstream fields(line);
    std::string keyword, a, b, c, d, extra;
    fields >> keyword >> a >> b >> c >> d >> extra;
    // Tokens on the line: OpenMesh reads the header as a stream of words, so
    // a missing or extra word shifts everything after it (and then loops).
    int words = keyword.empty() ? 0 : a.empty() ? 1 : b.empty() ? 2 : c.empty() ? 3 : d.empty() ? 4 : extra.empty() ? 5 : 6;
    if (keyword == "end_header") {
      ended = true;
      break;
    }
    // OpenMesh's header parser loops forever on a keyword or a type it does
    // not know, and dereferences the last element for a property line, a
    // segfault before any element (both found by fuzz/fuzz_load_bake). PLY
    // has no other keywords or types, so anything else is corrupt.
    auto header_error = [&](const std::string& problem) {
      fail("PLY header line " + std::to_string(line_number) + ": " + problem + " (corrupt)");
    };
    if (keyword.empty() || keyword == "comment" || keyword == "obj_info") continue;
    if (keyword == "format") {
      format = a;
      if (format != "ascii" && format != "binary_little_endian" && format != "binary_big_endian")
        header_error("format '" + format + "' is not ascii, binary_little_endian or binary_big_endian");
      // The version too: a 90-digit one overflows OpenMesh's float and fails
      // its stream (another loop, found by fuzz/fuzz_load_bake). PLY is 1.0.
      if (words != 3 || !is_stream_number(b, false) || !(std::fabs(std::strtod(b.c_str(), nullptr)) < 100))
        header_error("format line is not 'format " + format + " 1.0'");
      continue;
    }
    if (keyword == "property") {
      if (elements.empty()) header_error("a property before any element");
      if (words != (a == "list" ? 5 : 3)) header_error("property line has " + std::to_string(words) + " words");
      Property p;
      p.list = a == "list";
      const std::string& type = p.list ? c : a;
      p.count_signed = b == "char" || b == "int8" || b == "short" || b == "int16" || b == "int" || b == "int32";
      p.count_bytes = p.list ? ply_type_bytes(b) : 0;
      p.item_bytes = ply_type_bytes(type);
      p.item_integer = type.find("float") == std::string::npos && type != "double";
      if (p.item_bytes == 0) header_error("property type '" + type + "' is not a PLY type");
      if (p.list && (p.count_bytes == 0 || b.compare(0, 5, "float") == 0 || b == "double"))
        header_error("list count type '" + b + "' is not a PLY integer type");
      elements.back().properties.push_back(p);
      continue;
    }
    if (keyword != "element") header_error("'" + keyword + "' is not a PLY header keyword");
    if (words != 3) header_error("element line has " + std::to_string(words) + " words");
    std::string count = b;
    bool digits = !count.empty() && count.size() <= 19 &&
                  std::all_of(count.begin(), count.end(), [](unsigned char ch) { return std::isdigit(ch); });
    if (!digits) fail("PLY header: element '" + a + "' has count '" + count + "', not a number");
    if (std::stoull(count) > file_bytes)
      fail("PLY header: element '" + a + "' claims " + count + " entries, more than the file's " +
           std::to_string(file_bytes) + " bytes can hold (truncated or corrupt)");
    elements.push_back({a, std::stoull(count), {}});
  }
  if (!ended) fail("PLY header has no end_header (truncated or corrupt)");
  auto truncated = [&](const Element& e, uint64_t entry) {
    fail("PLY element '" + e.name + "' ends at entry " + std::to_string(entry) + " of " + std::to_string(e.count) +
         " (truncated)");
  };
  auto bad_list = [&](const Element& e, uint64_t entry, const std::string& length) {
    fail("PLY element '" + e.name + "' entry " + std::to_string(entry) + " has a list of " + length +
         " entries, more than the rest of the file holds (corrupt)");
  };
  if (format == "ascii") {
    // OpenMesh reads ascii PLY as a stream of numbers: every word must be one
    // whole number of its property's kind, or the stream shifts (the fuzzer's
    // "0+0" became a list of 4294967295 entries) or fails.
    std::string token;
    auto number = [&](const Element& e, uint64_t i, bool integer) {
      if (!(in >> token)) truncated(e, i);
      if (!is_stream_number(token, integer))
        fail("PLY element '" + e.name + "' entry " + std::to_string(i) + ": '" + token + "' is not a finite " +
             (integer ? "integer" : "number"));
    };
    for (const Element& e : elements)
      for (uint64_t i = 0; i < e.count; ++i)
        for (const Property& p : e.properties) {
          if (!p.list) {
            number(e, i, p.item_integer);
            continue;
          }
          number(e, i, true);
          long long n = std::strtoll(token.c_str(), nullptr, 10);
          if (n < 0 || uint64_t(n) > file_bytes) bad_list(e, i, token);
          for (long long k = 0; k < n; ++k) number(e, i, p.item_integer);
        }
    return;
  }
  if (format.empty()) fail("PLY header has no format line (corrupt)");
  const bool swap = format == "binary_big_endian";  // x86: little-endian host
  ByteReader data(in);
  const uint64_t body_bytes = file_bytes - uint64_t(in.tellg());
  for (const Element& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const Property& p : e.properties) {
        if (!p.list) {
          if (!data.read(nullptr, uint64_t(p.item_bytes))) truncated(e, i);
          continue;
        }
        unsigned char raw[4] = {};
        if (!data.read(reinterpret_cast<char*>(raw), uint64_t(p.count_bytes))) truncated(e, i);
        if (swap) std::reverse(raw, raw + p.count_bytes);
        uint32_t bits = 0;
        std::memcpy(&bits, raw, 4);  // little-endian now; the unused high bytes are zero
        int64_t n = int64_t(bits);
        if (p.count_signed && (raw[p.count_bytes - 1] & 0x80))  // sign-extend
          n = int64_t(bits) - (int64_t(1) << (8 * p.count_bytes));
        if (n < 0 || uint64_t(n) * uint64_t(p.item_bytes) > body_bytes - data.consumed())
          bad_list(e, i, std::to_string(n));
        if (!data.read(nullptr, uint64_t(n) * uint64_t(p.item_bytes))) truncated(e, i);
      }
}


// OpenMesh's OBJ reader drops a face line with fewer than 3 vertices without
// a word ("f 1 2" vanished and the bake went on), and aborts the process on
// a corner without a vertex index ("f /1 2 3": an assertion in OBJReader.cc,
// found by fuzz/fuzz_load_bake). So one pass over the face lines checks
// every corner (v, v/vt, v//vn or v/vt/vn, v a non-zero integer) and the
// count before OpenMesh reads the file.
std::string find_bad_obj_face_line(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    // The keyword as OpenMesh reads it: the first word, after any whitespace
    // (a form feed after 'f' counts, found by fuzz/fuzz_load_bake).
    std::istringstream fields(line);
    std::string token;
    if (!(fields >> token) || token != "f") continue;
    int corners = 0;
    while (fields >> token && token[0] != '#') {
      std::string index = token.substr(0, token.find('/'));
      char* end = nullptr;
      long value = std::strtol(index.c_str(), &end, 10);
      if (index.empty() || end != index.c_str() + index.size() || value == 0)
        return "line " + std::to_string(number) + ": face corner '" + token + "' has no vertex index";
      ++corners;
    }
    if (corners < 3)
      return "line " + std::to_string(number) + ": face has " + std::to_string(corners) +
             " vertices (at least 3 needed)";
  }
  return {};
}


// Ascii OFF and PLY: a coordinate that is not a finite number ("nan", "inf",
// garbage), or a file that ends early, derails OpenMesh's stream parser,
// whose complaint is then about a face ("vertex index 1121975184 out of
// range", "face 0 has 0 vertices"). Finds the vertex line at fault, or where
// the file ends, to name it instead. Assumes one vertex and one face a line,
// as every OFF and ascii PLY writer does. OFF is scanned before every read:
// at the end of a file with fewer faces than its header claims, OpenMesh's
// reader repeats the last face it read, and it trusts a face's vertex count.
std::string find_bad_ascii_vertex_line(const std::string& path, const std::string& suffix) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  size_t number = 0;
  auto next_line = [&](bool skip_comments) {
    while (std::getline(in, line)) {
      ++number;
      size_t first = line.find_first_not_of(" \t\r");
      if (first == std::string::npos) continue;
      if (skip_comments && line[first] == '#') continue;
      return true;
    }
    return false;
  };
  uint64_t vertices = 0, faces = 0;
  if (suffix == "off") {
    // The header exactly: a keyword [ST][C][N]OFF, then three whole-number
    // counts and nothing else, on one line or two. OpenMesh reads it as a
    // stream of words and loops, growing memory, when they are not what it
    // expects ("COFFp", "OFF0 0*": found by fuzz/fuzz_load_bake).
    std::vector<std::string> words;
    while (words.size() < 4 && next_line(true)) {
      std::istringstream fields(line);
      std::string word;
      while (fields >> word) words.push_back(word);
      if (words.size() >= 2 && words[1] == "BINARY")
        // OpenMesh's binary OFF reader trusts its counts as the ascii one
        // does, and its layout varies with the keyword's letters: refused.
        return "binary OFF is not supported (convert it to ascii OFF or to PLY)";
    }
    const std::string keyword = words.empty() ? std::string() : words[0];
    bool off_keyword = keyword.size() >= 3 && keyword.compare(keyword.size() - 3, 3, "OFF") == 0 &&
                       keyword.find_first_not_of("STCN") == keyword.size() - 3;
    if (!off_keyword) return "does not start with an OFF header ('" + keyword + "')";
    // Plain digits, at most 19 of them (below 2^63): no sign, no overflow
    // (std::stoull threw past the error handling on 70 digits: the fuzzer).
    auto count = [](const std::string& word) {
      return !word.empty() && word.size() <= 19 &&
             std::all_of(word.begin(), word.end(), [](unsigned char ch) { return std::isdigit(ch); });
    };
    if (words.size() != 4 || !count(words[1]) || !count(words[2]) || !count(words[3]))
      return "OFF header has no vertex, face and edge counts (truncated or corrupt)";
    vertices = std::strtoull(words[1].c_str(), nullptr, 10);
    faces = std::strtoull(words[2].c_str(), nullptr, 10);
  } else {
    bool ascii = false, in_vertex = false;
    while (next_line(false)) {
      std::istringstream fields(line);
      std::string keyword, a, b;
      fields >> keyword >> a >> b;
      if (keyword == "format") ascii = a == "ascii";
      if (keyword == "element") in_vertex = a == "vertex";
      if (keyword == "element" && a == "vertex") vertices = std::strtoull(b.c_str(), nullptr, 10);
      if (keyword == "element" && a == "face") faces = std::strtoull(b.c_str(), nullptr, 10);
      if (keyword == "element" && a != "vertex" && !in_vertex && vertices == 0) return {};  // vertices not first
      if (keyword == "end_header") break;
    }
    if (!ascii) return {};
  }
  for (uint64_t v = 0; v < vertices; ++v) {
    if (!next_line(suffix == "off"))
      return "ends after " + std::to_string(v) + " of " + std::to_string(vertices) + " vertices (truncated)";
    std::istringstream fields(line);
    std::string token;
    int count = 0;
    while (fields >> token && (suffix != "off" || token[0] != '#')) {
      if (!is_finite_number(token))
        return "line " + std::to_string(number) + ": vertex coordinate '" + token + "' is not a finite number";
      ++count;
    }
    if (count < 3) return "line " + std::to_string(number) + ": vertex has fewer than 3 coordinates";
  }
  if (suffix == "off") {
    // Faces as OpenMesh reads them: a stream of words, not lines (words after
    // a face's indices become the next face's count), each count trusted:
    // -1 became 4294967295 and a 4 GB vector, and "2-1" is read as 2 and -1
    // (found by fuzz/fuzz_load_bake). So every word must be a whole number,
    // and every count must be followed by that many.
    std::string token;
    auto whole_number = [](const std::string& t, long long& value) {  // and within OpenMesh's 32-bit ints
      char* end = nullptr;
      value = std::strtoll(t.c_str(), &end, 10);
      return !t.empty() && end == t.c_str() + t.size() && value >= INT32_MIN && value <= INT32_MAX;
    };
    for (uint64_t f = 0; f < faces; ++f) {
      long long n = 0, index = 0;
      if (!(in >> token))
        return "ends after " + std::to_string(f) + " of " + std::to_string(faces) + " faces (truncated)";
      if (!whole_number(token, n) || n < 0)
        return "face " + std::to_string(f) + " has vertex count '" + token + "', not a count";
      for (long long k = 0; k < n; ++k) {
        if (!(in >> token))
          return "face " + std::to_string(f) + " claims " + std::to_string(n) + " vertices, the file ends after " +
                 std::to_string(k) + " (truncated)";
        if (!whole_number(token, index))
          return "face " + std::to_string(f) + " has vertex index '" + token + "', not a whole number";
      }
    }
    return {};
  }
  for (uint64_t f = 0; f < faces; ++f)
    if (!next_line(false))
      return "ends after " + std::to_string(f) + " of " + std::to_string(faces) + " faces (truncated)";
  return {};
}

// STL: OpenMesh tells binary from ascii by the file size, so a truncated
// binary STL was read as ascii and reported "has no vertices", and a NaN
// vertex silently dropped its triangle ("has no faces"). Checks the size of
// a binary STL against its triangle count, and the vertex coordinates of
// both kinds, before OpenMesh reads the file.
void check_stl(const std::string& path, uint64_t file_bytes) {
  std::ifstream in(path, std::ios::binary);
  char head[84] = {};
  in.read(head, sizeof head);
  size_t got = size_t(in.gcount());
  bool starts_solid = got >= 5 && std::string(head, 5) == "solid";
  uint32_t triangles = 0;
  if (got == sizeof head) std::memcpy(&triangles, head + 80, 4);
  uint64_t binary_bytes = 84 + 50 * uint64_t(triangles);
  // OpenMesh reads a binary STL only when its size matches its count exactly.
  bool binary = got == sizeof head && file_bytes == binary_bytes;
  if (!binary && !starts_solid) {
    if (got < sizeof head)
      throw file_error(ErrorCode::invalid_input, path,
                       "is neither an ascii STL nor long enough for a binary STL (" + std::to_string(file_bytes) +
                           " bytes)");
    throw file_error(ErrorCode::invalid_input, path,
                     "binary STL header claims " + std::to_string(triangles) + " triangles (" +
                         std::to_string(binary_bytes) + " bytes), the file has " + std::to_string(file_bytes) +
                         " (truncated or corrupt)");
  }
  if (binary) {
    char record[50];
    for (uint32_t t = 0; t < triangles && in.read(record, sizeof record); ++t) {
      float xyz[9];
      std::memcpy(xyz, record + 12, sizeof xyz);  // after the facet normal
      for (float c : xyz)
        if (!std::isfinite(c))
          throw file_error(ErrorCode::invalid_input, path,
                           "triangle " + std::to_string(t) + " has a non-finite vertex coordinate (NaN or Inf)");
    }
    return;
  }
  in.clear();
  in.seekg(0);
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::string keyword, token;
    if (!(fields >> keyword) || keyword != "vertex") continue;
    for (int k = 0; k < 3; ++k)
      if (!(fields >> token) || !is_finite_number(token))
        throw file_error(ErrorCode::invalid_input, path,
                         "line " + std::to_string(number) + ": vertex coordinate '" + token +
                             "' is not a finite number");
  }
}

// Copies the per-vertex property `name` of type T into `values`; false when
// the kernel has no such property of that type.
template <typename T>
bool copy_vertex_property(PropertyKernel& kernel, const std::string& name, std::vector<float>& values) {
  OM::VPropHandleT<T> handle;
  if (!kernel.get_property_handle(handle, name)) return false;
  const auto& property = kernel.property(handle);
  values.resize(kernel.n_vertices());
  for (size_t v = 0; v < values.size(); ++v) values[v] = float(property[v]);
  return true;
}

// The per-vertex scalar property `name` (any numeric PLY type) as floats;
// `values` stays empty when there is none. Throws when it is a list.
void extract_vertex_property(PropertyKernel& kernel, const std::string& path, const std::string& name,
                             std::vector<float>& values) {
  values.clear();
  if (copy_vertex_property<float>(kernel, name, values) || copy_vertex_property<double>(kernel, name, values) ||
      copy_vertex_property<unsigned char>(kernel, name, values) ||
      copy_vertex_property<signed char>(kernel, name, values) || copy_vertex_property<short>(kernel, name, values) ||
      copy_vertex_property<unsigned short>(kernel, name, values) || copy_vertex_property<int>(kernel, name, values) ||
      copy_vertex_property<unsigned int>(kernel, name, values))
    return;
  for (auto it = kernel.vprops_begin(); it != kernel.vprops_end(); ++it)
    if (*it && (*it)->name() == name)
      throw file_error(ErrorCode::invalid_input, path,
                       "vertex property '" + name + "' is a list; one number per vertex expected");
}

}  // namespace

std::string file_suffix(const std::string& path) {
  size_t slash = path.find_last_of('/');
  size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return {};
  std::string s = path.substr(dot + 1);
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

namespace {
// read_mesh, and the named per-vertex PLY property when `vertex_property` is set.
Mesh read_mesh_impl(const std::string& path, const std::string* vertex_property, std::vector<float>* values) {
  if (values) values->clear();
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw file_error(ErrorCode::io, path, "no such file");
  if (S_ISDIR(st.st_mode)) throw file_error(ErrorCode::io, path, "is a directory, not a mesh file");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw file_error(ErrorCode::io, path, "cannot be opened for reading");
  }
  if (st.st_size == 0) throw file_error(ErrorCode::invalid_input, path, "file is empty");

  std::string suffix = file_suffix(path);
  if (suffix != "obj" && suffix != "ply" && suffix != "off" && suffix != "stl")
    throw file_error(ErrorCode::invalid_input, path,
                     "unknown mesh format '" + (suffix.empty() ? std::string("(no suffix)") : "." + suffix) +
                         "' (aobox reads .obj, .ply, .off, .stl)");

  if (suffix == "ply") check_ply(path, uint64_t(st.st_size));
  if (suffix == "stl") check_stl(path, uint64_t(st.st_size));
  if (suffix == "off") {  // before OpenMesh, which trusts the file's counts (see above)
    std::string bad = find_bad_ascii_vertex_line(path, suffix);
    if (!bad.empty()) throw file_error(ErrorCode::invalid_input, path, bad);
  }
  if (suffix == "obj") {
    std::string bad_face = find_bad_obj_face_line(path);
    if (!bad_face.empty()) throw file_error(ErrorCode::invalid_input, path, bad_face);
  }

  Mesh mesh;
  MeshImporter importer(mesh);
  importer.limit_elements(size_t(st.st_size));
  OM::IO::Options options;
  options += OM::IO::Options::VertexNormal;
  options += OM::IO::Options::VertexTexCoord;
  options += OM::IO::Options::FaceTexCoord;
  PropertyKernel custom_properties;
  bool want_property = vertex_property && values && suffix == "ply";
  if (want_property) {
    importer.keep_custom_properties(&custom_properties);
    options += OM::IO::Options::Custom;
  }

  bool ok = false;
  std::string reason;
  {
    OpenMeshLogCapture log;
    try {
      ok = OM::IO::IOManager().read(path, importer, options);
    } catch (const TooManyElements&) {
      throw file_error(ErrorCode::invalid_input, path,
                       "header claims more vertices and faces than the file's " + std::to_string(st.st_size) +
                           " bytes can hold (truncated or corrupt)");
    } catch (const std::bad_alloc&) {
      throw file_error(ErrorCode::invalid_input, path, "header claims more data than can be held in memory");
    } catch (const std::exception& e) {
      throw file_error(ErrorCode::invalid_input, path, std::string("cannot be parsed: ") + e.what());
    }
    reason = log.first_line();
  }
  bool failed = !importer.first_problem.empty() || !ok || mesh.vertex_count() == 0 || mesh.face_count() == 0;
  if (failed && (suffix == "obj" || suffix == "ply")) {
    std::string bad = suffix == "obj" ? find_bad_obj_vertex_line(path) : find_bad_ascii_vertex_line(path, suffix);
    if (!bad.empty()) throw file_error(ErrorCode::invalid_input, path, bad);
  }
  if (!importer.first_problem.empty()) throw file_error(ErrorCode::invalid_input, path, importer.first_problem);
  if (!ok)
    throw file_error(ErrorCode::invalid_input, path,
                     "cannot be parsed as ." + suffix + (reason.empty() ? std::string() : " (" + reason + ")"));
  // Before the counts: a reader may drop the faces of a non-finite vertex.
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (!is_finite(mesh.positions[v]))
      throw file_error(ErrorCode::invalid_input, path,
                       "vertex " + std::to_string(v) + " has a non-finite coordinate (NaN or Inf)");
  if (mesh.vertex_count() == 0) throw file_error(ErrorCode::invalid_input, path, "has no vertices");
  if (mesh.face_count() == 0) throw file_error(ErrorCode::invalid_input, path, "has no faces");

  if (!options.vertex_has_normal()) mesh.file_normals.clear();
  if (mesh.has_file_normals()) mesh.file_normals.resize(mesh.vertex_count());

  // Per-vertex UVs (PLY u v / s t) become per-corner UVs, the one form aobox keeps.
  if (mesh.corner_texcoord.empty() && importer.any_vertex_texcoord) {
    importer.vertex_texcoords.resize(mesh.vertex_count());
    importer.vertex_has_texcoord.resize(mesh.vertex_count(), false);
    mesh.texcoords = importer.vertex_texcoords;
    mesh.corner_texcoord.resize(mesh.corner_count());
    for (size_t c = 0; c < mesh.corner_count(); ++c) {
      uint32_t v = mesh.face_vertices[c];
      mesh.corner_texcoord[c] = importer.vertex_has_texcoord[v] ? int32_t(v) : -1;
    }
  }
  if (want_property) extract_vertex_property(custom_properties, path, *vertex_property, *values);
  return mesh;
}
}  // namespace

Mesh read_mesh(const std::string& path) { return read_mesh_impl(path, nullptr, nullptr); }

Mesh read_mesh_with_vertex_property(const std::string& path, const std::string& property, std::vector<float>& values) {
  return read_mesh_impl(path, &property, &values);
}

}  // namespace aobox
