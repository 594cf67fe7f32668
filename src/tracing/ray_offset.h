// The one rule for moving a ray origin off the surface it starts on.
//
// Rays leave a surface point along its normal by an offset that scales with
// both the scene (so unit changes do not matter) and the float precision at
// the point (so coordinates far from the origin do not cause acne). Scene
// coordinates are re-centred before they reach float (see SceneFrame), so
// |p| is at most the scene's half diagonal.
#pragma once

#include <cfloat>
#include <cmath>

#include "core/vec.h"

namespace aobox {

// 64 float ulps of the larger of |p| and a tenth of the scene radius: well
// above Embree's intersection error (a few ulps of the coordinates) and, at
// about 4e-6 of the scene diagonal, far below any feature a bake resolves.
inline float ray_offset_distance(const Vec3f& p_local, float scene_radius) {
  float magnitude = std::fmax(max_component(abs(p_local)), 0.1f * scene_radius);
  return 64.0f * FLT_EPSILON * magnitude;
}

inline Vec3f offset_ray_origin(const Vec3f& p_local, const Vec3f& normal, float scene_radius) {
  return p_local + normal * ray_offset_distance(p_local, scene_radius);
}

}  // namespace aobox
