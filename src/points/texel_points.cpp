#include "points/texel_points.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include "core/error.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "tracing/ray_offset.h"

namespace aobox {

const char* to_string(TexelNormals normals) { return normals == TexelNormals::smooth ? "smooth" : "face"; }

namespace {

struct P2 {
  double x = 0, y = 0;
};
P2 operator-(P2 a, P2 b) { return {a.x - b.x, a.y - b.y}; }
double cross2(P2 a, P2 b) { return a.x * b.y - a.y * b.x; }
double dot2(P2 a, P2 b) { return a.x * b.x + a.y * b.y; }

// A triangle of the triangulation with its corners in texel space.
struct UvTriangle {
  std::array<P2, 3> p;
  std::array<uint32_t, 3> corner{};  // face corners (index into face_vertices)
  bool usable = false;
  double area = 0;  // signed, texel^2
};

// Barycentrics of q in triangle t (sum 1).
std::array<double, 3> barycentric(const UvTriangle& t, P2 q) {
  double a = t.area;
  double w0 = cross2(t.p[1] - q, t.p[2] - q) / a;
  double w1 = cross2(t.p[2] - q, t.p[0] - q) / a;
  return {w0, w1, 1.0 - w0 - w1};
}

// Nearest point of triangle t to q, as barycentrics, and its squared distance.
double nearest_on_triangle(const UvTriangle& t, P2 q, std::array<double, 3>& w) {
  w = barycentric(t, q);
  if (w[0] >= 0 && w[1] >= 0 && w[2] >= 0) return 0.0;
  double best = INFINITY;
  for (int i = 0; i < 3; ++i) {
    int j = (i + 1) % 3;
    P2 e = t.p[j] - t.p[i];
    double len2 = dot2(e, e);
    double s = len2 > 0 ? std::clamp(dot2(q - t.p[i], e) / len2, 0.0, 1.0) : 0.0;
    P2 c{t.p[i].x + s * e.x, t.p[i].y + s * e.y};
    double d2 = dot2(q - c, q - c);
    if (d2 < best) {
      best = d2;
      w = {0, 0, 0};
      w[i] = 1.0 - s;
      w[j] = s;
    }
  }
  return best;
}

// Does the closed texel square [x, x+1] x [y, y+1] overlap triangle t with
// positive area? Separating axes: the two box axes (by the caller's bounding
// box) and the three edge normals.
bool touches_texel(const UvTriangle& t, int x, int y) {
  for (int i = 0; i < 3; ++i) {
    P2 a = t.p[i], b = t.p[(i + 1) % 3], c = t.p[(i + 2) % 3];
    P2 n{-(b.y - a.y), b.x - a.x};  // perpendicular of the edge
    double edge = dot2(n, a), opposite = dot2(n, c);
    double lo = std::min(edge, opposite), hi = std::max(edge, opposite);
    double box_lo = INFINITY, box_hi = -INFINITY;
    for (int k = 0; k < 4; ++k) {
      P2 q{double(x + (k & 1)), double(y + (k >> 1))};
      double d = dot2(n, q);
      box_lo = std::min(box_lo, d);
      box_hi = std::max(box_hi, d);
    }
    if (box_hi <= lo || box_lo >= hi) return false;
  }
  return true;
}

struct UnionFind {
  std::vector<uint32_t> parent;
  explicit UnionFind(size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0u); }
  uint32_t find(uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  }
  void unite(uint32_t a, uint32_t b) {
    a = find(a), b = find(b);
    if (a != b) parent[std::max(a, b)] = std::min(a, b);
  }
};

// Vertices at exactly the same position get one id, so unwelded soups
// (cellar.obj) still have shared edges.
std::vector<uint32_t> weld_by_position(const Mesh& mesh) {
  std::vector<uint32_t> order(mesh.vertex_count());
  std::iota(order.begin(), order.end(), 0u);
  auto key = [&](uint32_t v) {
    const Vec3d& p = mesh.positions[v];
    return std::array<double, 3>{p.x, p.y, p.z};
  };
  std::sort(order.begin(), order.end(), [&](uint32_t a, uint32_t b) { return key(a) < key(b); });
  std::vector<uint32_t> id(mesh.vertex_count());
  for (size_t i = 0; i < order.size(); ++i)
    id[order[i]] = (i > 0 && key(order[i]) == key(order[i - 1])) ? id[order[i - 1]] : order[i];
  return id;
}

// The one orientation rule of this file: a triangle's front is the side its
// vertex normals point to (their sum); with no vertex normals, its winding's.
// A ray that hits a triangle moving along its front normal hit its back.
Vec3d orient_by_vertex_normals(Vec3d winding_normal, Vec3d vertex_normal_sum) {
  return dot(winding_normal, vertex_normal_sum) < 0 ? -winding_normal : winding_normal;
}
bool hits_back_face(Vec3f direction, Vec3f front_normal) { return dot(direction, front_normal) > 0; }

// Oriented unit normal of every triangle (zero for a triangle of zero area).
std::vector<Vec3f> oriented_triangle_normals(const Mesh& mesh, const Triangulation& tri,
                                             const std::vector<Vec3f>& vertex_normals) {
  std::vector<Vec3f> out(tri.triangles.size());
  for (size_t t = 0; t < tri.triangles.size(); ++t) {
    const auto& v = tri.triangles[t];
    Vec3d n = cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]);
    Vec3d s = Vec3d(vertex_normals[v[0]]) + Vec3d(vertex_normals[v[1]]) + Vec3d(vertex_normals[v[2]]);
    out[t] = Vec3f(normalize_or_zero(orient_by_vertex_normals(n, s)));
  }
  return out;
}

