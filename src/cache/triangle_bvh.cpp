#include "cache/triangle_bvh.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "core/morton.h"
#include "core/parallel.h"

namespace aobox {

namespace {

constexpr uint32_t kLeafSize = 4;


// Largest value of dot(n, x) over box b (its support function).
float support(const Vec3f& lo, const Vec3f& hi, const Vec3f& n) {
  return (n.x > 0 ? n.x * hi.x : n.x * lo.x) + (n.y > 0 ? n.y * hi.y : n.y * lo.y) +
         (n.z > 0 ? n.z * hi.z : n.z * lo.z);
}

bool overlaps(const Vec3f& lo, const Vec3f& hi, const Box3f& b) {
  return !(hi.x < b.lo.x || lo.x > b.hi.x || hi.y < b.lo.y || lo.y > b.hi.y || hi.z < b.lo.z || lo.z > b.hi.z);
}

float distance_to_box(const Vec3f& p, const Vec3f& lo, const Vec3f& hi) {
  Vec3f d{std::fmax(0.0f, std::fmax(lo.x - p.x, p.x - hi.x)), std::fmax(0.0f, std::fmax(lo.y - p.y, p.y - hi.y)),
          std::fmax(0.0f, std::fmax(lo.z - p.z, p.z - hi.z))};
  return length(d);
}

// Clips a convex polygon by the half-space sign * (x[axis] - value) <= 0.
int clip_axis(const Vec3f* in, int n, Vec3f* out, int axis, float value, float sign) {
  int m = 0;
  for (int k = 0; k < n; ++k) {
    const Vec3f& a = in[k];
    const Vec3f& b = in[(k + 1) % n];
    float da = sign * (a[axis] - value), db = sign * (b[axis] - value);
    if (da <= 0) out[m++] = a;
    if ((da < 0 && db > 0) || (da > 0 && db < 0)) {
      float t = da / (da - db);
      Vec3f x = a + (b - a) * t;
      x[axis] = value;  // exactly on the plane despite rounding
      out[m++] = x;
    }
  }
  return m;
}

// Unit normal of a cross product, scaled by its largest component first so
// that neither 1e-9 nor 1e12 scenes underflow or overflow the length; zero for
// a zero-area triangle.
Vec3f unit_normal(const Vec3f& n) {
  float m = max_component(abs(n));
  return m > 0 ? normalize_or_zero(n / m) : Vec3f();
}

// Point of triangle (a, b, c) closest to p (Ericson, Real-Time Collision
// Detection, 5.1.5).
Vec3f closest_on_triangle(const Vec3f& p, const Vec3f& a, const Vec3f& b, const Vec3f& c) {
  Vec3f ab = b - a, ac = c - a, ap = p - a;
  float d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  Vec3f bp = p - b;
  float d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  float vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  Vec3f cp = p - c;
  float d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  float vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  float va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  float denom = va + vb + vc;
  if (!(std::fabs(denom) > 0)) return a;  // degenerate triangle
  float v = vb / denom, w = vc / denom;
  return a + ab * v + ac * w;
}

}  // namespace

int clip_polygon_to_box(Vec3f* poly, int n, const Box3f& box) {
  Vec3f tmp[16];
  for (int axis = 0; axis < 3 && n > 0; ++axis) {
    n = clip_axis(poly, n, tmp, axis, box.hi[axis], 1.0f);
    n = clip_axis(tmp, n, poly, axis, box.lo[axis], -1.0f);
  }
  return n;
}

TriangleBvh::TriangleBvh(const std::vector<Vec3f>& positions, const std::vector<std::array<uint32_t, 3>>& triangles)
    : positions_(positions), triangles_(triangles) {
  size_t n = triangles.size();
  normals_.resize(n);
  // Per-triangle work in parallel over fixed chunks; the scene's bounds are
  // the union of the chunks' (exact, so the same at any thread count).
  constexpr size_t kChunk = 1 << 16;
  std::vector<Box3f> chunk_bounds((n + kChunk - 1) / kChunk);
  parallel_for(chunk_bounds.size(), 1, [&](size_t cb, size_t ce) {
    for (size_t chunk = cb; chunk < ce; ++chunk)
      for (size_t t = chunk * kChunk; t < std::min(n, (chunk + 1) * kChunk); ++t) {
        const auto& tri = triangles[t];
        for (uint32_t v : tri) chunk_bounds[chunk].extend(positions[v]);
        normals_[t] =
            unit_normal(cross(positions[tri[1]] - positions[tri[0]], positions[tri[2]] - positions[tri[0]]));
      }
  });
  Box3f all;
  for (const Box3f& b : chunk_bounds) all.extend(b);
  float scale = 2097151.0f / std::fmax(max_component(all.extent()), 1e-30f);
  std::vector<std::pair<uint64_t, uint32_t>> keyed(n);
  parallel_for(n, 4096, [&](size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) {
      const auto& tri = triangles[t];
      Box3f box;
      for (uint32_t v : tri) box.extend(positions[v]);
      Vec3f c = (box.center() - all.lo) * scale;
      keyed[t] = {morton3(uint32_t(c.x), uint32_t(c.y), uint32_t(c.z)), uint32_t(t)};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  order_.resize(n);
  parallel_for(n, 4096, [&](size_t b, size_t e) {
    for (size_t t = b; t < e; ++t) order_[t] = keyed[t].second;
  });
  if (n) build(uint32_t(n));
}

namespace {

// Nodes of the balanced tree over `count` triangles. Each level holds ranges
// of at most two sizes, so memoising by size makes this O(log count).
uint32_t balanced_node_count(uint32_t count, std::vector<std::pair<uint32_t, uint32_t>>& memo) {
  if (count <= kLeafSize) return 1;
  for (const auto& [size, nodes] : memo)
    if (size == count) return nodes;
  uint32_t nodes = 1 + balanced_node_count(count / 2, memo) + balanced_node_count(count - count / 2, memo);
  memo.push_back({count, nodes});
  return nodes;
}

}  // namespace

// Balanced split of a Morton-ordered range: node 0 is the root; children of a
// node are allocated side by side, after it. The layout is made first (ranges
// only, into storage sized once); bounds then go bottom-up, leaves in
// parallel and each inner node as the union of its two children, so the
// build is linear in the triangles.
void TriangleBvh::build(uint32_t count) {
  std::vector<std::pair<uint32_t, uint32_t>> memo;
  size_t total = balanced_node_count(count, memo);
  nodes_.assign(total, Node{});
  normal_bounds_.assign(total, Box3f{});
  std::vector<std::pair<uint32_t, uint32_t>> range(total);  // per node: its triangle slots
  range[0] = {0, count};
  size_t next = 1;
  for (size_t node = 0; node < next; ++node) {
    auto [b, e] = range[node];
    if (e - b <= kLeafSize) {
      nodes_[node].first = b;
      nodes_[node].count = e - b;
      continue;
    }
    uint32_t mid = b + (e - b) / 2;
    nodes_[node].first = uint32_t(next);
    nodes_[node].count = 0;
    range[next++] = {b, mid};
    range[next++] = {mid, e};
  }
  parallel_for(nodes_.size(), 4096, [&](size_t lo, size_t hi) {
    for (size_t node = lo; node < hi; ++node) {
      Node& leaf = nodes_[node];
      if (leaf.count == 0) continue;
      Box3f box, normal_box;
      for (uint32_t i = leaf.first; i < leaf.first + leaf.count; ++i) {
        for (uint32_t v : triangles_[order_[i]]) box.extend(positions_[v]);
        if (normals_[order_[i]] != Vec3f()) normal_box.extend(normals_[order_[i]]);
      }
      leaf.lo = box.lo;
      leaf.hi = box.hi;
      // Zero-area triangles alone leave the normal box empty; they are
      // skipped anyway, and an empty box keeps the union with a sibling right.
      normal_bounds_[node] = normal_box;
    }
  });
  for (size_t node = nodes_.size(); node-- > 0;) {
    Node& inner = nodes_[node];
    if (inner.count != 0) continue;
    const Node &l = nodes_[inner.first], &r = nodes_[inner.first + 1];
    inner.lo = min(l.lo, r.lo);
    inner.hi = max(l.hi, r.hi);
    normal_bounds_[node] = normal_bounds_[inner.first];
    normal_bounds_[node].extend(normal_bounds_[inner.first + 1]);
  }
}

bool TriangleBvh::any_in_box_front(const Box3f& box, const Vec3f& p, const Vec3f& n, float tolerance,
                                   float max_facing) const {
  if (nodes_.empty() || box.empty()) return false;
  float threshold = dot(n, p) + tolerance;
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  while (top) {
    uint32_t index = stack[--top];
    const Node& node = nodes_[index];
    if (!overlaps(node.lo, node.hi, box) || support(node.lo, node.hi, n) <= threshold) continue;
    // Least dot(m, n) over the node's normal box: every triangle faces the point's way.
    if (max_facing < 1.0f) {
      const Box3f& normals = normal_bounds_[index];
      if (-support(normals.lo, normals.hi, -n) >= max_facing) continue;
    }
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = node.first + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      Vec3f poly[16] = {positions_[tri[0]], positions_[tri[1]], positions_[tri[2]]};
      // A zero-area triangle occludes no ray, so it is no geometry here either.
      const Vec3f& facing = normals_[order_[i]];
      if (facing == Vec3f() || (max_facing < 1.0f && !(dot(facing, n) < max_facing))) continue;
      int m = clip_polygon_to_box(poly, 3, box);
      for (int k = 0; k < m; ++k)
        if (dot(n, poly[k]) > threshold) return true;
    }
  }
  return false;
}

bool TriangleBvh::any_above_horizon(const Vec3f& p, const Vec3f& n, float radius, float sin_elevation,
                                    float tolerance, uint32_t max_nodes) const {
  if (nodes_.empty()) return false;
  Box3f region{p - Vec3f(radius, radius, radius), p + Vec3f(radius, radius, radius)};
  float np = dot(n, p);
  auto rises = [&](const Vec3f& x) { return dot(n, x) - np > tolerance + sin_elevation * length(x - p); };
  uint32_t stack[64];
  int top = 0;
  stack[top++] = 0;
  uint32_t visited = 0;
  while (top) {
    if (++visited > max_nodes) return true;
    const Node& node = nodes_[stack[--top]];
    if (!overlaps(node.lo, node.hi, region)) continue;
    // Highest rise in the node minus the least distance penalty: an upper bound.
    float bound = support(node.lo, node.hi, n) - np - sin_elevation * distance_to_box(p, node.lo, node.hi);
    if (bound <= tolerance) continue;
    if (node.count == 0) {
      stack[top++] = node.first;
      stack[top++] = node.first + 1;
      continue;
    }
    for (uint32_t i = node.first; i < node.first + node.count; ++i) {
      const auto& tri = triangles_[order_[i]];
      const Vec3f &a = positions_[tri[0]], &b = positions_[tri[1]], &c = positions_[tri[2]];
      if (normals_[order_[i]] == Vec3f()) continue;  // zero area: occludes nothing
      Vec3f poly[16] = {a, b, c};
      int m = clip_polygon_to_box(poly, 3, region);
      if (m == 0) continue;
      for (int k = 0; k < m; ++k)
        if (rises(poly[k])) return true;
      Vec3f nearest = closest_on_triangle(p, a, b, c);
      if (max_component(abs(nearest - p)) <= radius && rises(nearest)) return true;
    }
  }
  return false;
}

}  // namespace aobox
