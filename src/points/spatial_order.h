// A processing order for sample points that keeps points close in space close
// in order (Morton / Z-order of their positions). Tracing neighbouring points
// one after the other reuses the same BVH nodes and triangles in the caches;
// mesh vertex order often does not: OpenSubdiv numbers a level's vertices by
// the parent's vertices, then its edges. On the 1.7 M-vertex armadillo this
// order made Monte Carlo 24% and the cache 20% faster (docs/performance.md).
#pragma once

#include <cstdint>
#include <vector>

#include "core/vec.h"

namespace aobox {

// The indices 0 .. positions.size()-1, sorted by the Morton code of their
// position in the points' bounding box (ties by index, so the order is the
// same on every run).
std::vector<uint32_t> spatial_order(const std::vector<Vec3f>& positions);

}  // namespace aobox
