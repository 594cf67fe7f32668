// Adapter: OpenSubdiv Far for uniform subdivision (subdivision/subdivision.h).
//
// One TopologyRefiner from a TopologyDescriptor (the mesh's CSR faces as is),
// RefineUniform to the requested level, then PrimvarRefinerReal<double> level
// by level for positions (double) and face-varying UVs, and Limit() with
// tangents for --limit. OpenSubdiv reports problems through a process-wide
// callback; it is routed into a per-call collector and from there into
// aobox::Error.
#include <opensubdiv/far/error.h>
#include <opensubdiv/far/primvarRefiner.h>
#include <opensubdiv/far/topologyDescriptor.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <memory>
#include <mutex>
#include <unordered_map>

#include "core/error.h"
#include "core/timer.h"
#include "mesh/mesh_check.h"
#include "subdivision/subdivision.h"

namespace aobox {

namespace {

namespace Far = OpenSubdiv::Far;
namespace Sdc = OpenSubdiv::Sdc;

// --- OpenSubdiv's error and warning callbacks -> aobox -----------------------

struct OsdMessages {
  std::string errors;
  std::vector<std::string> warnings;
};

// The collector of the subdivide() call running on this thread. OpenSubdiv's
// callbacks are global and refinement runs on the calling thread, so a
// thread-local collector keeps concurrent calls apart.
thread_local OsdMessages* t_messages = nullptr;

std::string without_osd_prefix(const char* message) {
  std::string m = message ? message : "";
  // "Failure in TopologyRefinerFactory<>::Create() -- face with ..." -> "face with ..."
  size_t dash = m.find(" -- ");
  if (m.rfind("Failure in ", 0) == 0 && dash != std::string::npos) m = m.substr(dash + 4);
  while (!m.empty() && (m.back() == '.' || m.back() == '\n')) m.pop_back();
  return m;
}

void on_osd_error(Far::ErrorType, const char* message) {
  if (!t_messages) {
    std::fprintf(stderr, "aobox: OpenSubdiv: %s\n", message ? message : "");
    return;
  }
  if (!t_messages->errors.empty()) t_messages->errors += "; ";
  t_messages->errors += without_osd_prefix(message);
}

void on_osd_warning(const char* message) {
  if (t_messages)
    t_messages->warnings.push_back(without_osd_prefix(message));
  else
    std::fprintf(stderr, "aobox: OpenSubdiv warning: %s\n", message ? message : "");
}

// Installs the callbacks (once per process; SetErrorCallback is not
// thread-safe) and collects messages for as long as it lives.
class OsdMessageScope {
 public:
  OsdMessageScope() {
    static std::once_flag installed;
    std::call_once(installed, [] {
      Far::SetErrorCallback(on_osd_error);
      Far::SetWarningCallback(on_osd_warning);
    });
    previous_ = t_messages;
    t_messages = &messages_;
  }
  ~OsdMessageScope() { t_messages = previous_; }
  OsdMessages& messages() { return messages_; }

