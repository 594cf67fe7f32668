#include "mesh/mesh_check.h"

#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <utility>

#include "core/parallel.h"
#include "mesh/mesh_adjacency.h"

namespace aobox {

namespace {

// A face is degenerate when its area is below this fraction of its longest
// edge squared: zero up to rounding, whatever the units.
constexpr double kDegenerateAreaRatio = 1e-12;

// Equal positions get equal hashes (+0 and -0 are the same position); the
// hash only picks where to look, positions are then compared exactly.
uint64_t position_hash(const Vec3d& p) {
  uint64_t h = 0;
  for (int a = 0; a < 3; ++a) {
    double c = p[a] == 0.0 ? 0.0 : p[a];
    uint64_t bits;
    std::memcpy(&bits, &c, sizeof bits);
    // splitmix64's finaliser over the running hash, so that nearby
    // coordinates (which differ in their low bits) spread over all bits
    h ^= bits;
    h = (h ^ (h >> 30)) * 0xbf58476d1ce4e5b9ull;
    h = (h ^ (h >> 27)) * 0x94d049bb133111ebull;
    h ^= h >> 31;
  }
  return h;
}

// Vertices at exactly the position of an earlier one: the vertex count minus
// the number of distinct positions. An open-addressing table of vertex
// indices (linear probing, at most half full) filled in parallel: a slot goes
// from empty to a vertex once (compare-exchange) and never changes again, and
// positions do not change, so each distinct position ends up with exactly one
// vertex in the table whatever the interleaving, and the count is exact.
size_t count_duplicate_positions(const std::vector<Vec3d>& positions) {
  constexpr uint32_t kEmpty = UINT32_MAX;  // never a vertex index
  size_t size = 1;
  while (size < 2 * positions.size()) size <<= 1;
  const size_t mask = size - 1;
  std::unique_ptr<std::atomic<uint32_t>[]> table(new std::atomic<uint32_t>[size]);
  parallel_for(size, 1 << 16, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) table[i].store(kEmpty, std::memory_order_relaxed);
  });
  std::atomic<size_t> duplicates{0};
  parallel_for(positions.size(), 4096, [&](size_t begin, size_t end) {
    size_t chunk_duplicates = 0;
    for (size_t v = begin; v < end; ++v) {
      const Vec3d& p = positions[v];
      for (size_t i = position_hash(p) & mask;; i = (i + 1) & mask) {
        uint32_t held = table[i].load(std::memory_order_relaxed);
        if (held == kEmpty && table[i].compare_exchange_strong(held, uint32_t(v), std::memory_order_relaxed)) break;
        // `held` is the slot's vertex, read or just written by another thread.
        if (positions[held] == p) {
          ++chunk_duplicates;
          break;
        }
      }
    }
    duplicates += chunk_duplicates;
  });
  return duplicates;
}

// Connected parts by shared vertices, united from several threads at once. A
// root is linked under the smaller of two roots with a compare-exchange, so
// every link points to a smaller index (no cycles) and is never undone: the
// number of roots left is the number of parts whatever the interleaving.
class ConcurrentUnionFind {
 public:
  explicit ConcurrentUnionFind(size_t count) : parent_(new std::atomic<uint32_t>[count]) {
    parallel_for(count, 1 << 16, [&](size_t begin, size_t end) {
      for (size_t i = begin; i < end; ++i) parent_[i].store(uint32_t(i), std::memory_order_relaxed);
    });
  }

  uint32_t find(uint32_t x) {
    for (;;) {
      uint32_t p = parent_[x].load(std::memory_order_relaxed);
      if (p == x) return x;
      uint32_t grandparent = parent_[p].load(std::memory_order_relaxed);
      // Path halving; any ancestor is a valid parent, so a lost race only
      // leaves a longer path.
      if (grandparent != p) parent_[x].compare_exchange_weak(p, grandparent, std::memory_order_relaxed);
      x = grandparent;
    }
  }

  void unite(uint32_t a, uint32_t b) {
    for (;;) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      uint32_t expected = a;  // still a root, unless another thread linked it first
      if (parent_[a].compare_exchange_strong(expected, b, std::memory_order_relaxed)) return;
    }
  }

  bool is_root(uint32_t x) const { return parent_[x].load(std::memory_order_relaxed) == x; }

 private:
  std::unique_ptr<std::atomic<uint32_t>[]> parent_;
};