// UV corners outside [0, 1]^2.
size_t count_corners_outside_unit(const Mesh& mesh) {
  size_t outside = 0;
  for (size_t c = 0; c < mesh.corner_texcoord.size(); ++c) {
    int32_t t = mesh.corner_texcoord[c];
    if (t < 0) continue;
    const Vec2f& uv = mesh.texcoords[size_t(t)];
    if (!(uv.u >= 0 && uv.u <= 1 && uv.v >= 0 && uv.v <= 1)) ++outside;
  }
  return outside;
}

// Every triangle in texel space, its UVs read through its source corners.
// Counts the triangles without UVs and of zero UV area (not usable).
std::vector<UvTriangle> uv_triangles(const Mesh& mesh, const Triangulation& tri, int W, int H, TexelStats& st) {
  std::vector<UvTriangle> uvt(tri.triangles.size());
  for (size_t t = 0; t < uvt.size(); ++t) {
    UvTriangle& u = uvt[t];
    u.corner = tri.source_corners[t];
    bool ok = true;
    for (int i = 0; i < 3; ++i) {
      int32_t tc = mesh.corner_texcoord[u.corner[i]];
      if (tc < 0) {
        ok = false;
        break;
      }
      const Vec2f& uv = mesh.texcoords[size_t(tc)];
      u.p[i] = {double(uv.u) * W, (1.0 - double(uv.v)) * H};
    }
    if (!ok) {
      ++st.triangles_without_uv;
      continue;
    }
    u.area = cross2(u.p[1] - u.p[0], u.p[2] - u.p[0]);
    // Below 1e-12 texel^2 the barycentrics lose all their digits.
    if (!(std::fabs(u.area) > 1e-12)) {
      ++st.triangles_degenerate_uv;
      continue;
    }
    u.usable = true;
  }
  return uvt;
}

// World units per texel of every usable triangle (0 for the others).
std::vector<float> texel_footprints(const Mesh& mesh, const Triangulation& tri, const std::vector<UvTriangle>& uvt) {
  std::vector<float> footprint(uvt.size(), 0.0f);
  for (size_t t = 0; t < uvt.size(); ++t) {
    if (!uvt[t].usable) continue;
    const auto& v = tri.triangles[t];
    double world_area =
        0.5 * length(cross(mesh.positions[v[1]] - mesh.positions[v[0]], mesh.positions[v[2]] - mesh.positions[v[0]]));
    footprint[t] = float(std::sqrt(world_area / (0.5 * std::fabs(uvt[t].area))));
  }
  return footprint;
}

// A mesh edge (welded ends wa, wb) whose sides ta and tb have different UVs.
struct Seam {
  uint32_t ta, tb, wa, wb;
};

struct Charts {
  std::vector<uint32_t> chart_of;  // per triangle: chart id in first-triangle order, UINT32_MAX when unusable
  std::vector<Seam> seams;
};

