// Adapter: OpenMesh's file readers -> aobox::Mesh.
//
// Every file is pre-scanned first (prescan.h, one library-free file per
// format): OpenMesh reads it as it is, or a dialect normalised in memory, or
// aobox's own PLY reader reads a dialect OpenMesh cannot.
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
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include "core/error.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "mesh/prescan.h"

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
  void set_texcoord(OM::VertexHandle vh, const OM::Vec3f& t) override { set_texcoord(vh, OM::Vec2f(t[0], t[1])); }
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
  bool valid_vertex(OM::VertexHandle vh) const { return vh.is_valid() && size_t(vh.idx()) < mesh_.vertex_count(); }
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

// The file must exist, be a readable regular file and not be empty.
uint64_t check_readable(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw file_error(ErrorCode::io, path, "no such file");
  if (S_ISDIR(st.st_mode)) throw file_error(ErrorCode::io, path, "is a directory, not a mesh file");
  // A FIFO, a device or a socket has no size to check a header against, and
  // /dev/zero never ends: aobox reads files.
  if (!S_ISREG(st.st_mode))
    throw file_error(ErrorCode::io, path,
                     std::string("is ") +
                         (S_ISFIFO(st.st_mode)                         ? "a pipe (FIFO)"
                          : S_ISCHR(st.st_mode) || S_ISBLK(st.st_mode) ? "a device"
                                                                       : "not a regular file") +
                         ", not a mesh file: save the data to a file and read that");
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw file_error(ErrorCode::io, path, "cannot be opened for reading");
  }
  if (st.st_size == 0) throw file_error(ErrorCode::invalid_input, path, "file is empty");
  return uint64_t(st.st_size);
}

// How OpenMesh is to read a file after its pre-scan: from the file, or from
// `text` in memory (a dialect normalised); or not at all (`own_reader`: a
// PLY dialect; `stl`: every STL, read by the pre-scan).
struct ReadPlan {
  bool from_memory = false;
  std::string text;
  PlyLayout ply;
  bool own_reader = false;
  StlScan stl;
  std::vector<std::string> notes;  // for Mesh::read_notes
};

// The pre-scan of `suffix` (prescan.h). Throws InputProblem.
ReadPlan prescan(const std::string& path, const std::string& suffix, uint64_t file_bytes) {
  ReadPlan plan;
  std::ifstream in(path, std::ios::binary);
  if (suffix == "ply") {
    plan.ply = prescan_ply(in, file_bytes);
    plan.own_reader = !plan.ply.openmesh_reads;
    if (plan.ply.bare_header_lines > 0)
      plan.notes.push_back(std::to_string(plan.ply.bare_header_lines) + " PLY header line" +
                           (plan.ply.bare_header_lines == 1 ? "" : "s") + " without a keyword read as comment" +
                           (plan.ply.bare_header_lines == 1 ? "" : "s"));
    if (plan.ply.trailing_data) plan.notes.push_back("data after the PLY header's elements ignored");
  } else if (suffix == "stl") {
    plan.stl = prescan_stl(in, file_bytes);
    plan.own_reader = true;
  } else if (suffix == "off") {
    // Always from memory: the plain form is what OpenMesh reads right.
    OffScan scan = prescan_off(in);
    plan.from_memory = true;
    if (scan.extra_lines > 0)
      plan.notes.push_back(std::to_string(scan.extra_lines) + " OFF line" + (scan.extra_lines == 1 ? "" : "s") +
                           " after the header's " + std::to_string(scan.faces) + " faces ignored");
    plan.text = std::move(scan.normalised);
  } else {
    plan.text = obj_text_normalised(in);
    plan.from_memory = !plan.text.empty();
    std::string bad;
    if (plan.from_memory) {
      std::istringstream text(plan.text);
      bad = find_bad_obj_face_line(text);
    } else {
      in.clear();
      in.seekg(0);
      bad = find_bad_obj_face_line(in);
    }
    if (!bad.empty()) throw InputProblem(bad);
  }
  return plan;
}

// OpenMesh's reader over the file or the plan's text, into `importer`.
// Returns OpenMesh's verdict; `reason` is the first line it logged.
bool read_with_openmesh(const std::string& path, const std::string& suffix, uint64_t file_bytes, const ReadPlan& plan,
                        MeshImporter& importer, OM::IO::Options& options, std::string& reason) {
  OpenMeshLogCapture log;
  bool ok = false;
  try {
    if (plan.from_memory) {
      std::istringstream text(plan.text);
      ok = OM::IO::IOManager().read(text, suffix, importer, options);
    } else {
      ok = OM::IO::IOManager().read(path, importer, options);
    }
  } catch (const TooManyElements&) {
    throw file_error(ErrorCode::invalid_input, path,
                     "header claims more vertices and faces than the file's " + std::to_string(file_bytes) +
                         " bytes can hold (truncated or corrupt)");
  } catch (const std::bad_alloc&) {
    throw file_error(ErrorCode::invalid_input, path, "header claims more data than can be held in memory");
  } catch (const std::exception& e) {
    throw file_error(ErrorCode::invalid_input, path, std::string("cannot be parsed: ") + e.what());
  }
  reason = log.first_line();
  return ok;
}

