#include "cache/sharing.h"

#include <algorithm>
#include <cmath>

#include "cache/cache_sampling.h"
#include "cache/point_rows.h"
#include "cache/stage_share.h"
#include "core/parallel.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {

// Interpolating from records needs records around the point: the length of
// the mean of their unit tangent directions at most this (1 = all on one
// side; two records must be at least 106 degrees apart). 0.7 let two records
// 91 degrees apart extrapolate into a point 0.09 darker next to a sphere
// (Stability.ScaleAndTranslationLeaveAccessibilityUnchanged).
constexpr float kShareMaxOneSided = 0.6f;
// Probes a sharing point traces itself, and how far their open fraction may
// differ from the records' (about 2 standard deviations of 8 probes at 0.5).
constexpr uint32_t kShareProbes = 8;
constexpr float kShareProbeTolerance = 0.35f;
constexpr float kShareProbeFirstHalf = 0.25f;
constexpr uint32_t kProbeHalf = kShareProbes / 2;
// The probes of up to this many points go to the tracer in one call: a few
// rays a call cost more in overhead than in tracing.
constexpr size_t kProbeBatch = 64;

// The two inner loops of sharing, run for every point that tries to share
// (the first) and every pair of it and a record near it (the second): 5% of
// the 1.7 M-vertex bake. Branch-free so that they vectorise; where GCC can,
// they are compiled for AVX2 as well and the CPU's best is chosen when the
// program loads (twice the lanes; AVX2 without FMA, so the rounded weights
// are the same bits either way).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define AOBOX_VECTOR_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define AOBOX_VECTOR_CLONES
#endif

// Each cell's cosine weight n . F for normal n, from the form factors by
// component (scaled to at most 16383), rounded to an integer; 0 for the
// cells behind n.
AOBOX_VECTOR_CLONES
void rounded_cell_weights(const float* fx, const float* fy, const float* fz, Vec3f n, int count, int16_t* out) {
  for (int c = 0; c < count; ++c) {
    float w = n.x * fx[c] + n.y * fy[c] + n.z * fz[c] + 0.5f;
    out[c] = int16_t(int32_t(w > 0.5f ? w : 0.0f));
  }
}

// Sums weight x visibility and weight over the cells of a record's
// hemisphere. Summed in int32 over runs of 384 cells: at most 384 x 16383 x
// 254 < 2^31.
AOBOX_VECTOR_CLONES
void weighted_visibility(const int16_t* weight, const uint8_t* visibility, int count, int64_t& num, int64_t& den) {
  for (int begin = 0; begin < count; begin += 384) {
    int end = std::min(count, begin + 384);
    int32_t part_num = 0, part_den = 0;
    for (int c = begin; c < end; ++c) {
      int16_t w = int16_t(weight[c] & -int16_t(visibility[c] != kNotInHemisphere));
      part_num += int32_t(w) * int32_t(int16_t(visibility[c]));
      part_den += w;
    }
    num += part_num;
    den += part_den;
  }
}

// A record's accessibility seen with the cell weights of a normal: its
// visibility weighted by that normal's cosines over the cells both
// hemispheres hold. The weights are 14-bit integers so that the sum
// vectorises and is exact: a record open everywhere reads exactly 1.
bool record_seen_with(const CacheContext& ctx, const std::vector<int16_t>& weight, const Records& records,
                      uint32_t slot, float& value) {
  int64_t num = 0, den = 0;
  weighted_visibility(weight.data(), &records.visibility[size_t(slot) * size_t(ctx.cell_count)], ctx.cell_count, num,
                      den);
  if (den <= 0) return false;
  value = float(double(num) / (254.0 * double(den)));
  return true;
}

// What point p gathers from the records near it.
struct RecordBlend {
  bool weighted = false;
  double wsum = 0, vsum = 0, osum = 0;
  float radius = 0;  // the records' largest near radius: what their open fraction was measured over
  float lo = INFINITY, hi = -INFINITY;
  int agreeing = 0;
  Vec3f around;
};

