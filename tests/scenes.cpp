#include "scenes.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <stdexcept>
#include <unistd.h>

namespace aobox::test {

void add_grid(Mesh& mesh, double x0, double x1, double y0, double y1, double z, int n, bool facing_up) {
  uint32_t base = uint32_t(mesh.vertex_count());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i)
      mesh.positions.push_back({x0 + (x1 - x0) * i / n, y0 + (y1 - y0) * j / n, z});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = base + uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1) + 1, d = a + uint32_t(n + 1);
      if (facing_up)
        mesh.add_face({a, b, c, d});
      else
        mesh.add_face({a, d, c, b});
    }
}

void add_quad(Mesh& mesh, const Vec3d& a, const Vec3d& b, const Vec3d& c, const Vec3d& d) {
  uint32_t base = uint32_t(mesh.vertex_count());
  for (const Vec3d& p : {a, b, c, d}) mesh.positions.push_back(p);
  mesh.add_face({base, base + 1, base + 2, base + 3});
}

Mesh plane(int n) {
  Mesh m;
  add_grid(m, -1, 1, -1, 1, 0, n);
  return m;
}

Mesh sphere(double radius, int subdivisions, bool inward) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  std::vector<Vec3d> v = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0}, {0, -1, t}, {0, 1, t},
                          {0, -1, -t}, {0, 1, -t}, {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  std::vector<std::array<uint32_t, 3>> f = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                            {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                            {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                            {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> mid;
    auto midpoint = [&](uint32_t a, uint32_t b) {
      auto key = std::minmax(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      v.push_back((v[a] + v[b]) * 0.5);
      return mid[key] = uint32_t(v.size() - 1);
    };
    std::vector<std::array<uint32_t, 3>> g;
    for (auto& tri : f) {
      uint32_t ab = midpoint(tri[0], tri[1]), bc = midpoint(tri[1], tri[2]), ca = midpoint(tri[2], tri[0]);
      g.push_back({tri[0], ab, ca});
      g.push_back({tri[1], bc, ab});
      g.push_back({tri[2], ca, bc});
      g.push_back({ab, bc, ca});
    }
    f.swap(g);
  }
  Mesh m;
  for (auto& p : v) m.positions.push_back(normalize_or_zero(p) * radius);
  for (auto& tri : f) {
    if (inward)
      m.add_face({tri[0], tri[2], tri[1]});
    else
      m.add_face({tri[0], tri[1], tri[2]});
  }
  return m;
}

Mesh v_groove(double opening, double size) {
  // Each wall leaves the crease at angle opening/2 from the +z bisector.
  double half = opening / 2;
  Vec3d up_left{0, -std::sin(half) * size, std::cos(half) * size};
  Vec3d up_right{0, std::sin(half) * size, std::cos(half) * size};
  Mesh m;
  Vec3d x{size, 0, 0};
  add_quad(m, Vec3d() - x, Vec3d() + x, up_right + x, up_right - x);
  add_quad(m, Vec3d() + x, Vec3d() - x, up_left - x, up_left + x);
  return m;
}

Mesh parallel_planes(double h, double half_size) {
  Mesh m;
  add_grid(m, -half_size, half_size, -half_size, half_size, 0, 4, true);
  add_grid(m, -half_size, half_size, -half_size, half_size, h, 4, false);
  return m;
}

Mesh floor_and_wall(double size) {
  Mesh m;
  add_quad(m, {0, -size, 0}, {size, -size, 0}, {size, size, 0}, {0, size, 0});
  add_quad(m, {0, -size, 0}, {0, size, 0}, {0, size, size}, {0, -size, size});
  return m;
}

Mesh box(const Vec3d& lo, const Vec3d& hi) {
  Mesh m;
  for (int k = 0; k < 8; ++k) m.positions.push_back({k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z});
  m.add_face({0, 2, 3, 1});  // -z
  m.add_face({4, 5, 7, 6});  // +z
  m.add_face({0, 1, 5, 4});  // -y
  m.add_face({2, 6, 7, 3});  // +y
  m.add_face({0, 4, 6, 2});  // -x
  m.add_face({1, 3, 7, 5});  // +x
  return m;
}

// --- Stiff and extreme cases ------------------------------------------------

Mesh transformed(const Mesh& mesh, double scale, const Vec3d& offset) {
  Mesh m = mesh;
  for (Vec3d& p : m.positions) p = p * scale + offset;
  return m;
}

void append(Mesh& mesh, const Mesh& part) {
  uint32_t base = uint32_t(mesh.vertex_count());
  mesh.positions.insert(mesh.positions.end(), part.positions.begin(), part.positions.end());
  std::vector<uint32_t> face;
  for (size_t f = 0; f < part.face_count(); ++f) {
    face.clear();
    for (uint32_t c = part.face_offsets[f]; c < part.face_offsets[f + 1]; ++c) face.push_back(base + part.face_vertices[c]);
    mesh.add_face(face);
  }
}

namespace {
// Quads over origin + u * us[i] + v * vs[j], facing u x v.
Mesh grid_on(const Vec3d& origin, const Vec3d& u, const Vec3d& v, const std::vector<double>& us,
             const std::vector<double>& vs) {
  Mesh m;
  size_t nu = us.size(), nv = vs.size();
  for (size_t j = 0; j < nv; ++j)
    for (size_t i = 0; i < nu; ++i) m.positions.push_back(origin + u * us[i] + v * vs[j]);
  for (size_t j = 0; j + 1 < nv; ++j)
    for (size_t i = 0; i + 1 < nu; ++i) {
      uint32_t a = uint32_t(j * nu + i), b = a + 1, c = a + uint32_t(nu) + 1, d = a + uint32_t(nu);
      m.add_face({a, b, c, d});
    }
  return m;
}

std::vector<double> linspace(double a, double b, int n) {
  std::vector<double> v;
  for (int i = 0; i <= n; ++i) v.push_back(a + (b - a) * i / n);
  return v;
}

// Reverses the faces from `first` on whose normal points towards `inside`
// (all faces of a convex solid then face outwards).
void orient_away_from(Mesh& m, size_t first, const Vec3d& inside) {
  for (size_t f = first; f < m.face_count(); ++f) {
    uint32_t b = m.face_offsets[f], e = m.face_offsets[f + 1];
    Vec3d centre, normal;
    for (uint32_t c = b; c < e; ++c) {
      centre += m.positions[m.face_vertices[c]] / double(e - b);
      normal += cross(m.positions[m.face_vertices[c]] - m.positions[m.face_vertices[b]],
                      m.positions[m.face_vertices[c + 1 < e ? c + 1 : b]] - m.positions[m.face_vertices[b]]);
    }
    if (dot(normal, centre - inside) < 0) std::reverse(m.face_vertices.begin() + b, m.face_vertices.begin() + e);
  }
}
}  // namespace

Mesh graded_grid(const std::vector<double>& xs, const std::vector<double>& ys, double z, bool facing_up) {
  if (facing_up) return grid_on({0, 0, z}, {1, 0, 0}, {0, 1, 0}, xs, ys);
  return grid_on({0, 0, z}, {0, 1, 0}, {1, 0, 0}, ys, xs);
}

std::vector<double> graded_coordinates(double first, double ratio, double extent) {
  std::vector<double> pos;
  double step = first;
  for (double x = first; x < extent * (1 - 1e-9); step *= ratio, x += step) pos.push_back(x);
  pos.push_back(extent);
  std::vector<double> v;
  for (auto it = pos.rbegin(); it != pos.rend(); ++it) v.push_back(-*it);
  v.push_back(0.0);
  v.insert(v.end(), pos.begin(), pos.end());
  return v;
}

Mesh sliver_cube(double half, double sliver) {
  Mesh cube = box({-half, -half, -half}, {half, half, half});
  Mesh m;
  m.positions = cube.positions;
  for (size_t f = 0; f < cube.face_count(); ++f) {
    const uint32_t* q = &cube.face_vertices[cube.face_offsets[f]];
    const Vec3d &a = m.positions[q[0]], &b = m.positions[q[1]], &d = m.positions[q[3]];
    m.positions.push_back(a + (b - a) * 0.5 + (d - a) * sliver);
    uint32_t e = uint32_t(m.vertex_count() - 1);
    m.add_face({q[0], q[1], e});  // the sliver: base |ab|, height sliver * |ad|
    m.add_face({q[1], q[2], e});
    m.add_face({q[2], q[3], e});
    m.add_face({q[3], q[0], e});
  }
  return m;
}

Mesh fold(double opening, const std::vector<double>& rows, double half_length, int columns, bool inward) {
  double h = opening / 2;
  Vec3d up_plus{0, std::sin(h), std::cos(h)}, up_minus{0, -std::sin(h), std::cos(h)};
  std::vector<double> xs = linspace(-half_length, half_length, columns);
  size_t nx = xs.size(), nr = rows.size();
  Mesh m;
  // Vertex (column i, row k) of wall s: the crease row (k = 0) is shared.
  for (size_t i = 0; i < nx; ++i) m.positions.push_back({xs[i], 0, 0});
  auto index = [&](int s, size_t k, size_t i) -> uint32_t {
    if (k == 0) return uint32_t(i);
    return uint32_t(nx + (size_t(s) * (nr - 1) + (k - 1)) * nx + i);
  };
  for (int s = 0; s < 2; ++s)
    for (size_t k = 1; k < nr; ++k)
      for (size_t i = 0; i < nx; ++i) m.positions.push_back(Vec3d{xs[i], 0, 0} + (s == 0 ? up_plus : up_minus) * rows[k]);
  for (int s = 0; s < 2; ++s)
    for (size_t k = 0; k + 1 < nr; ++k)
      for (size_t i = 0; i + 1 < nx; ++i) {
        uint32_t a = index(s, k, i), b = index(s, k, i + 1), c = index(s, k + 1, i + 1), d = index(s, k + 1, i);
        // (a b c d) faces (0, -cos h, sin h) on the + wall: into the V.
        bool into_v = s == 0;
        if (into_v == inward)
          m.add_face({a, b, c, d});
        else
          m.add_face({a, d, c, b});
      }
  return m;
}

Mesh knife(double apex, double depth, double half_length) {
  std::vector<double> rows = {0, 1e-4 * depth, 1e-3 * depth, 1e-2 * depth, 0.1 * depth, 0.4 * depth, depth};
  const int columns = 8;
  Mesh m = fold(apex, rows, half_length, columns, false);
  size_t nx = size_t(columns) + 1, nr = rows.size();
  auto index = [&](int s, size_t k, size_t i) -> uint32_t {
    if (k == 0) return uint32_t(i);
    return uint32_t(nx + (size_t(s) * (nr - 1) + (k - 1)) * nx + i);
  };
  size_t first = m.face_count();
  for (size_t i = 0; i + 1 < nx; ++i)  // back face across the last rows
    m.add_face({index(0, nr - 1, i), index(0, nr - 1, i + 1), index(1, nr - 1, i + 1), index(1, nr - 1, i)});
  for (size_t i : {size_t(0), nx - 1}) {  // end caps: a triangle at the edge, then trapezoids
    m.add_face({index(0, 0, i), index(0, 1, i), index(1, 1, i)});
    for (size_t k = 1; k + 1 < nr; ++k) m.add_face({index(0, k, i), index(0, k + 1, i), index(1, k + 1, i), index(1, k, i)});
  }
  orient_away_from(m, first, {0, 0, 0.5 * depth * std::cos(apex / 2)});
  return m;
}

Mesh slot(double w, double d, double half_length, double rim, int columns) {
  std::vector<double> xs = linspace(-half_length, half_length, columns);
  std::vector<double> zs = {0, 0.01 * d, 0.1 * d, 0.3 * d, 0.6 * d, 0.9 * d, 0.99 * d, d};
  Mesh m = grid_on({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, xs, linspace(-w / 2, w / 2, 4));  // floor, facing +z
  append(m, grid_on({0, w / 2, 0}, {1, 0, 0}, {0, 0, 1}, xs, zs));                   // wall y=+w/2, facing -y
  append(m, grid_on({0, -w / 2, 0}, {0, 0, 1}, {1, 0, 0}, zs, xs));                  // wall y=-w/2, facing +y
  append(m, grid_on({0, 0, d}, {1, 0, 0}, {0, 1, 0}, xs, linspace(w / 2, rim, 4)));    // rims, facing +z
  append(m, grid_on({0, 0, d}, {1, 0, 0}, {0, 1, 0}, xs, linspace(-rim, -w / 2, 4)));
  return m;
}

Mesh book(int pages, double size, int n) {
  std::vector<double> xs = linspace(-size, size, 2 * n);
  std::vector<double> rows = {0, size / 64, size / 32, size / 16, size / 8, size / 4, size / 2, size};
  size_t nx = xs.size(), nr = rows.size();
  Mesh m;
  for (size_t i = 0; i < nx; ++i) m.positions.push_back({xs[i], 0, 0});  // the spine, shared by every page
  for (int p = 0; p < pages; ++p) {
    double theta = 2 * M_PI * p / pages;
    Vec3d u{0, std::cos(theta), std::sin(theta)};
    uint32_t base = uint32_t(m.vertex_count());
    for (size_t k = 1; k < nr; ++k)
      for (size_t i = 0; i < nx; ++i) m.positions.push_back(Vec3d{xs[i], 0, 0} + u * rows[k]);
    auto index = [&](size_t k, size_t i) { return k == 0 ? uint32_t(i) : base + uint32_t((k - 1) * nx + i); };
    // (x, u) quads face x cross u: towards the next page.
    for (size_t k = 0; k + 1 < nr; ++k)
      for (size_t i = 0; i + 1 < nx; ++i) m.add_face({index(k, i), index(k, i + 1), index(k + 1, i + 1), index(k + 1, i)});
  }
  return m;
}

Mesh rotated(const Mesh& mesh, const Vec3d& axis, double radians) {
  Mesh m = mesh;
  Vec3d k = normalize_or_zero(axis);
  double c = std::cos(radians), s = std::sin(radians);
  for (Vec3d& p : m.positions) p = p * c + cross(k, p) * s + k * (dot(k, p) * (1 - c));  // Rodrigues
  return m;
}

namespace {
struct CubeFace {
  Vec3d origin, u, v;  // corner and unit edges; u x v faces outwards
};
std::vector<CubeFace> cube_faces(double h) {
  return {{{-h, -h, h}, {1, 0, 0}, {0, 1, 0}},  {{-h, -h, -h}, {0, 1, 0}, {1, 0, 0}},
          {{h, -h, -h}, {0, 1, 0}, {0, 0, 1}},  {{-h, -h, -h}, {0, 0, 1}, {0, 1, 0}},
          {{-h, h, -h}, {0, 0, 1}, {1, 0, 0}},  {{-h, -h, -h}, {1, 0, 0}, {0, 0, 1}}};
}
}  // namespace

Mesh grid_cube(double half, int n) {
  Mesh m;
  std::vector<double> t = linspace(0, 2 * half, n);
  for (const CubeFace& f : cube_faces(half)) append(m, grid_on(f.origin, f.u, f.v, t, t));
  return m;
}

Mesh t_junction_cube(double half) {
  Mesh m;
  double h = half;
  for (const CubeFace& f : cube_faces(half)) {
    const Vec3d &o = f.origin, &u = f.u, &v = f.v;
    add_quad(m, o, o + u * h, o + u * h + v * (2 * h), o + v * (2 * h));          // left half: one quad
    append(m, grid_on(o + u * h, u, v, {0, h / 2, h}, {0, h, 2 * h}));             // right half: 2 x 2
  }
  return m;
}

SamplePoints single_point(const SceneFrame& frame, const Vec3d& world_position, const Vec3f& normal) {
  SamplePoints p;
  p.position.push_back(frame.to_local(world_position));
  p.normal.push_back(normalize_or_zero(normal));
  p.neighbor_offsets = {0, 0};
  p.spacing.push_back(0.0f);
  return p;
}

void write_obj(const std::string& path, const Mesh& mesh) {
  std::ofstream out(path);
  out.precision(17);
  for (const Vec3d& p : mesh.positions) out << "v " << p.x << ' ' << p.y << ' ' << p.z << '\n';
  for (size_t f = 0; f < mesh.face_count(); ++f) {
    out << 'f';
    for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c) out << ' ' << mesh.face_vertices[c] + 1;
    out << '\n';
  }
  if (!out) throw std::runtime_error("cannot write " + path);
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

std::string temp_dir(const std::string& tag) {
  std::string pattern = "/tmp/aobox-test-" + tag + "-XXXXXX";
  std::vector<char> buf(pattern.begin(), pattern.end());
  buf.push_back('\0');
  if (!::mkdtemp(buf.data())) throw std::runtime_error("mkdtemp failed");
  return buf.data();
}

// --- Lightmap scenes with UVs ------------------------------------------------

Mesh uv_plane(int n) {
  Mesh m;
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      m.positions.push_back({double(i) / n, double(j) / n, 0.0});
      m.texcoords.push_back({float(i) / float(n), float(j) / float(n)});
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = uint32_t(j * (n + 1) + i);
      m.add_face({a, a + 1, a + uint32_t(n) + 2, a + uint32_t(n) + 1});
    }
  for (uint32_t v : m.face_vertices) m.corner_texcoord.push_back(int32_t(v));
  return m;
}

void uv_box_chart(int f, int texels, double& x0, double& y0, double& size) {
  // Three columns and two rows of cells texels / 3 wide; each chart leaves a
  // gap of 4 texels (for padding to show) and starts on a texel centre.
  int cell = texels / 3;
  size = std::floor(double(std::min(cell, texels / 2)) - 4.0);
  x0 = (f % 3) * cell + 2.5;
  y0 = (f / 3) * cell + 2.5;
}

Mesh uv_box(const Vec3d& lo, const Vec3d& hi, bool inward, int texels) {
  Mesh m;
  auto corner = [&](int k) { return Vec3d{k & 1 ? hi.x : lo.x, k & 2 ? hi.y : lo.y, k & 4 ? hi.z : lo.z}; };
  const int faces[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (int f = 0; f < 6; ++f) {
    double x0, y0, size;
    uv_box_chart(f, texels, x0, y0, size);
    const double cu[4] = {0, 1, 1, 0}, cv[4] = {0, 0, 1, 1};
    std::vector<uint32_t> face;
    for (int k = 0; k < 4; ++k) {
      int c = inward ? 3 - k : k;
      face.push_back(uint32_t(m.positions.size()));
      m.positions.push_back(corner(faces[f][c]));
      double x = x0 + cu[k] * size, y = y0 + cv[k] * size;
      m.texcoords.push_back({float(x / texels), float(1.0 - y / texels)});
    }
    m.add_face(face);
  }
  for (size_t c = 0; c < m.corner_count(); ++c) m.corner_texcoord.push_back(int32_t(m.face_vertices[c]));
  return m;
}

Mesh uv_floor_with_box(const Vec3d& lo, const Vec3d& hi) {
  Mesh m = uv_plane(8);
  for (Vec3d& p : m.positions) p = p * 2.0;
  Mesh cube = box(lo, hi);
  uint32_t base = uint32_t(m.vertex_count());
  m.positions.insert(m.positions.end(), cube.positions.begin(), cube.positions.end());
  for (size_t f = 0; f < cube.face_count(); ++f) {
    std::vector<uint32_t> face;
    for (uint32_t c = cube.face_offsets[f]; c < cube.face_offsets[f + 1]; ++c) face.push_back(base + cube.face_vertices[c]);
    m.add_face(face);
  }
  m.corner_texcoord.resize(m.corner_count(), -1);
  return m;
}

}  // namespace aobox::test