// The UV coordinate and the texel-space point of triangle t at its corner
// of welded vertex `welded`.
Vec2f uv_at(const Mesh& mesh, const Triangulation& tri, const std::vector<UvTriangle>& uvt,
            const std::vector<uint32_t>& weld, uint32_t t, uint32_t welded) {
  for (int i = 0; i < 3; ++i)
    if (weld[tri.triangles[t][i]] == welded) return mesh.texcoords[size_t(mesh.corner_texcoord[uvt[t].corner[i]])];
  return Vec2f{NAN, NAN};
}
P2 point_at(const Triangulation& tri, const std::vector<UvTriangle>& uvt, const std::vector<uint32_t>& weld, uint32_t t,
            uint32_t welded) {
  for (int i = 0; i < 3; ++i)
    if (weld[tri.triangles[t][i]] == welded) return uvt[t].p[i];
  return P2{};
}

// Charts: usable triangles sharing a mesh edge (welded by position) with the
// same UVs at both ends. Edges with different UVs are seams. Sets st.charts
// and st.seam_edges.
Charts find_charts(const Mesh& mesh, const Triangulation& tri, const std::vector<UvTriangle>& uvt,
                   const std::vector<uint32_t>& weld, TexelStats& st) {
  const size_t T = uvt.size();
  struct EdgeSide {
    uint64_t key;
    uint32_t triangle;
    uint8_t edge;
  };
  std::vector<EdgeSide> sides;
  sides.reserve(3 * T);
  for (size_t t = 0; t < T; ++t) {
    if (!uvt[t].usable) continue;
    for (int i = 0; i < 3; ++i) {
      uint32_t a = weld[tri.triangles[t][i]], b = weld[tri.triangles[t][(i + 1) % 3]];
      if (a == b) continue;
      sides.push_back({(uint64_t(std::min(a, b)) << 32) | std::max(a, b), uint32_t(t), uint8_t(i)});
    }
  }
  std::sort(sides.begin(), sides.end(), [](const EdgeSide& a, const EdgeSide& b) {
    return a.key != b.key ? a.key < b.key : a.triangle < b.triangle;
  });
  UnionFind charts(T);
  Charts out;
  for (size_t i = 0; i < sides.size();) {
    size_t j = i;
    while (j < sides.size() && sides[j].key == sides[i].key) ++j;
    uint32_t wa = uint32_t(sides[i].key >> 32), wb = uint32_t(sides[i].key & 0xffffffffu);
    for (size_t a = i; a < j; ++a)
      for (size_t b = a + 1; b < j; ++b) {
        uint32_t ta = sides[a].triangle, tb = sides[b].triangle;
        Vec2f a0 = uv_at(mesh, tri, uvt, weld, ta, wa), a1 = uv_at(mesh, tri, uvt, weld, ta, wb);
        Vec2f b0 = uv_at(mesh, tri, uvt, weld, tb, wa), b1 = uv_at(mesh, tri, uvt, weld, tb, wb);
        if (a0.u == b0.u && a0.v == b0.v && a1.u == b1.u && a1.v == b1.v)
          charts.unite(ta, tb);
        else
          out.seams.push_back({ta, tb, wa, wb});
      }
    i = j;
  }
  out.chart_of.assign(T, UINT32_MAX);
  std::vector<uint32_t> root_id(T, UINT32_MAX);
  for (size_t t = 0; t < T; ++t) {
    if (!uvt[t].usable) continue;
    uint32_t r = charts.find(uint32_t(t));
    if (root_id[r] == UINT32_MAX) root_id[r] = uint32_t(st.charts++);
    out.chart_of[t] = root_id[r];
  }
  st.seam_edges = out.seams.size();
  return out;
}

