// The small ray-query interface both bakers sit on (as pbrt-v4's accelerator
// interface): batches of rays in, one answer per ray out. Implementations are
// safe to call from many threads at once.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>

#include "core/vec.h"

namespace aobox {

// A ray in the scene's local (re-centred) frame. Hits count for t in
// [t_near, t_far]; t_far = +inf means unbounded.
struct Ray {
  Vec3f origin;
  float t_near = 0.0f;
  Vec3f direction;  // need not be unit length; t is in units of |direction|
  float t_far = INFINITY;
};

class RayQuery {
 public:
  virtual ~RayQuery() = default;

  // occluded[i] = 1 when ray i hits any triangle (either side), else 0.
  virtual void occluded(const Ray* rays, size_t count, uint8_t* occluded) const = 0;

  // t_hit[i] = distance along ray i to the nearest hit, +inf on a miss. When
  // `triangle` is given, triangle[i] = index of the hit triangle (UINT32_MAX on a miss).
  virtual void intersect(const Ray* rays, size_t count, float* t_hit, uint32_t* triangle = nullptr) const = 0;

  // Calls visit(triangle) for every triangle whose bounds touch `box` (a
  // superset: the caller does the exact test). Returning false stops early.
  virtual void triangles_near(const Box3f& box, const std::function<bool(uint32_t)>& visit) const = 0;
};

}  // namespace aobox