RecordBlend blend_records(const CacheContext& ctx, size_t p, const NearbyRecords& nearby, const Records& records,
                          std::vector<int16_t>& weight) {
  const SamplePoints& points = ctx.points;
  RecordBlend blend;
  for (uint32_t i = nearby.offsets[p]; i < nearby.offsets[p + 1]; ++i) {
    uint32_t q = nearby.records[i];
    if (dot(points.normal[q], points.normal[p]) < ctx.options.share_cos) continue;
    float distance = length(points.position[q] - points.position[p]);
    if (!(distance <= records.reach[q])) continue;
    if (!blend.weighted) {
      weight.resize(size_t(ctx.cell_count));
      rounded_cell_weights(ctx.form_x.data(), ctx.form_y.data(), ctx.form_z.data(), points.normal[p], ctx.cell_count,
                           weight.data());
    }
    blend.weighted = true;
    float value;
    if (!record_seen_with(ctx, weight, records, records.slot[q], value)) continue;
    double w = 1.0 / (double(distance) + 1e-30);
    blend.wsum += w;
    blend.vsum += w * value;
    blend.osum += w * records.open[q];
    blend.radius = std::fmax(blend.radius, records.radius[q]);
    ++blend.agreeing;
    blend.lo = std::fmin(blend.lo, value);
    blend.hi = std::fmax(blend.hi, value);
    Vec3f d = points.position[q] - points.position[p];
    blend.around += normalize_or_zero(d - points.normal[p] * dot(d, points.normal[p]));
  }
  return blend;
}

// Interpolate, never extrapolate: the records must lie around the point
// (their mean tangent direction short), not all to one side of it, as they
// do at a rim or the edge of a contact, where AO jumps.
void share_from_records(const CacheContext& ctx, const PointSelection& trying, const NearbyRecords& nearby,
                        const Records& records, Sharing& sharing) {
  parallel_for(ctx.n, 1024, [&](size_t b, size_t e) {
    std::vector<int16_t> weight;
    for (size_t p = b; p < e; ++p) {
      if (!trying[p]) continue;
      RecordBlend blend = blend_records(ctx, p, nearby, records, weight);
      bool surrounded = blend.agreeing > 0 && length(blend.around) <= kShareMaxOneSided * float(blend.agreeing);
      bool enough = blend.agreeing >= ctx.options.share_min_records && surrounded;
      if (enough && blend.hi - blend.lo <= ctx.options.share_spread) {
        sharing.shared[p] = 1;
        sharing.value[p] = float(blend.vsum / blend.wsum);
        sharing.open[p] = float(blend.osum / blend.wsum);
        sharing.radius[p] = blend.radius;
      }
    }
  });
}

// One half of the probes: kProbeHalf cosine-distributed short rays (up to the
// records' near radius) for each selected point; open[p] counts those that
// escaped. Returns the rays traced.
uint64_t trace_probe_half(const CacheContext& ctx, uint32_t half, const PointSelection& selected,
                          const Sharing& sharing, std::vector<uint8_t>& open) {
  std::atomic<uint64_t> traced{0};
  parallel_for(ctx.n, 512, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    Ray rays[kProbeBatch * kProbeHalf];
    uint8_t hit[kProbeBatch * kProbeHalf];
    uint32_t batch_points[kProbeBatch];
    size_t batch = 0;
    uint64_t local = 0;
    auto flush = [&] {
      ctx.scene.occluded(rays, batch * kProbeHalf, hit);
      local += batch * kProbeHalf;
      for (size_t k = 0; k < batch; ++k) {
        uint32_t escaped = 0;
        for (uint32_t i = 0; i < kProbeHalf; ++i) escaped += hit[k * kProbeHalf + i] ? 0u : 1u;
        open[batch_points[k]] = uint8_t(escaped);
      }
      batch = 0;
    };
    for (size_t p = b; p < e; ++p) {
      if (!selected[p]) continue;
      const Vec3f& nrm = ctx.points.normal[p];
      Vec3f origin = offset_ray_origin(ctx.points.position[p], nrm, ctx.frame.radius);
      cosine_ray_set(origin, nrm, hash_combine(ctx.options.seed ^ (kProbeSeed + half), p), kProbeHalf,
                     sharing.radius[p], &rays[batch * kProbeHalf]);
      batch_points[batch++] = uint32_t(p);
      if (batch == kProbeBatch) flush();
    }
    if (batch) flush();
    traced += local;
  });
  return traced;
}

