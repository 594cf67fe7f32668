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

}  // namespace aobox::test
