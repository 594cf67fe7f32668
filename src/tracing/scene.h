// The traced scene: triangles in a local frame centred on the mesh bounds,
// so float precision is relative to the scene size, not to the distance from
// the world origin.
#pragma once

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

// How occlusion batches are handed to Embree; the benchmark compares them.
enum class TraceMode { single, packet16, stream };

class TracedScene : public RayQuery {
 public:
  // Builds the BVH (Embree 3, robust mode, high quality). Throws aobox::Error.
  static std::unique_ptr<TracedScene> build(const Mesh& mesh, const Triangulation& triangulation);
  ~TracedScene() override;

  const SceneFrame& frame() const;
  const std::vector<Vec3f>& local_positions() const;
  const std::vector<std::array<uint32_t, 3>>& triangles() const;
  void set_trace_mode(TraceMode mode);

  void occluded(const Ray* rays, size_t count, uint8_t* occluded) const override;
  void intersect(const Ray* rays, size_t count, float* t_hit, uint32_t* triangle = nullptr) const override;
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