// A point about to share checks the records against probes of its own,
// whose open fraction must match the records' near-open fraction. This
// catches what agreement between records cannot, such as an interior point
// between two records on a rim. A point whose first half matches within
// kShareProbeFirstHalf is settled by it (most are: their near fields are
// open); the others trace the second half and are judged on all of them.
// Halves the probes of a dense mesh's points.
uint64_t check_with_probes(const CacheContext& ctx, const PointSelection& trying, Sharing& sharing) {
  const size_t n = ctx.n;
  PointSelection newly_shared(n, 0), unsettled(n, 0);
  for (size_t p = 0; p < n; ++p) newly_shared[p] = trying[p] && sharing.shared[p];
  std::vector<uint8_t> first_open(n, 0), second_open(n, 0);
  uint64_t rays = trace_probe_half(ctx, 0, newly_shared, sharing, first_open);
  for (size_t p = 0; p < n; ++p)
    if (newly_shared[p])
      unsettled[p] = std::fabs(float(first_open[p]) / float(kProbeHalf) - sharing.open[p]) > kShareProbeFirstHalf;
  rays += trace_probe_half(ctx, 1, unsettled, sharing, second_open);
  for (size_t p = 0; p < n; ++p) {
    if (!unsettled[p]) continue;
    float fraction = float(first_open[p] + second_open[p]) / float(kShareProbes);
    if (std::fabs(fraction - sharing.open[p]) > kShareProbeTolerance) sharing.shared[p] = 0;
  }
  return rays;
}

}  // namespace

Sharing make_sharing(const CacheContext& ctx) {
  Sharing s;
  s.shared.assign(ctx.n, 0);
  s.value.assign(ctx.n, 1.0f);
  s.open.assign(ctx.n, 1.0f);
  s.radius.assign(ctx.n, 0.0f);
  return s;
}

NearbyRecords find_nearby_records_from_points(const CacheContext& ctx, const PointSelection& trying,
                                              const Records& records, const PointSelection& needs_fallback,
                                              MeshRings& rings) {
  NearbyRecords nearby;
  build_point_rows(ctx.n, nearby.offsets, nearby.records, [&](size_t p, std::vector<uint32_t>& out) {
    if (!trying[p]) return;
    size_t first = out.size();
    for (uint32_t q : rings.around(p, ctx.options.share_rings))
      if (records.slot[q] != UINT32_MAX && !needs_fallback[q]) out.push_back(q);
    std::sort(out.begin() + first, out.end());
  });
  return nearby;
}