bool is_degenerate(const Mesh& mesh, size_t face, const Vec3d& area_normal) {
  uint32_t begin = mesh.face_offsets[face], n = mesh.face_size(face);
  double longest2 = 0;
  for (uint32_t k = 0; k < n; ++k) {
    Vec3d e =
        mesh.positions[mesh.face_vertices[begin + next_in_face(k, n)]] - mesh.positions[mesh.face_vertices[begin + k]];
    longest2 = std::max(longest2, length_squared(e));
  }
  return !(0.5 * length(area_normal) > kDegenerateAreaRatio * longest2);
}

// Faces per block of the normal sums: the block's per-corner terms (24 bytes
// a corner) stay in cache between the parallel pass that computes them and
// the serial pass that adds them.
constexpr size_t kFacesPerBlock = 1 << 14;

// The angle-weighted sums of the unit normals of the faces around each vertex
// (Thuermer and Wuethrich; faces without a normal left out). Each block of
// faces computes its terms in parallel, then adds them to the vertex sums in
// a serial loop over its faces and their corners: every sum gets the same
// terms in the same order as one serial loop over the faces, whatever the
// thread count, without a per-corner array of the whole mesh.
// check_face(f, area_normal) is called once per face, from several threads.
template <typename CheckFace>
std::vector<Vec3d> angle_weighted_normal_sums(const Mesh& mesh, CheckFace&& check_face) {
  std::vector<Vec3d> sums(mesh.vertex_count());
  std::vector<uint8_t> has_normal;
  std::vector<Vec3d> terms;  // per corner of the block: its face's unit normal times the corner angle
  for (size_t block = 0; block < mesh.face_count(); block += kFacesPerBlock) {
    const size_t block_end = std::min(mesh.face_count(), block + kFacesPerBlock);
    const uint32_t first_corner = mesh.face_offsets[block];
    has_normal.resize(block_end - block);
    terms.resize(mesh.face_offsets[block_end] - first_corner);
    parallel_for(block_end - block, 1024, [&](size_t begin, size_t end) {
      for (size_t f = block + begin; f < block + end; ++f) {
        Vec3d area_normal = face_area_normal(mesh, f);
        check_face(f, area_normal);
        Vec3d fn = normalize_or_zero(area_normal);
        has_normal[f - block] = fn != Vec3d();
        if (!has_normal[f - block]) continue;
        uint32_t face_begin = mesh.face_offsets[f], n = mesh.face_size(f);
        for (uint32_t k = 0; k < n; ++k) {
          const Vec3d& p = mesh.positions[mesh.face_vertices[face_begin + k]];
          Vec3d to_prev = normalize_or_zero(mesh.positions[mesh.face_vertices[face_begin + prev_in_face(k, n)]] - p);
          Vec3d to_next = normalize_or_zero(mesh.positions[mesh.face_vertices[face_begin + next_in_face(k, n)]] - p);
          double angle = std::acos(std::clamp(dot(to_prev, to_next), -1.0, 1.0));
          terms[face_begin + k - first_corner] = fn * angle;
        }
      }
    });
    for (size_t f = block; f < block_end; ++f) {
      if (!has_normal[f - block]) continue;
      for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c)
        sums[mesh.face_vertices[c]] += terms[c - first_corner];
    }
  }
  return sums;
}

// The baking normals from the sums: the file's normal where usable, else the
// normalised sum.
std::vector<Vec3f> normals_from_sums(const Mesh& mesh, const std::vector<Vec3d>& sums, size_t* without_normal,
                                     size_t* file_normals_replaced) {
  std::vector<Vec3f> normals(mesh.vertex_count());
  std::atomic<size_t> missing{0}, replaced{0};
  parallel_for(mesh.vertex_count(), 8192, [&](size_t begin, size_t end) {
    size_t chunk_missing = 0, chunk_replaced = 0;
    for (size_t v = begin; v < end; ++v) {
      Vec3f computed = Vec3f(normalize_or_zero(sums[v]));
      if (mesh.has_file_normals()) {
        Vec3f from_file = normalize_or_zero(mesh.file_normals[v]);
        if (from_file != Vec3f()) {
          normals[v] = from_file;
          continue;
        }
        if (computed != Vec3f()) ++chunk_replaced;
      }
      normals[v] = computed;
      if (computed == Vec3f()) ++chunk_missing;
    }
    missing += chunk_missing;
    replaced += chunk_replaced;
  });
  if (without_normal) *without_normal = missing;
  if (file_normals_replaced) *file_normals_replaced = replaced;
  return normals;
}

}  // namespace