// Conservative rasterisation: the (texel, triangle) pairs of every texel a
// usable triangle touches, as (texel << 32 | triangle), sorted.
std::vector<uint64_t> rasterise_triangles(const std::vector<UvTriangle>& uvt, int W, int H) {
  std::vector<uint64_t> pairs;
  for (size_t t = 0; t < uvt.size(); ++t) {
    const UvTriangle& u = uvt[t];
    if (!u.usable) continue;
    double x_lo = std::min({u.p[0].x, u.p[1].x, u.p[2].x}), x_hi = std::max({u.p[0].x, u.p[1].x, u.p[2].x});
    double y_lo = std::min({u.p[0].y, u.p[1].y, u.p[2].y}), y_hi = std::max({u.p[0].y, u.p[1].y, u.p[2].y});
    int x0 = std::max(0, int(std::floor(x_lo))), x1 = std::min(W - 1, int(std::ceil(x_hi)) - 1);
    int y0 = std::max(0, int(std::floor(y_lo))), y1 = std::min(H - 1, int(std::ceil(y_hi)) - 1);
    x1 = std::max(x1, std::min(W - 1, x0));
    y1 = std::max(y1, std::min(H - 1, y0));
    if (x_hi < 0 || y_hi < 0 || x_lo > W || y_lo > H) continue;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        if (touches_texel(u, x, y)) pairs.push_back((uint64_t(uint32_t(y * W + x)) << 32) | uint64_t(t));
  }
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

// The covered texels (ascending) into out.texels, out.slot and
// stats.covered_texels; returns the groups: covered texel g owns the pairs
// group[g] .. group[g + 1] - 1.
std::vector<size_t> group_pairs_by_texel(const std::vector<uint64_t>& pairs, TexelPoints& out) {
  std::vector<size_t> group{0};
  for (size_t i = 0; i < pairs.size(); ++i) {
    out.texels.push_back(uint32_t(pairs[i] >> 32));
    size_t j = i;
    while (j + 1 < pairs.size() && (pairs[j + 1] >> 32) == (pairs[i] >> 32)) ++j;
    group.push_back(j + 1);
    i = j;
  }
  out.stats.covered_texels = out.texels.size();
  out.slot.assign(size_t(out.width) * size_t(out.height), -1);
  for (size_t i = 0; i < out.texels.size(); ++i) out.slot[out.texels[i]] = int32_t(i);
  return group;
}

// The touching triangles of one covered texel: pairs[begin .. end).
struct TexelPairs {
  const std::vector<uint64_t>& pairs;
  size_t begin, end;
  uint32_t triangle(size_t k) const { return uint32_t(pairs[k] & 0xffffffffu); }
};

// The touching triangle nearest q (the first that covers it wins), with the
// barycentrics `w` of the nearest point; `covered` says whether it covers q.
uint32_t nearest_triangle(const std::vector<UvTriangle>& uvt, const TexelPairs& touching, P2 q,
                          std::array<double, 3>& w, bool* covered) {
  uint32_t best = UINT32_MAX;
  double best_d2 = INFINITY;
  for (size_t k = touching.begin; k < touching.end; ++k) {
    uint32_t t = touching.triangle(k);
    std::array<double, 3> wt;
    double d2 = nearest_on_triangle(uvt[t], q, wt);
    if (d2 < best_d2) {
      best_d2 = d2, best = t, w = wt;
      if (d2 == 0) break;
    }
  }
  if (covered) *covered = best_d2 == 0;
  return best;
}

// Overlap: the centre strictly inside touching triangles of two different charts.
bool covered_by_two_charts(const std::vector<UvTriangle>& uvt, const std::vector<uint32_t>& chart_of,
                           const TexelPairs& touching, P2 centre) {
  uint32_t first_chart = UINT32_MAX;
  for (size_t k = touching.begin; k < touching.end; ++k) {
    uint32_t t = touching.triangle(k);
    std::array<double, 3> b = barycentric(uvt[t], centre);
    // 1e-9: a centre on the shared border of two abutting charts is not an overlap.
    if (!(b[0] > 1e-9 && b[1] > 1e-9 && b[2] > 1e-9)) continue;
    if (first_chart == UINT32_MAX)
      first_chart = chart_of[t];
    else if (chart_of[t] != first_chart)
      return true;
  }
  return false;
}

// What a sample point needs of the mesh, read-only.
struct SampleSurface {
  const Mesh& mesh;
  const Triangulation& tri;
  const std::vector<Vec3f>& vertex_normals;
  const std::vector<Vec3f>& face_normal;  // oriented, per triangle
  const std::vector<float>& footprint;    // world units per texel, per triangle
  const SceneFrame& frame;
  TexelNormals normals;
};

// Sample s at barycentrics w of triangle t: its point (nudged into the
// triangle, in the scene's local frame), normal and spacing.
void place_sample(const SampleSurface& surf, uint32_t t, const std::array<double, 3>& w, size_t s, SamplePoints& pts) {
  const Mesh& mesh = surf.mesh;
  const auto& v = surf.tri.triangles[t];
  Vec3d p = mesh.positions[v[0]] * w[0] + mesh.positions[v[1]] * w[1] + mesh.positions[v[2]] * w[2];
  Vec3f n = surf.face_normal[t];
  if (surf.normals == TexelNormals::smooth) {
    const std::vector<Vec3f>& vn = surf.vertex_normals;
    Vec3f sm = normalize_or_zero(vn[v[0]] * float(w[0]) + vn[v[1]] * float(w[1]) + vn[v[2]] * float(w[2]));
    if (sm != Vec3f{}) n = sm;
  }
  // A point on an edge or corner lies on the planes of the neighbouring
  // faces too, and rays leaving it hit them at t = 0 (an inner edge of a
  // room would read 0, not 0.5). Move it into its triangle, towards the
  // centroid, by 4 ray offsets (docs/accessibility.md §3) or 1/1000 of
  // a texel, whichever is more: far below what a texel resolves.
  Vec3d centroid = (mesh.positions[v[0]] + mesh.positions[v[1]] + mesh.positions[v[2]]) / 3.0;
  Vec3d to_centre = centroid - p;
  double room = length(to_centre);
  double nudge = std::max(4.0 * double(ray_offset_distance(surf.frame.to_local(p), surf.frame.radius)),
                          1e-3 * double(surf.footprint[t]));
  if (room > 0) p += to_centre * (std::min(nudge, 0.5 * room) / room);
  pts.position[s] = surf.frame.to_local(p);
  pts.normal[s] = n;
  pts.spacing[s] = surf.footprint[t];
}

// Per covered texel: the centre's triangle (chart, overlap) and every
// sample. Fills out.chart, out.sample_triangle, out.points' positions,
// normals and spacings, and the centre-outside and overlap counts.
void place_samples(const SampleSurface& surf, const std::vector<UvTriangle>& uvt, const std::vector<uint32_t>& chart_of,
                   const std::vector<uint64_t>& pairs, const std::vector<size_t>& group, TexelPoints& out) {
  const int W = out.width, S = out.supersample;
  const size_t N = out.texels.size(), K = out.samples_per_texel();
  out.chart.assign(N, 0);
  out.sample_triangle.assign(N * K, 0);
  SamplePoints& pts = out.points;
  pts.position.assign(N * K, Vec3f{});
  pts.normal.assign(N * K, Vec3f{});
  pts.spacing.assign(N * K, 0.0f);
  std::vector<uint8_t> centre_outside(N, 0), overlapping(N, 0);
  parallel_for(N, 256, [&](size_t begin, size_t end) {
    for (size_t g = begin; g < end; ++g) {
      const TexelPairs touching{pairs, group[g], group[g + 1]};
      uint32_t texel = out.texels[g];
      int x = int(texel % uint32_t(W)), y = int(texel / uint32_t(W));
      P2 centre{x + 0.5, y + 0.5};
      std::array<double, 3> w{1.0, 0.0, 0.0};
      bool covered = false;
      uint32_t t = nearest_triangle(uvt, touching, centre, w, &covered);
      out.chart[g] = chart_of[t];
      centre_outside[g] = !covered;
      overlapping[g] = covered_by_two_charts(uvt, chart_of, touching, centre);
      for (int sy = 0; sy < S; ++sy)
        for (int sx = 0; sx < S; ++sx) {
          size_t s = g * K + size_t(sy * S + sx);
          P2 q{x + (sx + 0.5) / S, y + (sy + 0.5) / S};
          uint32_t ts = S == 1 ? t : nearest_triangle(uvt, touching, q, w, nullptr);
          place_sample(surf, ts, w, s, pts);
          out.sample_triangle[s] = ts;
        }
    }
  });
  for (size_t g = 0; g < N; ++g) {
    out.stats.centre_outside_texels += centre_outside[g];
    out.stats.overlapping_texels += overlapping[g];
  }
}

// The covered texel at texel-space point q of triangle t, or -1: q nudged
// 1e-3 texels towards the triangle's centroid, so a point on a texel border
// picks the texel on the triangle's side.
int32_t texel_near(const TexelPoints& out, const UvTriangle& u, P2 q) {
  P2 c{(u.p[0].x + u.p[1].x + u.p[2].x) / 3, (u.p[0].y + u.p[1].y + u.p[2].y) / 3};
  P2 d = c - q;
  double len = std::sqrt(dot2(d, d));
  if (len > 0) q = {q.x + 1e-3 * d.x / len, q.y + 1e-3 * d.y / len};
  int x = int(std::floor(q.x)), y = int(std::floor(q.y));
  if (x < 0 || y < 0 || x >= out.width || y >= out.height) return -1;
  return out.slot[size_t(y) * size_t(out.width) + size_t(x)];
}

// Texel neighbourhood, as (texel << 32 | neighbour), sorted and unique:
// 8-adjacent texels of the same chart, and texel pairs across seams (both
// directions; counted in stats.seam_links).
std::vector<uint64_t> texel_links(const Triangulation& tri, const std::vector<UvTriangle>& uvt,
                                  const std::vector<uint32_t>& weld, const std::vector<Seam>& seams, TexelPoints& out) {
  const int W = out.width, H = out.height;
  std::vector<uint64_t> links;
  for (size_t g = 0; g < out.texels.size(); ++g) {
    int x = int(out.texels[g] % uint32_t(W)), y = int(out.texels[g] / uint32_t(W));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        if ((!dx && !dy) || x + dx < 0 || y + dy < 0 || x + dx >= W || y + dy >= H) continue;
        int32_t h = out.slot[size_t(y + dy) * size_t(W) + size_t(x + dx)];
        if (h >= 0 && out.chart[size_t(h)] == out.chart[g]) links.push_back((uint64_t(g) << 32) | uint32_t(h));
      }
  }
  size_t seam_links_before = links.size();
  for (const Seam& s : seams) {
    P2 a0 = point_at(tri, uvt, weld, s.ta, s.wa), a1 = point_at(tri, uvt, weld, s.ta, s.wb);
    P2 b0 = point_at(tri, uvt, weld, s.tb, s.wa), b1 = point_at(tri, uvt, weld, s.tb, s.wb);
    double len = std::max(std::sqrt(dot2(a1 - a0, a1 - a0)), std::sqrt(dot2(b1 - b0, b1 - b0)));
    int steps = int(std::ceil(2.0 * len)) + 1;  // two steps per texel: no texel along the edge is skipped
    for (int i = 0; i <= steps; ++i) {
      double f = double(i) / steps;
      int32_t ga = texel_near(out, uvt[s.ta], {a0.x + f * (a1.x - a0.x), a0.y + f * (a1.y - a0.y)});
      int32_t gb = texel_near(out, uvt[s.tb], {b0.x + f * (b1.x - b0.x), b0.y + f * (b1.y - b0.y)});
      if (ga < 0 || gb < 0 || ga == gb) continue;
      links.push_back((uint64_t(uint32_t(ga)) << 32) | uint32_t(gb));
      links.push_back((uint64_t(uint32_t(gb)) << 32) | uint32_t(ga));
    }
  }
  // The adjacent links are already sorted and unique (texels ascending, their
  // slots too, neighbours visited row by row): only the seam links are
  // sorted, then merged in (a full sort was 5% of a 2048^2 house bake).
  auto seam_begin = links.begin() + long(seam_links_before);
  std::sort(seam_begin, links.end());
  links.erase(std::unique(seam_begin, links.end()), links.end());
  out.stats.seam_links = (links.size() - seam_links_before) / 2;
  std::inplace_merge(links.begin(), links.begin() + long(seam_links_before), links.end());
  links.erase(std::unique(links.begin(), links.end()), links.end());
  return links;
}