// Pairs (point, record) found around each record, counted into place in the
// records' order.
NearbyRecords find_nearby_records_from_records(const CacheContext& ctx, const PointSelection& trying,
                                               const std::vector<uint32_t>& record_points, MeshRings& rings) {
  const size_t n = ctx.n;
  NearbyRecords nearby;
  nearby.offsets.assign(n + 1, 0);
  size_t blocks = (record_points.size() + kPointBlock - 1) / kPointBlock;
  std::vector<std::vector<std::pair<uint32_t, uint32_t>>> pairs(blocks);  // (point, record)
  parallel_for(blocks, 1, [&](size_t b, size_t e) {
    for (size_t blk = b; blk < e; ++blk)
      for (size_t i = blk * kPointBlock; i < std::min(record_points.size(), (blk + 1) * kPointBlock); ++i)
        for (uint32_t p : rings.around(record_points[i], ctx.options.share_rings))
          if (trying[p]) pairs[blk].push_back({p, record_points[i]});
  });
  for (const auto& block : pairs)
    for (const auto& pq : block) ++nearby.offsets[pq.first + 1];
  for (size_t p = 0; p < n; ++p) nearby.offsets[p + 1] += nearby.offsets[p];
  nearby.records.resize(nearby.offsets[n]);
  std::vector<uint32_t> fill(nearby.offsets.begin(), nearby.offsets.end() - 1);
  for (auto& block : pairs) {
    for (const auto& pq : block) nearby.records[fill[pq.first]++] = pq.second;
    std::vector<std::pair<uint32_t, uint32_t>>().swap(block);
  }
  return nearby;
}

// On the first level the records are one point in 15 to 20, so flooding out
// from each visits a fifteenth of the edges that a search around every point
// would; on later levels the points still trying are fewer than the records.
NearbyRecords find_nearby_records(const CacheContext& ctx, const PointSelection& trying, const Records& records,
                                  const PointSelection& needs_fallback, MeshRings& rings) {
  std::vector<uint32_t> record_points;
  for (size_t q = 0; q < ctx.n; ++q)
    if (records.slot[q] != UINT32_MAX && !needs_fallback[q]) record_points.push_back(uint32_t(q));
  size_t trying_count = 0;
  for (uint8_t t : trying) trying_count += t;
  if (trying_count < record_points.size())
    return find_nearby_records_from_points(ctx, trying, records, needs_fallback, rings);
  return find_nearby_records_from_records(ctx, trying, record_points, rings);
}

void share_with_records(const CacheContext& ctx, const PointSelection& trying, const NearbyRecords& nearby,
                        const Records& records, Sharing& sharing, CacheCounters& counters) {
  share_from_records(ctx, trying, nearby, records, sharing);
  counters.rays_near += check_with_probes(ctx, trying, sharing);
}

}  // namespace aobox

namespace aobox {

namespace {

// What sharing wrote of one point, as MPI ranks exchange it.
struct SharedPoint {
  float value, open, radius;
  uint32_t shared;
};

void exchange_sharing(const CacheContext& ctx, const StageShare& stage, Sharing& sharing) {
  std::vector<SharedPoint> packed(stage.listed.size());
  for (size_t i = stage.begin; i < stage.end; ++i) {
    const uint32_t p = stage.listed[i];
    packed[i] = {sharing.value[p], sharing.open[p], sharing.radius[p], sharing.shared[p]};
  }
  exchange_slices(ctx.share, packed, stage.begin, stage.end);
  for (size_t i = 0; i < stage.listed.size(); ++i) {
    const uint32_t p = stage.listed[i];
    sharing.value[p] = packed[i].value;
    sharing.open[p] = packed[i].open;
    sharing.radius[p] = packed[i].radius;
    sharing.shared[p] = uint8_t(packed[i].shared);
  }
}

}  // namespace

void share_trying_points(const CacheContext& ctx, const PointSelection& trying, const Records& records,
                         const PointSelection& needs_fallback, MeshRings& rings, Sharing& sharing,
                         CacheCounters& counters) {
  const StageShare stage = share_stage(ctx, trying);
  const uint64_t rays_before = counters.rays_near;
  NearbyRecords nearby = find_nearby_records(ctx, stage.mine, records, needs_fallback, rings);
  share_with_records(ctx, stage.mine, nearby, records, sharing, counters);
  if (!ctx.share.exchanges()) return;
  exchange_sharing(ctx, stage, sharing);
  add_other_ranks(ctx.share, counters.rays_near, rays_before);
}

}  // namespace aobox