// Per-vertex UVs (PLY u v / s t) become per-corner UVs, the one form aobox keeps.
void vertex_uvs_to_corners(MeshImporter& importer, Mesh& mesh) {
  if (!mesh.corner_texcoord.empty() || !importer.any_vertex_texcoord) return;
  importer.vertex_texcoords.resize(mesh.vertex_count());
  importer.vertex_has_texcoord.resize(mesh.vertex_count(), false);
  mesh.texcoords = importer.vertex_texcoords;
  mesh.corner_texcoord.resize(mesh.corner_count());
  for (size_t c = 0; c < mesh.corner_count(); ++c) {
    uint32_t v = mesh.face_vertices[c];
    mesh.corner_texcoord[c] = importer.vertex_has_texcoord[v] ? int32_t(v) : -1;
  }
}

// The checks every mesh passes, whichever reader read it.
void check_read_mesh(const std::string& path, const Mesh& mesh) {
  // Before the counts: a reader may drop the faces of a non-finite vertex.
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (!is_finite(mesh.positions[v]))
      throw file_error(ErrorCode::invalid_input, path,
                       "vertex " + std::to_string(v) + " has a non-finite coordinate (NaN or Inf)");
  if (mesh.vertex_count() == 0) throw file_error(ErrorCode::invalid_input, path, "has no vertices");
  if (mesh.face_count() == 0) throw file_error(ErrorCode::invalid_input, path, "has no faces");
}

Mesh read_with_plan(const std::string& path, const std::string& suffix, uint64_t file_bytes, const ReadPlan& plan,
                    const std::string* vertex_property, std::vector<float>* values) {
  Mesh mesh;
  MeshImporter importer(mesh);
  importer.limit_elements(size_t(file_bytes));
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
  std::string reason;
  bool ok = read_with_openmesh(path, suffix, file_bytes, plan, importer, options, reason);
  bool failed = !importer.first_problem.empty() || !ok || mesh.vertex_count() == 0 || mesh.face_count() == 0;
  if (failed && suffix == "obj") {
    std::ifstream head(path, std::ios::binary);
    if (std::string not_text = obj_not_text_problem(head); !not_text.empty())
      throw file_error(ErrorCode::invalid_input, path, not_text);
    std::string bad;
    if (plan.from_memory) {
      std::istringstream text(plan.text);
      bad = find_bad_obj_vertex_line(text);
    } else {
      std::ifstream in(path);
      bad = find_bad_obj_vertex_line(in);
    }
    if (!bad.empty()) throw file_error(ErrorCode::invalid_input, path, bad);
  }
  if (!importer.first_problem.empty()) throw file_error(ErrorCode::invalid_input, path, importer.first_problem);
  if (!ok)
    throw file_error(ErrorCode::invalid_input, path,
                     "cannot be parsed as ." + suffix + (reason.empty() ? std::string() : " (" + reason + ")"));
  check_read_mesh(path, mesh);
  if (!options.vertex_has_normal()) mesh.file_normals.clear();
  if (mesh.has_file_normals()) mesh.file_normals.resize(mesh.vertex_count());
  vertex_uvs_to_corners(importer, mesh);
  if (want_property) extract_vertex_property(custom_properties, path, *vertex_property, *values);
  return mesh;
}

// read_mesh, and the named per-vertex PLY property when `vertex_property` is set.
Mesh read_mesh_impl(const std::string& path, const MeshReadOptions& options, const std::string* vertex_property,
                    std::vector<float>* values) {
  if (values) values->clear();
  const uint64_t file_bytes = check_readable(path);
  std::string suffix = file_suffix(path);
  if (is_gltf_path(path)) {
    Mesh mesh = read_gltf_mesh(path, options.uv_set);
    check_read_mesh(path, mesh);
    return mesh;
  }
  if (suffix != "obj" && suffix != "ply" && suffix != "off" && suffix != "stl")
    throw file_error(ErrorCode::invalid_input, path,
                     "unknown mesh format '" + (suffix.empty() ? std::string("(no suffix)") : "." + suffix) +
                         "' (aobox reads .obj, .ply, .off, .stl, .gltf, .glb)");
  if (options.uv_set == 1)
    throw file_error(ErrorCode::usage, path, "has one UV set: --uv-set 1 needs a glTF file with TEXCOORD_1");
  Mesh mesh;
  try {
    ReadPlan plan = prescan(path, suffix, file_bytes);
    if (plan.own_reader && suffix == "stl") {
      mesh = stl_mesh(plan.stl);
      check_read_mesh(path, mesh);
    } else if (plan.own_reader) {
      std::ifstream in(path, std::ios::binary);
      mesh = read_ply_with_own_reader(in, plan.ply, vertex_property, values);
      check_read_mesh(path, mesh);
    } else {
      mesh = read_with_plan(path, suffix, file_bytes, plan, vertex_property, values);
    }
    mesh.read_notes = std::move(plan.notes);
  } catch (const InputProblem& problem) {
    throw file_error(ErrorCode::invalid_input, path, problem.what());
  }
  return mesh;
}

}  // namespace

Mesh read_mesh(const std::string& path) { return read_mesh_impl(path, {}, nullptr, nullptr); }

Mesh read_mesh(const std::string& path, const MeshReadOptions& options) {
  return read_mesh_impl(path, options, nullptr, nullptr);
}

Mesh read_mesh_with_vertex_property(const std::string& path, const std::string& property, std::vector<float>& values) {
  return read_mesh_impl(path, {}, &property, &values);
}

}  // namespace aobox
