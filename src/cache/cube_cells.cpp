#include "cache/cube_cells.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace aobox {

namespace {

// Solid angle of the spherical triangle (a, b, c), unit vectors
// (Van Oosterom and Strackee 1983).
double triangle_solid_angle(const Vec3d& a, const Vec3d& b, const Vec3d& c) {
  double numerator = dot(a, cross(b, c));
  double denominator = 1.0 + dot(a, b) + dot(b, c) + dot(c, a);
  return std::fabs(2.0 * std::atan2(numerator, denominator));
}

}  // namespace

CubeCells::CubeCells(int resolution) : res_(resolution) {
  if (resolution < 1 || resolution > 16)
    throw Error(ErrorCode::usage, "--buffer-res must be between 1 and 16, got " + std::to_string(resolution));
  form_factor_.resize(size_t(count()));
  centre_.resize(size_t(count()));
  solid_angle_.resize(size_t(count()));
  index_.resize(size_t(count()));
  for (int face = 0; face < 6; ++face)
    for (int j = 0; j < res_; ++j)
      for (int i = 0; i < res_; ++i) {
        int cell = (face * res_ + j) * res_ + i;
        index_[size_t(cell)] = {uint8_t(face), uint8_t(i), uint8_t(j)};
        float u0 = -1.0f + 2.0f * float(i) / float(res_), u1 = -1.0f + 2.0f * float(i + 1) / float(res_);
        float v0 = -1.0f + 2.0f * float(j) / float(res_), v1 = -1.0f + 2.0f * float(j + 1) / float(res_);
        Vec3d corner[4] = {normalize_or_zero(Vec3d(face_point(face, u0, v0))),
                           normalize_or_zero(Vec3d(face_point(face, u1, v0))),
                           normalize_or_zero(Vec3d(face_point(face, u1, v1))),
                           normalize_or_zero(Vec3d(face_point(face, u0, v1)))};
        Vec3d mid = normalize_or_zero(Vec3d(face_point(face, 0.5f * (u0 + u1), 0.5f * (v0 + v1))));
        // Vector form factor of a spherical polygon (Lambert): half the sum,
        // over its great-circle edges, of the edge angle times the unit normal
        // of the edge's plane. Oriented towards the cell.
        Vec3d f;
        for (int k = 0; k < 4; ++k) {
          const Vec3d& a = corner[k];
          const Vec3d& b = corner[(k + 1) % 4];
          double angle = std::acos(std::clamp(dot(a, b), -1.0, 1.0));
          f += normalize_or_zero(cross(a, b)) * angle;
        }
        f = f * 0.5;
        if (dot(f, mid) < 0) f = -f;
        form_factor_[size_t(cell)] = Vec3f(f);
        centre_[size_t(cell)] = Vec3f(mid);
        solid_angle_[size_t(cell)] = float(triangle_solid_angle(corner[0], corner[1], corner[2]) +
                                           triangle_solid_angle(corner[0], corner[2], corner[3]));
      }
}

int CubeCells::cell_of(const Vec3f& d) const {
  Vec3f a = abs(d);
  int axis = (a.x >= a.y && a.x >= a.z) ? 0 : (a.y >= a.z ? 1 : 2);
  int face = 2 * axis + (d[axis] < 0.0f ? 1 : 0);
  float inverse = 1.0f / a[axis];
  // Clamped as a float first, so that a NaN or an infinite component gives
  // an edge cell rather than an undefined conversion.
  auto index = [&](float t) {
    float x = (t * inverse + 1.0f) * 0.5f * float(res_);
    return x > 0.0f ? int(std::fmin(x, float(res_ - 1))) : 0;
  };
  return (face * res_ + index(d[(axis + 2) % 3])) * res_ + index(d[(axis + 1) % 3]);
}

void CubeCells::hemisphere_mask(const Vec3f& n, uint64_t* mask) const {
  std::fill(mask, mask + words(), uint64_t(0));
  for (int c = 0; c < count(); ++c)
    if (dot(n, form_factor_[size_t(c)]) > 0.0f) set_bit(mask, c);
}

}  // namespace aobox