Vec3d face_area_normal(const Mesh& mesh, size_t face) {
  uint32_t begin = mesh.face_offsets[face], n = mesh.face_size(face);
  Vec3d normal;
  // Newell's method, relative to the first corner to limit cancellation.
  const Vec3d& origin = mesh.positions[mesh.face_vertices[begin]];
  for (uint32_t k = 0; k < n; ++k) {
    Vec3d a = mesh.positions[mesh.face_vertices[begin + k]] - origin;
    Vec3d b = mesh.positions[mesh.face_vertices[begin + next_in_face(k, n)]] - origin;
    normal += cross(a, b);
  }
  return normal;
}

std::vector<Vec3f> vertex_normals(const Mesh& mesh, size_t* without_normal, size_t* file_normals_replaced) {
  return normals_from_sums(mesh, angle_weighted_normal_sums(mesh, [](size_t, const Vec3d&) {}), without_normal,
                           file_normals_replaced);
}

MeshCheck check_mesh(const Mesh& mesh, std::vector<Vec3f>* normals_out, VertexRings* rings_out) {
  MeshCheck c;
  c.vertices = mesh.vertex_count();
  c.faces = mesh.face_count();
  c.bounds = mesh.bounds();
  c.has_file_normals = mesh.has_file_normals();
  c.has_texcoords = mesh.has_texcoords();
  c.read_notes = mesh.read_notes;

  for (size_t f = 0; f < mesh.face_count(); ++f) {
    // As triangulate cuts it (the fuzzer found a concave face whose
    // collinear corners it drops: 12 counted, fewer traced).
    c.triangles += face_triangle_count(mesh, f);
    if (mesh.face_size(f) > 3) ++c.non_triangle_faces;
  }
  std::atomic<size_t> degenerate{0};
  auto count_degenerate = [&](size_t f, const Vec3d& area_normal) {
    if (is_degenerate(mesh, f, area_normal)) ++degenerate;
  };
  std::vector<Vec3f> normals = normals_from_sums(mesh, angle_weighted_normal_sums(mesh, count_degenerate),
                                                 &c.vertices_without_normal, &c.file_normals_replaced);
  c.degenerate_faces = degenerate;

  // Edges from each vertex's sorted far ends: a run of equal ends is the
  // number of faces on that edge; each edge is counted, and its ends united,
  // at its lower vertex. (Integer counts summed over parallel chunks: the
  // same whatever the split.) The distinct ends are the vertex's one-ring,
  // counted for rings_out.
  VertexCorners corners(mesh);
  VertexRings rings;
  if (rings_out) rings.offsets.assign(mesh.vertex_count() + 1, 0);
  ConcurrentUnionFind parts(mesh.vertex_count());
  std::atomic<size_t> boundary{0}, non_manifold{0};
  parallel_for(mesh.vertex_count(), 2048, [&](size_t begin, size_t end) {
    size_t chunk_boundary = 0, chunk_non_manifold = 0;
    std::vector<uint32_t> ends;
    for (size_t v = begin; v < end; ++v) {
      corners.edge_ends(v, ends);
      if (rings_out) rings.offsets[v + 1] = uint32_t(count_distinct(ends));
      for (size_t i = std::upper_bound(ends.begin(), ends.end(), uint32_t(v)) - ends.begin(); i < ends.size();) {
        size_t j = i + 1;
        while (j < ends.size() && ends[j] == ends[i]) ++j;
        if (j - i == 1) ++chunk_boundary;
        if (j - i > 2) ++chunk_non_manifold;
        parts.unite(uint32_t(v), ends[i]);
        i = j;
      }
    }
    boundary += chunk_boundary;
    non_manifold += chunk_non_manifold;
  });
  c.boundary_edges = boundary;
  c.non_manifold_edges = non_manifold;
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    if (corners.count(v) == 0)
      ++c.unreferenced_vertices;
    else if (parts.is_root(uint32_t(v)))
      ++c.components;
  }
  if (rings_out) {
    fill_vertex_rings(corners, rings);
    *rings_out = std::move(rings);
  }

  c.duplicate_vertices = count_duplicate_positions(mesh.positions);

  // An unreferenced vertex has no surface, so it is counted as such, not twice.
  size_t unreferenced_without = 0;
  if (!mesh.has_file_normals())
    unreferenced_without = c.unreferenced_vertices;
  c.vertices_without_normal -= std::min(c.vertices_without_normal, unreferenced_without);
  if (normals_out) *normals_out = std::move(normals);
  return c;
}

}  // namespace aobox
