// The traced scene: triangles in a local frame centred on the mesh bounds,
// so float precision is relative to the scene size, not to the distance from
// the world origin.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "core/vec.h"
#include "mesh/mesh.h"
#include "tracing/ray_query.h"

namespace aobox {

struct SceneFrame {
  Vec3d origin;         // world position of the local origin (bounds centre)
  float radius = 1.0f;  // half the bounds diagonal, > 0
  Vec3f to_local(const Vec3d& p) const { return Vec3f(p - origin); }
  Vec3d to_world(const Vec3f& p) const { return Vec3d(p) + origin; }
};

// The nearest hit of a ray: its distance and where on which triangle. The
// hit point is (1-u-v)*p0 + u*p1 + v*p2 of the triangle's vertices in order.
struct RayHit {
  float t = INFINITY;              // distance in units of |direction|, +inf on a miss
  uint32_t triangle = UINT32_MAX;  // index into triangles(), UINT32_MAX on a miss
  float u = 0, v = 0;              // barycentric coordinates of p1 and p2
  bool hit() const { return triangle != UINT32_MAX; }
};

// How occlusion batches are handed to Embree; the benchmark compares them.
enum class TraceMode { single, packet16, stream };

class TracedScene : public RayQuery {
 public:
  // Builds the BVH (Embree 3, robust mode, medium build quality). Throws aobox::Error.
  // Keeps the triangles: pass a triangulation that is not needed afterwards
  // as an rvalue and it is moved in rather than copied.
  static std::unique_ptr<TracedScene> build(const Mesh& mesh, Triangulation triangulation);
  ~TracedScene() override;

  const SceneFrame& frame() const;
  const std::vector<Vec3f>& local_positions() const;
  const std::vector<std::array<uint32_t, 3>>& triangles() const;
  void set_trace_mode(TraceMode mode);
  // The contact rule (tracing/ray_offset.h, lift_off_contacts): rays with
  // t_near = 0 start lifted off the surfaces their origin lies on. On by
  // default; off only to measure what it changes. Not while tracing.
  void set_contact_rule(bool on);

  void occluded(const Ray* rays, size_t count, uint8_t* occluded) const override;
  void intersect(const Ray* rays, size_t count, float* t_hit, uint32_t* triangle = nullptr) const override;
  // As intersect, with the barycentrics of each nearest hit too (primary rays
  // of previews). Safe to call from many threads at once.
  void intersect_hits(const Ray* rays, size_t count, RayHit* hits) const;
  void triangles_near(const Box3f& box, const std::function<bool(uint32_t)>& visit) const override;

 private:
  TracedScene();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Embree needs flush-to-zero and denormals-are-zero in every tracing thread
// for speed; call at the start of each task that traces.
void enable_fast_float_mode();

}  // namespace aobox
