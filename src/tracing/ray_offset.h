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

// The contact rule, the other half of the offset rule (issue 17,
// docs/accessibility.md §3). The offset moves an origin off its own surface,
// along its normal; it does nothing for another surface the point lies on,
// as the rim of a part standing on a floor lies on the floor (its offset runs
// along the floor). Such an origin sits on the floor's plane to within
// rounding: where that rounds to exactly on the plane, every ray hits the
// floor at t = 0, both upwards and downwards, and the rim read 0 instead of
// 0.5; where it rounds a little below, the floor shades the upper half.
//
// So the tracer (TracedScene) lifts a ray origin that lies within
// `contact_tolerance` of another triangle (distance to the triangle, not to
// its plane) to `contact_tolerance` in front of it: the side its winding
// faces, the side a part rests on. Rays into the floor then hit it at
// t > 0 and rays away from it miss it, at every rounding. Two such
// triangles facing opposite ways (a double-sided surface, the inside of a
// fold sharper than about 30 degrees) leave the origin where it is: there is
// no side to choose. The tolerance is a quarter of the offset, so it never
// reaches the point's own surface (one offset away along the normal) nor a
// gap the offset keeps, and is 16 ulps of the origin's coordinates (at least
// of a tenth of the scene radius), well above the rounding of a point and a
// triangle in float.
inline float contact_tolerance(const Vec3f& origin_local, float scene_radius) {
  return 0.25f * ray_offset_distance(origin_local, scene_radius);
}

// A triangle within the tolerance of an origin: a point of its plane and its
// unit normal (front by the triangle's winding), in double.
struct ContactPlane {
  Vec3d point;
  Vec3d normal;
};

// The origin moved to `tolerance` in front of every contact plane, in turn;
// unchanged when two contacts face opposite ways (normals' dot product < 0).
inline Vec3d lift_off_contacts(const Vec3d& origin, const ContactPlane* planes, size_t count, double tolerance) {
  for (size_t i = 0; i < count; ++i)
    for (size_t j = i + 1; j < count; ++j)
      if (dot(planes[i].normal, planes[j].normal) < 0.0) return origin;
  Vec3d o = origin;
  for (size_t i = 0; i < count; ++i) {
    double s = dot(o - planes[i].point, planes[i].normal);
    if (s < tolerance) o = o + planes[i].normal * (tolerance - s);
  }
  return o;
}

}  // namespace aobox
