// Deterministic random numbers and hemisphere sampling.
//
// Randomness is always derived from (point index, sample index, user seed) by
// hashing, never from a thread or a shared generator, so that every result is
// bit-identical at any thread count (as pbrt-v4 does for pixels).
#pragma once

#include <cmath>
#include <cstdint>

#include "core/vec.h"

namespace aobox {

constexpr float kPi = 3.14159265358979323846f;

// SplitMix64 finaliser: a fast bijective mixer with full avalanche.
constexpr uint64_t mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

constexpr uint64_t hash_combine(uint64_t a, uint64_t b) { return mix64(a ^ mix64(b)); }

// A uniform float in [0, 1) from the top 24 bits of a hash.
constexpr float to_unit_float(uint64_t h) { return float(h >> 40) * (1.0f / 16777216.0f); }

// Small counter-based stream: the n-th value depends only on (key, n).
class HashStream {
 public:
  explicit constexpr HashStream(uint64_t key) : key_(key) {}
  float next() { return to_unit_float(mix64(key_ + 0x632be59bd9b4e019ull * (++counter_))); }

 private:
  uint64_t key_;
  uint64_t counter_ = 0;
};

// Van der Corput radical inverse in base 2.
inline float radical_inverse2(uint32_t i) {
  i = (i << 16) | (i >> 16);
  i = ((i & 0x00ff00ffu) << 8) | ((i & 0xff00ff00u) >> 8);
  i = ((i & 0x0f0f0f0fu) << 4) | ((i & 0xf0f0f0f0u) >> 4);
  i = ((i & 0x33333333u) << 2) | ((i & 0xccccccccu) >> 2);
  i = ((i & 0x55555555u) << 1) | ((i & 0xaaaaaaaau) >> 1);
  return float(i >> 8) * (1.0f / 16777216.0f);
}

// Point i of a K-point Hammersley set, shifted by a per-point random offset
// (Cranley-Patterson rotation): stratified for any K, unbiased per point.
inline void rotated_hammersley(uint32_t i, uint32_t count, float shift_u, float shift_v, float& u, float& v) {
  u = (float(i) + 0.5f) / float(count) + shift_u;
  v = radical_inverse2(i) + shift_v;
  u -= std::floor(u);
  v -= std::floor(v);
}

// Cosine-distributed direction on the hemisphere around +z, from the
// concentric disk mapping (Shirley and Chiu 1997), which keeps the
// stratification of (u, v) intact.
inline Vec3f cosine_hemisphere(float u, float v) {
  float a = 2.0f * u - 1.0f, b = 2.0f * v - 1.0f;
  float r, phi;
  if (a == 0.0f && b == 0.0f) {
    r = 0.0f;
    phi = 0.0f;
  } else if (a * a > b * b) {
    r = a;
    phi = (kPi / 4.0f) * (b / a);
  } else {
    r = b;
    phi = (kPi / 2.0f) - (kPi / 4.0f) * (a / b);
  }
  float x = r * std::cos(phi), y = r * std::sin(phi);
  float z = std::sqrt(std::fmax(0.0f, 1.0f - x * x - y * y));
  return {x, y, z};
}

// Uniform direction on the whole sphere (for points that have no normal).
inline Vec3f uniform_sphere(float u, float v) {
  float z = 1.0f - 2.0f * u;
  float r = std::sqrt(std::fmax(0.0f, 1.0f - z * z));
  float phi = 2.0f * kPi * v;
  return {r * std::cos(phi), r * std::sin(phi), z};
}

}  // namespace aobox
