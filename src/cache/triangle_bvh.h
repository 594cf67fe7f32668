// A bounding-volume hierarchy over the scene's triangles for the method's
// primitive query: "does any triangle intersect this box clipped by this
// half-space?" (Cadet and Lecussan's box visibility test). Unlike a ray, the
// query propagates a box: a node is skipped when it misses the box or lies
// wholly behind the plane, so the test costs little where the answer is
// "empty" (a flat or convex surface seen from its own tangent plane).
//
// Embree's rtcPointQuery cannot skip nodes by a half-space, hence this small
// BVH of our own (built from a Morton order, balanced, 4 triangles a leaf).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace aobox {

class TriangleBvh {
 public:
  // Keeps references to both arrays (the scene's, no copy): they must outlive the BVH.
  TriangleBvh(const std::vector<Vec3f>& positions, const std::vector<std::array<uint32_t, 3>>& triangles);
  TriangleBvh(std::vector<Vec3f>&&, const std::vector<std::array<uint32_t, 3>>&) = delete;
  TriangleBvh(const std::vector<Vec3f>&, std::vector<std::array<uint32_t, 3>>&&) = delete;

  // True when some point x of some triangle lies in `box` with
  // dot(n, x - p) > tolerance. Exact up to float rounding (the triangle is
  // clipped by the box and the linear test is evaluated at the clipped
  // polygon's vertices, where its maximum lies).
  // With `max_facing` < 1, only triangles whose unit normal m has
  // dot(m, n) < max_facing count: with 0, only surfaces turned against the
  // point's (the far wall of a groove, the other side of a thin part), not the
  // point's own surface bumping up.
  bool any_in_box_front(const Box3f& box, const Vec3f& p, const Vec3f& n, float tolerance,
                        float max_facing = 2.0f) const;

  // Near-field emptiness: true when some point x of some triangle with
  // |x - p|_inf <= radius rises above p's tangent plane by more than
  // tolerance + sin_elevation * |x - p|, i.e. subtends an elevation above the
  // horizon of more than asin(sin_elevation) (what lies lower covers at most
  // sin^2 of that of the cosine-weighted hemisphere). Conservative for nodes;
  // for a triangle it tests the clipped polygon's vertices and the point of
  // the triangle nearest to p.
  // Gives up after visiting `max_nodes` nodes and answers true (not known empty).
  bool any_above_horizon(const Vec3f& p, const Vec3f& n, float radius, float sin_elevation, float tolerance,
                         uint32_t max_nodes = UINT32_MAX) const;

  size_t node_count() const { return nodes_.size(); }

 private:
  struct Node {
    Vec3f lo, hi;
    uint32_t first;  // inner: index of the left child (right = first + 1); leaf: first triangle slot
    uint32_t count;  // 0 for inner nodes
  };
  void build(uint32_t count);

  std::vector<Node> nodes_;
  // Per node, component-wise bounds of the unit normals below it: a query
  // that counts only surfaces turned against the point skips a node whose
  // triangles all face its way (on a smooth scan, nearly every node), which
  // would otherwise be clipped triangle by triangle. Kept apart from the
  // nodes so that the other queries traverse 32-byte nodes.
  std::vector<Box3f> normal_bounds_;
  std::vector<uint32_t> order_;  // triangle indices in leaf order
  std::vector<Vec3f> normals_;   // unit normal per triangle (zero: zero area), by triangle index
  const std::vector<Vec3f>& positions_;
  const std::vector<std::array<uint32_t, 3>>& triangles_;
};

// Clips the convex polygon `poly` (n vertices, capacity >= n + 6 per clip) by
// the box; returns the new vertex count (0 when nothing is left).
int clip_polygon_to_box(Vec3f* poly, int n, const Box3f& box);

}  // namespace aobox
