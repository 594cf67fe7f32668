#include "mesh/mesh_check.h"

#include <algorithm>
#include <cstring>
#include <numeric>
#include <unordered_map>

namespace aobox {

namespace {

// A face is degenerate when its area is below this fraction of its longest
// edge squared: zero up to rounding, whatever the units.
constexpr double kDegenerateAreaRatio = 1e-12;

struct PositionHash {
  size_t operator()(const Vec3d& p) const {
    uint64_t h = 0;
    for (int a = 0; a < 3; ++a) {
      double c = p[a] == 0.0 ? 0.0 : p[a];  // +0 and -0 are the same position
      uint64_t bits;
      std::memcpy(&bits, &c, sizeof bits);
      h = h * 0x9e3779b97f4a7c15ull ^ (bits + (h >> 7));
    }
    return size_t(h);
  }
};

size_t find_root(std::vector<uint32_t>& parent, uint32_t x) {
  while (parent[x] != x) {
    parent[x] = parent[parent[x]];
    x = parent[x];
  }
  return x;
}

}  // namespace

Vec3d face_area_normal(const Mesh& mesh, size_t face) {
  uint32_t begin = mesh.face_offsets[face], n = mesh.face_size(face);
  Vec3d normal;
  // Newell's method, relative to the first corner to limit cancellation.
  const Vec3d& origin = mesh.positions[mesh.face_vertices[begin]];
  for (uint32_t k = 0; k < n; ++k) {
    Vec3d a = mesh.positions[mesh.face_vertices[begin + k]] - origin;
    Vec3d b = mesh.positions[mesh.face_vertices[begin + (k + 1) % n]] - origin;
    normal += cross(a, b);
  }
  return normal;
}

static bool is_degenerate(const Mesh& mesh, size_t face, const Vec3d& area_normal) {
  uint32_t begin = mesh.face_offsets[face], n = mesh.face_size(face);
  double longest2 = 0;
  for (uint32_t k = 0; k < n; ++k) {
    Vec3d e = mesh.positions[mesh.face_vertices[begin + (k + 1) % n]] - mesh.positions[mesh.face_vertices[begin + k]];
    longest2 = std::max(longest2, length_squared(e));
  }
  return !(0.5 * length(area_normal) > kDegenerateAreaRatio * longest2);
}

std::vector<Vec3f> vertex_normals(const Mesh& mesh, size_t* without_normal, size_t* file_normals_replaced) {
  std::vector<Vec3d> sum(mesh.vertex_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    Vec3d fn = normalize_or_zero(face_area_normal(mesh, f));
    if (fn == Vec3d()) continue;
    uint32_t begin = mesh.face_offsets[f], n = mesh.face_size(f);
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t v = mesh.face_vertices[begin + k];
      const Vec3d& p = mesh.positions[v];
      Vec3d to_prev = normalize_or_zero(mesh.positions[mesh.face_vertices[begin + (k + n - 1) % n]] - p);
      Vec3d to_next = normalize_or_zero(mesh.positions[mesh.face_vertices[begin + (k + 1) % n]] - p);
      double angle = std::acos(std::clamp(dot(to_prev, to_next), -1.0, 1.0));
      sum[v] += fn * angle;
    }
  }
  std::vector<Vec3f> normals(mesh.vertex_count());
  size_t missing = 0, replaced = 0;
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    Vec3f computed = Vec3f(normalize_or_zero(sum[v]));
    if (mesh.has_file_normals()) {
      Vec3f from_file = normalize_or_zero(mesh.file_normals[v]);
      if (from_file != Vec3f()) {
        normals[v] = from_file;
        continue;
      }
      if (computed != Vec3f()) ++replaced;
    }
    normals[v] = computed;
    if (computed == Vec3f()) ++missing;
  }
  if (without_normal) *without_normal = missing;
  if (file_normals_replaced) *file_normals_replaced = replaced;
  return normals;
}

MeshCheck check_mesh(const Mesh& mesh) {
  MeshCheck c;
  c.vertices = mesh.vertex_count();
  c.faces = mesh.face_count();
  c.bounds = mesh.bounds();
  c.has_file_normals = mesh.has_file_normals();
  c.has_texcoords = mesh.has_texcoords();

  std::vector<uint8_t> referenced(mesh.vertex_count(), 0);
  std::vector<uint64_t> edges;
  edges.reserve(mesh.corner_count());
  std::vector<uint32_t> parent(mesh.vertex_count());
  std::iota(parent.begin(), parent.end(), 0u);
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    uint32_t begin = mesh.face_offsets[f], n = mesh.face_size(f);
    c.triangles += n - 2;
    if (n > 3) ++c.non_triangle_faces;
    if (is_degenerate(mesh, f, face_area_normal(mesh, f))) ++c.degenerate_faces;
    for (uint32_t k = 0; k < n; ++k) {
      uint32_t a = mesh.face_vertices[begin + k], b = mesh.face_vertices[begin + (k + 1) % n];
      referenced[a] = 1;
      if (a == b) continue;
      edges.push_back((uint64_t(std::min(a, b)) << 32) | std::max(a, b));
      size_t ra = find_root(parent, a), rb = find_root(parent, b);
      if (ra != rb) parent[ra] = uint32_t(rb);
    }
  }
  std::sort(edges.begin(), edges.end());
  for (size_t i = 0; i < edges.size();) {
    size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) ++c.boundary_edges;
    if (j - i > 2) ++c.non_manifold_edges;
    i = j;
  }
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (!referenced[v]) {
      ++c.unreferenced_vertices;
      continue;
    }
    if (find_root(parent, uint32_t(v)) == v) ++c.components;
  }

  std::unordered_map<Vec3d, uint32_t, PositionHash> first_at;
  first_at.reserve(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v)
    if (!first_at.emplace(mesh.positions[v], uint32_t(v)).second) ++c.duplicate_vertices;

  vertex_normals(mesh, &c.vertices_without_normal, &c.file_normals_replaced);
  // An unreferenced vertex has no surface, so it is counted as such, not twice.
  size_t unreferenced_without = 0;
  if (!mesh.has_file_normals())
    unreferenced_without = c.unreferenced_vertices;
  c.vertices_without_normal -= std::min(c.vertices_without_normal, unreferenced_without);
  return c;
}

}  // namespace aobox
