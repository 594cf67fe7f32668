#include "mesh/mesh.h"

#include <array>
#include <vector>

namespace aobox {

void Mesh::add_face(const std::vector<uint32_t>& vertices) {
  face_vertices.insert(face_vertices.end(), vertices.begin(), vertices.end());
  face_offsets.push_back(uint32_t(face_vertices.size()));
}

Box3d Mesh::bounds() const {
  Box3d box;
  for (const Vec3d& p : positions) box.extend(p);
  return box;
}

namespace {

// Up to this many corners a concave polygon is ear-clipped (each ear test
// scans the ring: cubic at worst, under 0.1 s at 256); a larger one keeps its
// fan.
constexpr uint32_t kMaxEarClippedCorners = 256;

struct P2d {
  double x, y;
};
double turn(const P2d& a, const P2d& b, const P2d& c) { return (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y); }

// The polygon's corners in the plane across its Newell normal's largest axis,
// turned so that the polygon runs counter-clockwise there.
std::vector<P2d> planar_corners(const Mesh& mesh, uint32_t begin, uint32_t n) {
  Vec3d normal{0, 0, 0};
  for (uint32_t k = 0; k < n; ++k) {
    const Vec3d& a = mesh.positions[mesh.face_vertices[begin + k]];
    const Vec3d& b = mesh.positions[mesh.face_vertices[begin + (k + 1) % n]];
    normal = normal + Vec3d{(a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y)};
  }
  const Vec3d m = abs(normal);
  const int drop = m.x >= m.y && m.x >= m.z ? 0 : (m.y >= m.z ? 1 : 2);
  const bool flip = normal[drop] < 0;
  std::vector<P2d> out(n);
  for (uint32_t k = 0; k < n; ++k) {
    const Vec3d& p = mesh.positions[mesh.face_vertices[begin + k]];
    P2d q = drop == 0 ? P2d{p.y, p.z} : (drop == 1 ? P2d{p.z, p.x} : P2d{p.x, p.y});
    out[k] = flip ? P2d{q.y, q.x} : q;
  }
  return out;
}

bool is_convex(const std::vector<P2d>& p) {
  const size_t n = p.size();
  for (size_t k = 0; k < n; ++k)
    if (turn(p[k], p[(k + 1) % n], p[(k + 2) % n]) < 0) return false;
  return true;
}

// Whether corner q keeps abc from being an ear: inside the counter-clockwise
// triangle or on its border (a reflex corner on the diagonal ac). A corner at
// the place of a, b or c does not: the bridge to a hole repeats its two ends.
bool blocks_ear(const P2d& a, const P2d& b, const P2d& c, const P2d& q) {
  auto same = [](const P2d& u, const P2d& v) { return u.x == v.x && u.y == v.y; };
  if (same(q, a) || same(q, b) || same(q, c)) return false;
  return turn(a, b, q) >= 0 && turn(b, c, q) >= 0 && turn(c, a, q) >= 0;
}

// The triangle's corners turned to start at the face's earliest (the same
// winding): corners in the face's order, as a fan's are.
std::array<uint32_t, 3> in_face_order(const std::array<uint32_t, 3>& t) {
  if (t[1] < t[0] && t[1] < t[2]) return {t[1], t[2], t[0]};
  if (t[2] < t[0] && t[2] < t[1]) return {t[2], t[0], t[1]};
  return t;
}

// Ear clipping of a counter-clockwise polygon: corner-index triples. Corners
// on a straight line are dropped (their triangle has no area); what remains
// when no ear is found (a self-intersecting polygon) gets a fan.
std::vector<std::array<uint32_t, 3>> clip_ears(const std::vector<P2d>& p) {
  std::vector<uint32_t> ring(p.size());
  for (uint32_t k = 0; k < ring.size(); ++k) ring[k] = k;
  std::vector<std::array<uint32_t, 3>> out;
  auto is_ear = [&](size_t i) {
    const size_t n = ring.size();
    const uint32_t a = ring[(i + n - 1) % n], b = ring[i], c = ring[(i + 1) % n];
    if (turn(p[a], p[b], p[c]) <= 0) return false;
    for (uint32_t q : ring)
      if (blocks_ear(p[a], p[b], p[c], p[q])) return false;
    return true;
  };
  while (ring.size() > 3) {
    const size_t n = ring.size();
    size_t i = 0;
    while (i < n && turn(p[ring[(i + n - 1) % n]], p[ring[i]], p[ring[(i + 1) % n]]) != 0 && !is_ear(i)) ++i;
    if (i == n) break;
    if (turn(p[ring[(i + n - 1) % n]], p[ring[i]], p[ring[(i + 1) % n]]) != 0)
      out.push_back(in_face_order({ring[(i + n - 1) % n], ring[i], ring[(i + 1) % n]}));
    ring.erase(ring.begin() + long(i));
  }
  for (size_t k = 1; k + 1 < ring.size(); ++k) out.push_back({ring[0], ring[k], ring[k + 1]});
  return out;
}

// The polygon's triangles as corner offsets from its first corner: a fan
// when it is convex (or too large to clip), else its ears.
std::vector<std::array<uint32_t, 3>> polygon_triangles(const Mesh& mesh, uint32_t begin, uint32_t n) {
  std::vector<std::array<uint32_t, 3>> fan;
  if (n > 3 && n <= kMaxEarClippedCorners) {
    std::vector<P2d> p = planar_corners(mesh, begin, n);
    if (!is_convex(p)) return clip_ears(p);
  }
  for (uint32_t k = 1; k + 1 < n; ++k) fan.push_back({0, k, k + 1});
  return fan;
}

}  // namespace

size_t face_triangle_count(const Mesh& mesh, size_t f) {
  const uint32_t n = mesh.face_size(f);
  if (n < 3) return 0;
  return n == 3 ? 1 : polygon_triangles(mesh, mesh.face_offsets[f], n).size();
}

Triangulation triangulate(const Mesh& mesh) {
  Triangulation t;
  t.triangles.reserve(mesh.corner_count());
  t.source_face.reserve(mesh.corner_count());
  t.source_corners.reserve(mesh.corner_count());
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    const uint32_t begin = mesh.face_offsets[f];
    for (const auto& local : polygon_triangles(mesh, begin, mesh.face_size(f))) {
      const std::array<uint32_t, 3> corners{begin + local[0], begin + local[1], begin + local[2]};
      t.triangles.push_back(
          {mesh.face_vertices[corners[0]], mesh.face_vertices[corners[1]], mesh.face_vertices[corners[2]]});
      t.source_face.push_back(uint32_t(f));
      t.source_corners.push_back(corners);
    }
  }
  return t;
}

}  // namespace aobox