// Sample neighbourhood (CSR) of texel_links: the texel's other samples, and
// the same sub-sample of each linked texel.
void link_samples(const std::vector<uint64_t>& links, size_t N, size_t K, SamplePoints& pts) {
  std::vector<uint32_t> texel_offsets(N + 1, 0);
  for (uint64_t l : links) ++texel_offsets[(l >> 32) + 1];
  for (size_t g = 0; g < N; ++g) texel_offsets[g + 1] += texel_offsets[g];
  pts.neighbor_offsets.assign(N * K + 1, 0);
  pts.neighbors.clear();
  pts.neighbors.reserve(N * K * (K - 1) + links.size() * K);
  for (size_t g = 0; g < N; ++g)
    for (size_t k = 0; k < K; ++k) {
      for (size_t k2 = 0; k2 < K; ++k2)
        if (k2 != k) pts.neighbors.push_back(uint32_t(g * K + k2));
      for (uint32_t l = texel_offsets[g]; l < texel_offsets[g + 1]; ++l)
        pts.neighbors.push_back(uint32_t((links[l] & 0xffffffffu) * K + k));
      pts.neighbor_offsets[g * K + k + 1] = uint32_t(pts.neighbors.size());
    }
}

}  // namespace

TexelPoints texel_points(const Mesh& mesh, const Triangulation& tri, const std::vector<Vec3f>& vertex_normals,
                         const SceneFrame& frame, const TexelOptions& options) {
  if (!mesh.has_texcoords())
    throw Error(ErrorCode::invalid_input,
                "the mesh has no texture coordinates (UVs) to lay out a lightmap: add --unwrap to make a lightmap "
                "layout automatically");
  if (options.width <= 0 || options.height <= 0 || options.supersample <= 0)
    throw Error(ErrorCode::internal, "texel_points: bad resolution or supersample");
  if (tri.source_corners.size() != tri.triangles.size())
    throw Error(ErrorCode::internal, "texel_points: the triangulation has no source corners");

  // The steps in order: triangles in texel space (UVs through the source
  // corners), their normals and footprints, charts and seams, the covered
  // texels, a point per sample, then the texel and sample neighbourhoods.
  TexelPoints out;
  out.width = options.width, out.height = options.height, out.supersample = options.supersample;
  out.stats.corners_outside_unit = count_corners_outside_unit(mesh);

  std::vector<UvTriangle> uvt = uv_triangles(mesh, tri, out.width, out.height, out.stats);
  out.triangle_normal = oriented_triangle_normals(mesh, tri, vertex_normals);
  std::vector<float> footprint = texel_footprints(mesh, tri, uvt);
  std::vector<uint32_t> weld = weld_by_position(mesh);
  Charts charts = find_charts(mesh, tri, uvt, weld, out.stats);

  std::vector<uint64_t> pairs = rasterise_triangles(uvt, out.width, out.height);
  std::vector<size_t> group = group_pairs_by_texel(pairs, out);
  const SampleSurface surface{mesh, tri, vertex_normals, out.triangle_normal, footprint, frame, options.normals};
  place_samples(surface, uvt, charts.chart_of, pairs, group, out);

  std::vector<uint64_t> links = texel_links(tri, uvt, weld, charts.seams, out);
  link_samples(links, out.texels.size(), out.samples_per_texel(), out.points);
  return out;
}

