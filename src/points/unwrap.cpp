#include "points/unwrap.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>

#include "core/error.h"
#include "mesh/mesh_check.h"

namespace aobox {

namespace {

uint32_t find(std::vector<uint32_t>& p, uint32_t a) {
  while (p[a] != a) a = p[a] = p[p[a]];
  return a;
}

// In-plane coordinates for the axis class (0..5 = +x, -x, +y, -y, +z, -z),
// chosen so that u x v points along the class normal (no mirrored charts).
std::array<double, 2> project(int axis_class, const Vec3d& p) {
  switch (axis_class) {
    case 0:
      return {p.y, p.z};
    case 1:
      return {-p.y, p.z};
    case 2:
      return {p.z, p.x};
    case 3:
      return {-p.z, p.x};
    case 4:
      return {p.x, p.y};
    default:
      return {-p.x, p.y};
  }
}

struct Rect {
  double w = 0, h = 0;  // world units
  double x = 0, y = 0;  // placed corner, UV units
  uint32_t chart = 0;
};

// Shelf packing at `scale` with margin `m` (UV units): true when it fits.
bool pack(std::vector<Rect>& rects, double scale, double m) {
  double x = m, y = m, shelf = 0;
  for (Rect& r : rects) {
    double w = r.w * scale, h = r.h * scale;
    if (w + 2 * m > 1.0 || h + 2 * m > 1.0) return false;
    if (x + w + m > 1.0) {
      x = m;
      y += shelf + m;
      shelf = 0;
    }
    r.x = x, r.y = y;
    x += w + m;
    shelf = std::max(shelf, h);
    if (y + h + m > 1.0) return false;
  }
  return true;
}

// Whether the charts fit at `resolution` with the largest (`largest` world
// units) at least a texel across: below that the layout holds nothing a
// texel can show.
bool fits_at(std::vector<Rect>& rects, double largest, int resolution, int margin_texels) {
  const double one_texel = largest > 0 ? 1.0 / (double(resolution) * largest) : 0.0;
  return pack(rects, one_texel, double(margin_texels) / resolution);
}

// The error for a resolution too small for the charts and their margins
// (22 714 charts of a CAD engine at 512^2, 6 of a box at 16^2, once gave
// an empty lightmap and exit 0), naming the smallest power of 2 that holds them.
Error too_many_charts(std::vector<Rect>& rects, double largest, const UnwrapOptions& options) {
  int enough = 2 * std::max(options.resolution, 1);
  while (enough < (1 << 15) && !fits_at(rects, largest, enough, options.margin_texels)) enough *= 2;
  return Error(ErrorCode::usage,
               "--unwrap makes " + std::to_string(rects.size()) + " charts, which do not fit in " +
                   std::to_string(options.resolution) + "x" + std::to_string(options.resolution) + " texels with " +
                   std::to_string(options.margin_texels) + "-texel margins and the largest a texel across: use --texels " +
                   std::to_string(enough) + " or more");
}

// Per face: its chart, numbered in first-face order; `charts` their count.
// Two faces of one axis class join across an edge (ends welded by position)
// only when no other face has that edge and the two run along it in opposite
// directions. Then the two lie on opposite sides of it in the projection, as
// every face projects with the same orientation. Joining across an edge of
// three or more faces, or of two wound inconsistently, folds the chart onto
// itself (the slab edges of an IFC house: 1.3% of the covered texels in two
// charts at 2048^2).
std::vector<uint32_t> find_charts(const Mesh& mesh, const std::vector<int>& axis, uint32_t& charts) {
  const size_t F = mesh.face_count();
  std::map<std::array<double, 3>, uint32_t> ids;
  std::vector<uint32_t> weld(mesh.vertex_count());
  for (size_t v = 0; v < mesh.vertex_count(); ++v) {
    const Vec3d& p = mesh.positions[v];
    weld[v] = ids.emplace(std::array<double, 3>{p.x, p.y, p.z}, uint32_t(ids.size())).first->second;
  }
  struct EdgeSide {
    uint32_t face;
    bool forward;  // runs from the lower welded id to the higher
  };
  std::map<std::pair<uint32_t, uint32_t>, std::vector<EdgeSide>> edges;
  for (size_t f = 0; f < F; ++f) {
    uint32_t b = mesh.face_offsets[f], k = mesh.face_size(f);
    for (uint32_t c = 0; c < k; ++c) {
      uint32_t a = weld[mesh.face_vertices[b + c]], d = weld[mesh.face_vertices[b + (c + 1) % k]];
      if (a != d) edges[{std::min(a, d), std::max(a, d)}].push_back({uint32_t(f), a < d});
    }
  }
  std::vector<uint32_t> parent(F);
  std::iota(parent.begin(), parent.end(), 0u);
  for (const auto& [key, sides] : edges) {
    if (sides.size() != 2 || sides[0].forward == sides[1].forward) continue;
    if (axis[sides[0].face] != axis[sides[1].face]) continue;
    uint32_t x = find(parent, sides[0].face), y = find(parent, sides[1].face);
    if (x != y) parent[std::max(x, y)] = std::min(x, y);
  }
  std::vector<uint32_t> chart(F), chart_id(F, UINT32_MAX);
  charts = 0;
  for (size_t f = 0; f < F; ++f) {
    uint32_t r = find(parent, uint32_t(f));
    if (chart_id[r] == UINT32_MAX) chart_id[r] = charts++;
    chart[f] = chart_id[r];
  }
  return chart;
}

}  // namespace

Mesh unwrap_mesh(const Mesh& mesh, const UnwrapOptions& options, UnwrapStats* stats) {
  const size_t F = mesh.face_count();
  std::vector<int> axis(F);
  for (size_t f = 0; f < F; ++f) {
    Vec3d n = face_area_normal(mesh, f);
    Vec3d a = abs(n);
    int k = a.x >= a.y && a.x >= a.z ? 0 : (a.y >= a.z ? 1 : 2);
    axis[f] = 2 * k + (n[k] < 0 ? 1 : 0);
  }
  uint32_t charts = 0;
  const std::vector<uint32_t> chart = find_charts(mesh, axis, charts);
  // Chart bounds in their projection planes.
  std::vector<std::array<double, 4>> box(charts, {INFINITY, INFINITY, -INFINITY, -INFINITY});
  for (size_t f = 0; f < F; ++f)
    for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c) {
      auto q = project(axis[f], mesh.positions[mesh.face_vertices[c]]);
      auto& b = box[chart[f]];
      b[0] = std::min(b[0], q[0]), b[1] = std::min(b[1], q[1]);
      b[2] = std::max(b[2], q[0]), b[3] = std::max(b[3], q[1]);
    }
  std::vector<Rect> rects(charts);
  double area = 0;
  for (uint32_t c = 0; c < charts; ++c) {
    rects[c] = {box[c][2] - box[c][0], box[c][3] - box[c][1], 0, 0, c};
    area += rects[c].w * rects[c].h;
  }
  std::sort(rects.begin(), rects.end(),
            [](const Rect& a, const Rect& b) { return a.h != b.h ? a.h > b.h : a.chart < b.chart; });
  const double m = double(options.margin_texels) / options.resolution;
  double largest = 0;
  for (const Rect& r : rects) largest = std::max({largest, r.w, r.h});
  if (!fits_at(rects, largest, options.resolution, options.margin_texels))
    throw too_many_charts(rects, largest, options);
  double lo = 0, hi = std::min(area > 0 ? 1.0 / std::sqrt(area) : INFINITY, largest > 0 ? 1.0 / largest : INFINITY);
  if (!std::isfinite(hi)) hi = 1.0;
  for (int i = 0; i < 50; ++i) {  // 50 halvings: the scale to double precision
    double mid = 0.5 * (lo + hi);
    if (pack(rects, mid, m))
      lo = mid;
    else
      hi = mid;
  }
  pack(rects, lo, m);
  std::vector<std::array<double, 2>> origin(charts);
  for (const Rect& r : rects) origin[r.chart] = {r.x, r.y};