 private:
  OsdMessages messages_;
  OsdMessages* previous_ = nullptr;
};

// --- Primvar types in the interface PrimvarRefiner expects --------------------

struct Point3 {
  Vec3d p;
  void Clear() { p = {}; }
  void AddWithWeight(const Point3& src, double weight) { p += src.p * weight; }
};

struct Uv {
  double u = 0, v = 0;
  void Clear() { u = v = 0; }
  void AddWithWeight(const Uv& src, double weight) {
    u += src.u * weight;
    v += src.v * weight;
  }
};

// --- Helpers -------------------------------------------------------------------

Sdc::SchemeType sdc_scheme(SubdivisionScheme scheme) {
  switch (scheme) {
    case SubdivisionScheme::loop:
      return Sdc::SCHEME_LOOP;
    case SubdivisionScheme::bilinear:
      return Sdc::SCHEME_BILINEAR;
    default:
      return Sdc::SCHEME_CATMARK;
  }
}

Sdc::Options::VtxBoundaryInterpolation sdc_boundary(SubdivisionBoundary boundary) {
  switch (boundary) {
    case SubdivisionBoundary::edge:
      return Sdc::Options::VTX_BOUNDARY_EDGE_ONLY;
    case SubdivisionBoundary::none:
      return Sdc::Options::VTX_BOUNDARY_NONE;
    default:
      return Sdc::Options::VTX_BOUNDARY_EDGE_AND_CORNER;
  }
}

// Estimated bytes OpenSubdiv holds for one level: the arrays of Vtr::Level
// (vtr/level.h) sized from its counts, plus the child-to-parent maps of the
// Vtr::Refinement that made it. `full` = all relations (every level but a
// last one refined without fullTopologyInLastLevel, which keeps only its
// face-vertices). Checked against peak RSS in docs/subdivision.md.
size_t level_topology_bytes(const Far::TopologyLevel& level, bool full, bool with_uvs) {
  size_t faces = size_t(level.GetNumFaces()), corners = size_t(level.GetNumFaceVertices());
  size_t edges = size_t(level.GetNumEdges()), vertices = size_t(level.GetNumVertices());
  size_t bytes = 0;
  if (full) {
    // Per corner: face-vertex and face-edge indices (4 + 4 B), vertex-face and
    // edge-face indices with their 16-bit local indices (6 + 6 B).
    bytes += corners * 20;
    // Per face: count+offset (8 B), tag (1 B), parent (4 B).
    bytes += faces * 13;
    // Per edge: 2 vertices (8 B), two count+offset pairs (16 B), two vertex-edge
    // entries with local indices (12 B), sharpness (4 B), tag (1 B), parent (4 B).
    bytes += edges * 45;
    // Per vertex: two count+offset pairs (16 B), sharpness (4 B), tag (2 B), parent (4 B).
    bytes += vertices * 26;
  } else {
    // Face-vertices only, with the tags, sharpness and parents of every component.
    bytes += corners * 4 + faces * 13 + edges * 9 + vertices * 10;
  }
  // Face-varying channel: a value index per corner, tags per value (about one
  // value per vertex).
  if (with_uvs) bytes += corners * 4 + vertices * 4;
  return bytes;
}

size_t next_points_bytes(size_t vertices, size_t uv_values) {
  return vertices * sizeof(Point3) + uv_values * sizeof(Uv);
}

size_t mesh_bytes(const Mesh& m) {
  return m.positions.size() * sizeof(Vec3d) + m.face_offsets.size() * 4 + m.face_vertices.size() * 4 +
         m.file_normals.size() * sizeof(Vec3f) + m.texcoords.size() * sizeof(Vec2f) + m.corner_texcoord.size() * 4;
}

// The UVs as one face-varying channel: a value per distinct (vertex, texcoord)
// pair, so corners that share a vertex and a UV are connected in UV space and
// a change of UV at a vertex is a seam. Corners without a UV get a
// per-vertex placeholder value and their faces are flagged.
struct FaceVaryingUvs {
  std::vector<Far::Index> corner_values;
  std::vector<Uv> values;
  std::vector<uint8_t> face_has_uv;  // empty when every face has UVs
};

FaceVaryingUvs face_varying_uvs(const Mesh& mesh) {
  FaceVaryingUvs fv;
  fv.corner_values.resize(mesh.corner_count());
  std::unordered_map<uint64_t, Far::Index> lookup;
  lookup.reserve(mesh.vertex_count() * 2);
  bool any_missing = false;
  for (size_t c = 0; c < mesh.corner_count(); ++c) {
    int32_t t = mesh.corner_texcoord[c];
    any_missing |= t < 0;
    uint64_t key = uint64_t(mesh.face_vertices[c]) << 32 | uint32_t(t + 1);
    auto [it, inserted] = lookup.emplace(key, Far::Index(fv.values.size()));
    if (inserted) fv.values.push_back(t >= 0 ? Uv{mesh.texcoords[size_t(t)].u, mesh.texcoords[size_t(t)].v} : Uv{});
    fv.corner_values[c] = it->second;
  }
  if (any_missing) {
    fv.face_has_uv.assign(mesh.face_count(), 1);
    for (size_t f = 0; f < mesh.face_count(); ++f)
      for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c)
        if (mesh.corner_texcoord[c] < 0) fv.face_has_uv[f] = 0;
  }
  return fv;
}

}  // namespace