namespace {

// One tested sample's progress: rays traced, and how many met a back face.
struct InsideTally {
  uint16_t done = 0, back = 0;
};

// The rays a sample's test still needs in its next chunk, each no larger
// than what could settle the answer: the first half (a sample whose first
// half hits no back face can no longer have more than half of all its rays
// hit one, so it is outside), then as many as it still needs to be inside.
// A sample inside geometry, whose every ray hits a back face, is settled
// after half + 1 rays instead of all of them. 0 once settled: the answer is
// the one all rays would give.
size_t next_chunk(const InsideTally& tally, size_t rays) {
  const size_t majority = rays / 2 + 1, done = tally.done, back = tally.back;
  if (back >= majority || back + (rays - done) < majority) return 0;
  return done == 0 ? std::max<size_t>(rays / 2, 1) : std::min(rays - done, majority - back);
}

// The test's rays from a sample: `rays` cosine-distributed directions (one
// Hammersley set, the same for every sample) over its normal, unbounded.
void inside_test_rays(const TracedScene& scene, Vec3f p, Vec3f n, size_t first, size_t count, size_t rays,
                      std::vector<Ray>& out) {
  Vec3f tx, ty;
  orthonormal_basis(n, tx, ty);
  const Vec3f origin = offset_ray_origin(p, n, scene.frame().radius);
  for (size_t r = first; r < first + count; ++r) {
    float u, v;
    rotated_hammersley(uint32_t(r), uint32_t(rays), 0.5f, 0.5f, u, v);
    const Vec3f d = cosine_hemisphere(u, v);
    out.push_back(Ray{origin, 0.0f, tx * d.x + ty * d.y + n * d.z, INFINITY});
  }
}

// Samples whose inside tests are traced together.
constexpr size_t kInsideGroup = 32;

// The inside test of samples[begin, end): rounds of chunks, every unsettled
// sample's next chunk traced together, so Embree's 16-ray packets hold the
// rays of several samples instead of one sample's 8 or 1.
void test_samples_inside(const TracedScene& scene, const SamplePoints& points, const std::vector<Vec3f>& front,
                         const std::vector<uint32_t>& samples, size_t begin, size_t end, size_t rays,
                         std::vector<InsideTally>& tally) {
  std::vector<Ray> batch;
  std::vector<size_t> owner;
  std::vector<float> t_hit;
  std::vector<uint32_t> hit;
  for (;;) {
    batch.clear();
    owner.clear();
    for (size_t i = begin; i < end; ++i) {
      const Vec3f n = points.normal[samples[i]];
      const size_t chunk = n == Vec3f{} ? 0 : next_chunk(tally[i], rays);
      if (chunk == 0) continue;
      inside_test_rays(scene, points.position[samples[i]], n, tally[i].done, chunk, rays, batch);
      owner.insert(owner.end(), chunk, i);
    }
    if (batch.empty()) return;
    t_hit.resize(batch.size());
    hit.resize(batch.size());
    scene.intersect(batch.data(), batch.size(), t_hit.data(), hit.data());
    for (size_t k = 0; k < batch.size(); ++k) {
      InsideTally& t = tally[owner[k]];
      ++t.done;
      if (hit[k] != UINT32_MAX && hits_back_face(batch[k].direction, front[hit[k]])) ++t.back;
    }
  }
}

}  // namespace

