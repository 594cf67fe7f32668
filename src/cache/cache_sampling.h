// The cache's random numbers and ray sets. Every number is drawn from a hash
// of (seed, point or buffer, cell, domain), never from a thread, so a bake is
// the same at any thread count.
#pragma once

#include <cstdint>

#include "core/sampling.h"
#include "core/vec.h"
#include "tracing/ray_query.h"

namespace aobox {

// Random-number domains, so that no two uses of a hash collide.
enum CacheDomain : uint64_t { kNearCell = 1, kNearBlock = 2, kBufferCell = 3 };
constexpr uint64_t kHarmonicSeed = 0x4a7b0c1dull;  // the harmonic-distance rays (near_field.cpp)
constexpr uint64_t kProbeSeed = 0x5eedull;         // sharing's probes, plus the half (sharing.cpp)

inline float hash_float(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return to_unit_float(hash_combine(hash_combine(a, b), hash_combine(c, d)));
}

// `count` cosine-distributed rays from origin about normal nrm, up to t_far:
// a Hammersley set rotated by two numbers drawn from `key` (a point's own
// probes and harmonic-distance rays).
inline void cosine_ray_set(const Vec3f& origin, const Vec3f& nrm, uint64_t key, uint32_t count, float t_far,
                           Ray* out) {
  Vec3f t, bt;
  orthonormal_basis(nrm, t, bt);
  HashStream rng(key);
  float su = rng.next(), sv = rng.next();
  for (uint32_t i = 0; i < count; ++i) {
    float u, v;
    rotated_hammersley(i, count, su, sv, u, v);
    Vec3f l = cosine_hemisphere(u, v);
    out[i] = {origin, 0.0f, t * l.x + bt * l.y + nrm * l.z, t_far};
  }
}

}  // namespace aobox