Mesh subdivide(const Mesh& mesh, const SubdivisionOptions& options, SubdivisionStats* stats_out,
               const std::string& source_name) {
  check_subdivision(mesh, options, source_name);
  SubdivisionStats local_stats;
  SubdivisionStats& stats = stats_out ? *stats_out : local_stats;
  stats = {};
  stats.scheme = resolve_scheme(mesh, options.scheme);
  if (options.levels == 0) return mesh;
  if (mesh.vertex_count() >= size_t(INT_MAX) || mesh.corner_count() >= size_t(INT_MAX))
    throw Error(ErrorCode::usage, (source_name.empty() ? "" : source_name + ": ") +
                                      "too many vertices or corners for OpenSubdiv's 32-bit indices");

  Stopwatch total_clock;
  const int levels = options.levels;
  const bool with_uvs = mesh.has_texcoords();
  OsdMessageScope osd;
  auto osd_failure = [&](const std::string& what) {
    std::string detail = osd.messages().errors.empty() ? "no details given" : osd.messages().errors;
    std::string message = "OpenSubdiv " + what + ": " + detail;
    return Error(ErrorCode::invalid_input, source_name.empty() ? message : source_name + ": " + message);
  };

  // --- Topology ---------------------------------------------------------------
  Stopwatch clock;
  std::vector<int> face_sizes(mesh.face_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) face_sizes[f] = int(mesh.face_size(f));
  FaceVaryingUvs uvs;
  Far::TopologyDescriptor::FVarChannel uv_channel;
  Far::TopologyDescriptor desc;
  desc.numVertices = int(mesh.vertex_count());
  desc.numFaces = int(mesh.face_count());
  desc.numVertsPerFace = face_sizes.data();
  // uint32_t and int may alias; every index is below INT_MAX (checked above).
  desc.vertIndicesPerFace = reinterpret_cast<const Far::Index*>(mesh.face_vertices.data());
  if (with_uvs) {
    uvs = face_varying_uvs(mesh);
    uv_channel.numValues = int(uvs.values.size());
    uv_channel.valueIndices = uvs.corner_values.data();
    desc.numFVarChannels = 1;
    desc.fvarChannels = &uv_channel;
  }
  Sdc::Options sdc;
  sdc.SetVtxBoundaryInterpolation(sdc_boundary(options.boundary));
  // UVs: smooth inside a chart, linear along chart boundaries (seams and mesh
  // boundaries), so charts keep their outline and never grow into each other.
  sdc.SetFVarLinearInterpolation(Sdc::Options::FVAR_LINEAR_BOUNDARIES);
  using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
  std::unique_ptr<Far::TopologyRefiner> refiner(Factory::Create(desc, Factory::Options(sdc_scheme(stats.scheme), sdc)));
  if (!refiner) throw osd_failure("rejects the mesh");
  face_sizes = {};

  Far::TopologyRefiner::UniformOptions uniform(levels);
  // Limit() needs the last level's full neighbourhoods, and so do face-varying
  // values (../shared/METHOD.md §4).
  uniform.fullTopologyInLastLevel = options.limit || with_uvs;
  refiner->RefineUniform(uniform);
  if (!osd.messages().errors.empty() || refiner->GetMaxLevel() != levels) throw osd_failure("failed to refine");
  stats.topology_seconds = clock.seconds();

  // --- Primvars level by level (only two levels of data alive at a time) -------
  std::vector<Point3> points(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) points[v].p = mesh.positions[v];
  std::vector<Uv> uv_values = std::move(uvs.values);
  std::vector<uint8_t> face_has_uv = std::move(uvs.face_has_uv);
  uvs = {};
  Far::PrimvarRefinerReal<double> primvar(*refiner);
  for (int level = 1; level <= levels; ++level) {
    clock.restart();
    const Far::TopologyLevel& topology = refiner->GetLevel(level);
    std::vector<Point3> next(size_t(topology.GetNumVertices()));
    Point3* next_points = next.data();  // PrimvarRefiner takes the destination by non-const reference
    primvar.Interpolate(level, points.data(), next_points);
    points = std::move(next);
    if (with_uvs) {
      std::vector<Uv> next_uvs(size_t(topology.GetNumFVarValues(0)));
      Uv* next_uv_values = next_uvs.data();
      primvar.InterpolateFaceVarying(level, uv_values.data(), next_uv_values, 0);
      uv_values = std::move(next_uvs);
      if (!face_has_uv.empty()) {
        std::vector<uint8_t> next_flags(size_t(topology.GetNumFaces()));
        uint8_t* next_face_flags = next_flags.data();
        primvar.InterpolateFaceUniform(level, face_has_uv.data(), next_face_flags);
        face_has_uv = std::move(next_flags);
      }
    }
    SubdivisionLevelStats ls;
    ls.level = level;
    ls.faces = size_t(topology.GetNumFaces());
    ls.vertices = size_t(topology.GetNumVertices());
    ls.seconds = clock.seconds();
    // This level's topology plus its vertex (and UV) data.
    ls.bytes = level_topology_bytes(topology, level < levels || uniform.fullTopologyInLastLevel, with_uvs) +
               next_points_bytes(points.size(), with_uvs ? uv_values.size() : 0);
    stats.levels.push_back(ls);
  }
  if (!osd.messages().errors.empty()) throw osd_failure("failed to interpolate");

  // --- Limit surface ------------------------------------------------------------
  std::vector<Vec3d> limit_tangent_normals;
  if (options.limit) {
    clock.restart();
    std::vector<Point3> limit_points(points.size()), du(points.size()), dv(points.size());
    Point3 *limit_out = limit_points.data(), *du_out = du.data(), *dv_out = dv.data();
    primvar.Limit(points.data(), limit_out, du_out, dv_out);
    points = std::move(limit_points);
    limit_tangent_normals.resize(points.size());
    for (size_t v = 0; v < points.size(); ++v) limit_tangent_normals[v] = cross(du[v].p, dv[v].p);
    if (with_uvs) {
      std::vector<Uv> limit_uvs(uv_values.size());
      Uv* limit_uv_out = limit_uvs.data();
      primvar.LimitFaceVarying(uv_values.data(), limit_uv_out, 0);
      uv_values = std::move(limit_uvs);
    }
    if (!osd.messages().errors.empty()) throw osd_failure("failed to evaluate the limit surface");
    stats.limit_seconds = clock.seconds();
  }

  // --- Output mesh -----------------------------------------------------------------
  clock.restart();
  const Far::TopologyLevel& last = refiner->GetLevel(levels);
  const size_t faces = size_t(last.GetNumFaces());
  // VTX_BOUNDARY_NONE makes the faces at a boundary holes: not part of the
  // surface, so they and the vertices only they use are dropped.
  bool has_holes = false;
  for (size_t f = 0; f < faces && !has_holes; ++f) has_holes = last.IsFaceHole(Far::Index(f));
  std::vector<uint32_t> vertex_map, value_map;
  const uint32_t kUnused = UINT32_MAX;
  if (has_holes) {
    vertex_map.assign(points.size(), kUnused);
    if (with_uvs) value_map.assign(uv_values.size(), kUnused);
  }

  Mesh out;
  out.face_offsets.reserve(faces + 1);
  out.face_vertices.reserve(size_t(last.GetNumFaceVertices()));
  if (with_uvs) out.corner_texcoord.reserve(size_t(last.GetNumFaceVertices()));
  uint32_t next_vertex = 0, next_value = 0;
  for (size_t f = 0; f < faces; ++f) {
    if (has_holes && last.IsFaceHole(Far::Index(f))) continue;
    Far::ConstIndexArray fv = last.GetFaceVertices(Far::Index(f));
    for (int k = 0; k < fv.size(); ++k) {
      uint32_t v = uint32_t(fv[k]);
      if (has_holes) {
        if (vertex_map[v] == kUnused) vertex_map[v] = next_vertex++;
        v = vertex_map[v];
      }
      out.face_vertices.push_back(v);
    }
    out.face_offsets.push_back(uint32_t(out.face_vertices.size()));
    if (with_uvs) {
      Far::ConstIndexArray values = last.GetFaceFVarValues(Far::Index(f), 0);
      bool has_uv = face_has_uv.empty() || face_has_uv[f];
      for (int k = 0; k < values.size(); ++k) {
        uint32_t t = uint32_t(values[k]);
        if (has_holes && has_uv) {
          if (value_map[t] == kUnused) value_map[t] = next_value++;
          t = value_map[t];
        }
        out.corner_texcoord.push_back(has_uv ? int32_t(t) : -1);
      }
    }
  }
  if (has_holes) {
    out.positions.resize(next_vertex);
    for (size_t v = 0; v < points.size(); ++v)
      if (vertex_map[v] != kUnused) out.positions[vertex_map[v]] = points[v].p;
    if (!limit_tangent_normals.empty()) {
      std::vector<Vec3d> kept(next_vertex);
      for (size_t v = 0; v < points.size(); ++v)
        if (vertex_map[v] != kUnused) kept[vertex_map[v]] = limit_tangent_normals[v];
      limit_tangent_normals.swap(kept);
    }
    if (with_uvs) {
      out.texcoords.resize(next_value);
      for (size_t t = 0; t < uv_values.size(); ++t)
        if (value_map[t] != kUnused) out.texcoords[value_map[t]] = {float(uv_values[t].u), float(uv_values[t].v)};
    }
  } else {
    out.positions.resize(points.size());
    for (size_t v = 0; v < points.size(); ++v) out.positions[v] = points[v].p;
    if (with_uvs) {
      out.texcoords.resize(uv_values.size());
      for (size_t t = 0; t < uv_values.size(); ++t) out.texcoords[t] = {float(uv_values[t].u), float(uv_values[t].v)};
    }
  }
  // Peak: the refiner's topology of every level, then either the limit
  // stage (positions, limit positions and two tangents) or the output stage
  // (positions, limit normals and the output mesh), whichever is larger.
  size_t refiner_bytes = 0;
  for (int level = 0; level <= levels; ++level)
    refiner_bytes +=
        level_topology_bytes(refiner->GetLevel(level), level < levels || uniform.fullTopologyInLastLevel, with_uvs);
  size_t last_points = next_points_bytes(points.size(), uv_values.size());
  size_t limit_stage = options.limit ? 4 * last_points : 0;
  size_t output_stage = last_points + limit_tangent_normals.size() * sizeof(Vec3d) + mesh_bytes(out);
  points = {};
  uv_values = {};
  refiner.reset();

  // Limit normals: du x dv, oriented like the faces. Where a limit normal is
  // unusable (isolated vertex, degenerate tangents) or points against the
  // refined faces around it (non-manifold vertices have no consistent
  // tangent frame), the face-based normal is used instead.
  if (options.limit) {
    std::vector<Vec3f> face_normals = vertex_normals(out);
    out.file_normals.resize(out.vertex_count());
    for (size_t v = 0; v < out.vertex_count(); ++v) {
      Vec3d n = normalize_or_zero(limit_tangent_normals[v]);
      const Vec3f& reference = face_normals[v];
      bool usable = n != Vec3d{} && (reference == Vec3f{} || dot(Vec3d(reference), n) > 0);
      if (!usable) ++stats.limit_normal_fallbacks;
      out.file_normals[v] = usable ? Vec3f(n) : reference;
    }
  }
  stats.output_seconds = clock.seconds();
  stats.peak_bytes = refiner_bytes + std::max(limit_stage, output_stage);
  stats.warnings = osd.messages().warnings;
  stats.total_seconds = total_clock.seconds();
  out.read_notes = mesh.read_notes;  // how the file was read still holds for its refinement
  return out;
}

}  // namespace aobox