  Mesh out = mesh;
  out.texcoords.clear();
  out.corner_texcoord.assign(mesh.corner_count(), -1);
  std::map<std::pair<uint32_t, uint32_t>, int32_t> uv_index;  // (chart, vertex) -> texcoord
  for (size_t f = 0; f < F; ++f)
    for (uint32_t c = mesh.face_offsets[f]; c < mesh.face_offsets[f + 1]; ++c) {
      uint32_t v = mesh.face_vertices[c];
      auto [it, inserted] = uv_index.emplace(std::make_pair(chart[f], v), int32_t(out.texcoords.size()));
      if (inserted) {
        auto q = project(axis[f], mesh.positions[v]);
        const auto& b = box[chart[f]];
        double u = origin[chart[f]][0] + (q[0] - b[0]) * lo, w = origin[chart[f]][1] + (q[1] - b[1]) * lo;
        out.texcoords.push_back({float(u), float(w)});
      }
      out.corner_texcoord[c] = it->second;
    }
  if (stats) {
    stats->charts = charts;
    stats->scale = lo;
    double used = 0;
    for (const Rect& r : rects) used += r.w * r.h * lo * lo;
    stats->fill = used;
    stats->texel_world = lo > 0 ? 1.0 / (lo * options.resolution) : 0;
  }
  return out;
}

}  // namespace aobox
