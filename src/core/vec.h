// Small fixed-size vector math used across aobox. Kept header-only and free of
// third-party types so that public headers never expose a dependency.
#pragma once

#include <cmath>
#include <cstdint>

namespace aobox {

template <typename T>
struct Vec3T {
  T x = 0, y = 0, z = 0;

  constexpr Vec3T() = default;
  constexpr Vec3T(T x_, T y_, T z_) : x(x_), y(y_), z(z_) {}
  template <typename U>
  constexpr explicit Vec3T(const Vec3T<U>& o) : x(T(o.x)), y(T(o.y)), z(T(o.z)) {}

  constexpr T operator[](int i) const { return i == 0 ? x : (i == 1 ? y : z); }
  T& operator[](int i) { return i == 0 ? x : (i == 1 ? y : z); }

  constexpr Vec3T operator+(const Vec3T& o) const { return {x + o.x, y + o.y, z + o.z}; }
  constexpr Vec3T operator-(const Vec3T& o) const { return {x - o.x, y - o.y, z - o.z}; }
  constexpr Vec3T operator-() const { return {-x, -y, -z}; }
  constexpr Vec3T operator*(T s) const { return {x * s, y * s, z * s}; }
  constexpr Vec3T operator/(T s) const { return {x / s, y / s, z / s}; }
  Vec3T& operator+=(const Vec3T& o) { x += o.x; y += o.y; z += o.z; return *this; }
  Vec3T& operator-=(const Vec3T& o) { x -= o.x; y -= o.y; z -= o.z; return *this; }
  Vec3T& operator*=(T s) { x *= s; y *= s; z *= s; return *this; }
  constexpr bool operator==(const Vec3T& o) const { return x == o.x && y == o.y && z == o.z; }
  constexpr bool operator!=(const Vec3T& o) const { return !(*this == o); }
};

template <typename T> constexpr Vec3T<T> operator*(T s, const Vec3T<T>& v) { return v * s; }
template <typename T> constexpr T dot(const Vec3T<T>& a, const Vec3T<T>& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
template <typename T> constexpr Vec3T<T> cross(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
template <typename T> T length(const Vec3T<T>& v) { return std::sqrt(dot(v, v)); }
template <typename T> constexpr T length_squared(const Vec3T<T>& v) { return dot(v, v); }
// std::fmin / std::fmax semantics (a NaN argument yields the other one), but
// inlined: without -ffast-math GCC calls libm for them, which showed up as a
// few percent of a cache bake's profile.
template <typename T> inline T fmin_inline(T a, T b) { return std::isnan(a) ? b : (b < a ? b : a); }
template <typename T> inline T fmax_inline(T a, T b) { return std::isnan(a) ? b : (b > a ? b : a); }

template <typename T> Vec3T<T> min(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {fmin_inline(a.x, b.x), fmin_inline(a.y, b.y), fmin_inline(a.z, b.z)};
}
template <typename T> Vec3T<T> max(const Vec3T<T>& a, const Vec3T<T>& b) {
  return {fmax_inline(a.x, b.x), fmax_inline(a.y, b.y), fmax_inline(a.z, b.z)};
}
template <typename T> T max_component(const Vec3T<T>& v) { return fmax_inline(v.x, fmax_inline(v.y, v.z)); }
template <typename T> Vec3T<T> abs(const Vec3T<T>& v) { return {std::fabs(v.x), std::fabs(v.y), std::fabs(v.z)}; }
template <typename T> bool is_finite(const Vec3T<T>& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
// Returns the zero vector when v has no usable length, never NaN.
template <typename T> Vec3T<T> normalize_or_zero(const Vec3T<T>& v) {
  T len = length(v);
  if (!(len > T(0)) || !std::isfinite(len)) return {};
  return v / len;
}

using Vec3f = Vec3T<float>;
using Vec3d = Vec3T<double>;

struct Vec2f {
  float u = 0, v = 0;
};

// Axis-aligned box; empty when lo > hi on any axis.
template <typename T>
struct Box3T {
  Vec3T<T> lo{INFINITY, INFINITY, INFINITY};
  Vec3T<T> hi{-INFINITY, -INFINITY, -INFINITY};

  void extend(const Vec3T<T>& p) { lo = min(lo, p); hi = max(hi, p); }
  void extend(const Box3T& b) { lo = min(lo, b.lo); hi = max(hi, b.hi); }
  bool empty() const { return !(lo.x <= hi.x && lo.y <= hi.y && lo.z <= hi.z); }
  Vec3T<T> extent() const { return empty() ? Vec3T<T>{} : hi - lo; }
  Vec3T<T> center() const { return (lo + hi) * T(0.5); }
  T diagonal() const { return length(extent()); }
};
using Box3f = Box3T<float>;
using Box3d = Box3T<double>;

// Orthonormal basis around a unit vector n (Duff et al., "Building an
// Orthonormal Basis, Revisited", JCGT 2017): branch-free and continuous except
// at n.z = -1 exactly, where it is still orthonormal.
inline void orthonormal_basis(const Vec3f& n, Vec3f& t, Vec3f& b) {
  float sign = std::copysign(1.0f, n.z);
  float a = -1.0f / (sign + n.z);
  float c = n.x * n.y * a;
  t = {1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x};
  b = {c, sign + n.y * n.y * a, -n.y};
}

}  // namespace aobox
