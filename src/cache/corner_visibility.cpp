#include "cache/corner_visibility.h"

#include "cache/stage_share.h"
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

// MPI ranks tested the listed points [begin, end) each: every rank gets the
// weights of every listed point's corners (0 where hidden), row by row.
void exchange_corner_weights(const CacheContext& ctx, const StageShare& stage, CornerUses& uses) {
  std::vector<size_t> first(stage.listed.size() + 1, 0);  // each listed point's first weight in `weights`
  for (size_t i = 0; i < stage.listed.size(); ++i) {
    const uint32_t p = stage.listed[i];
    first[i + 1] = first[i] + (uses.offsets[p + 1] - uses.offsets[p]);
  }
  std::vector<float> weights(first.back());
  for (size_t i = 0; i < stage.listed.size(); ++i)
    for (uint32_t u = uses.offsets[stage.listed[i]]; u < uses.offsets[stage.listed[i] + 1]; ++u)
      weights[first[i] + (u - uses.offsets[stage.listed[i]])] = uses.uses[u].weight;
  exchange_slices(ctx.share, weights, first[stage.begin], first[stage.end]);
  for (size_t i = 0; i < stage.listed.size(); ++i)
    for (uint32_t u = uses.offsets[stage.listed[i]]; u < uses.offsets[stage.listed[i] + 1]; ++u)
      uses.uses[u].weight = weights[first[i] + (u - uses.offsets[stage.listed[i]])];
}

}  // namespace

void drop_hidden_corners(const CacheContext& ctx, const PointSelection& selected, const NearFields& near,
                         const BufferStore& store, CornerUses& uses, CacheCounters& counters) {
  // MPI ranks: a contiguous range of the selected points each (stage_share.h).
  const StageShare stage = share_stage(ctx, selected);
  const uint64_t rays_before = counters.rays_segment;
  parallel_for(ctx.n, 256, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    std::vector<Ray> rays;
    std::vector<uint8_t> hit;
    uint64_t traced = 0;
    for (size_t p = b; p < e; ++p)
      if (stage.mine[p] && !near.empty[p]) traced += drop_point_hidden_corners(ctx, p, store, uses, rays, hit);
    counters.rays_segment += traced;
  });
  if (!ctx.share.exchanges()) return;
  exchange_corner_weights(ctx, stage, uses);
  add_other_ranks(ctx.share, counters.rays_segment, rays_before);
}

}  // namespace aobox