std::vector<uint8_t> samples_inside(const TracedScene& scene, const SamplePoints& points,
                                    const std::vector<Vec3f>& triangle_normal, const std::vector<uint32_t>& samples,
                                    int rays, std::vector<uint16_t>& traced) {
  if (rays > 65535) throw Error(ErrorCode::internal, "inside test: more than 65535 rays per texel");
  const size_t N = samples.size(), R = size_t(std::max(rays, 0));
  std::vector<InsideTally> tally(N);
  // Fixed groups, whatever the threads' chunks: which rays share a packet
  // changes a nearest hit in its last bits (Embree's lanes), and so, at
  // the rim of a wall, a sample's answer; the groups keep it deterministic.
  const size_t groups = (N + kInsideGroup - 1) / kInsideGroup;
  parallel_for(groups, 1, [&](size_t begin, size_t end) {
    enable_fast_float_mode();
    for (size_t g = begin; g < end; ++g)
      test_samples_inside(scene, points, triangle_normal, samples, g * kInsideGroup,
                          std::min(N, (g + 1) * kInsideGroup), R, tally);
  });
  std::vector<uint8_t> inside(N, 0);
  traced.assign(N, 0);
  for (size_t i = 0; i < N; ++i) {
    traced[i] = tally[i].done;
    inside[i] = R > 0 && tally[i].back >= R / 2 + 1;
  }
  return inside;
}

