#include "cache/corner_visibility.h"

#include "core/parallel.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {

// Returns the rays traced.
uint64_t drop_point_hidden_corners(const CacheContext& ctx, size_t p, const BufferStore& store, CornerUses& uses,
                                   std::vector<Ray>& rays, std::vector<uint8_t>& hit) {
  const Vec3f& x = ctx.points.position[p];
  const Vec3f& nrm = ctx.points.normal[p];
  Vec3f origin = offset_ray_origin(x, nrm, ctx.frame.radius);
  float lift = dot(origin - x, nrm);
  rays.clear();
  for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u) {
    // A corner on (or within tolerance below) the tangent plane is aimed at
    // from the origin's height, so the segment cannot end in p's own surface.
    Vec3f end = store.buffers[uses.uses[u].key].position;
    float height = dot(end - x, nrm);
    if (height < lift) end += nrm * (lift - height);
    rays.push_back({origin, 0.0f, end - origin, 1.0f});
  }
  hit.resize(rays.size());
  ctx.scene.occluded(rays.data(), rays.size(), hit.data());
  for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u)
    if (hit[u - uses.offsets[p]]) uses.uses[u].weight = 0.0f;
  return rays.size();
}

}  // namespace

void drop_hidden_corners(const CacheContext& ctx, const PointSelection& selected, const NearFields& near,
                         const BufferStore& store, CornerUses& uses, CacheCounters& counters) {
  parallel_for(ctx.n, 256, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    std::vector<Ray> rays;
    std::vector<uint8_t> hit;
    uint64_t traced = 0;
    for (size_t p = b; p < e; ++p)
      if (selected[p] && !near.empty[p]) traced += drop_point_hidden_corners(ctx, p, store, uses, rays, hit);
    counters.rays_segment += traced;
  });
}

}  // namespace aobox