std::vector<uint8_t> mark_texels_inside(const TracedScene& scene, TexelPoints& tp, int rays,
                                        std::vector<uint16_t>* rays_per_texel) {
  const size_t N = tp.texels.size(), K = tp.samples_per_texel();
  std::vector<uint32_t> centre(N);  // the sample nearest each texel's centre
  for (size_t g = 0; g < N; ++g) centre[g] = uint32_t(g * K + K / 2);
  std::vector<uint16_t> traced;
  std::vector<uint8_t> inside = samples_inside(scene, tp.points, tp.triangle_normal, centre, rays, traced);
  tp.stats.inside_texels = size_t(std::count(inside.begin(), inside.end(), uint8_t(1)));
  tp.stats.inside_rays_traced = 0;
  for (uint16_t r : traced) tp.stats.inside_rays_traced += r;
  if (rays_per_texel) *rays_per_texel = std::move(traced);
  return inside;
}

SamplePoints subset_points(const SamplePoints& points, const std::vector<uint32_t>& keep) {
  SamplePoints out;
  std::vector<int64_t> new_index(points.size(), -1);
  for (size_t i = 0; i < keep.size(); ++i) new_index[keep[i]] = int64_t(i);
  out.position.reserve(keep.size());
  for (uint32_t i : keep) {
    out.position.push_back(points.position[i]);
    out.normal.push_back(points.normal[i]);
    out.spacing.push_back(points.spacing[i]);
    for (uint32_t k = points.neighbor_offsets[i]; k < points.neighbor_offsets[i + 1]; ++k)
      if (new_index[points.neighbors[k]] >= 0) out.neighbors.push_back(uint32_t(new_index[points.neighbors[k]]));
    out.neighbor_offsets.push_back(uint32_t(out.neighbors.size()));
  }
  return out;
}

}  // namespace aobox
