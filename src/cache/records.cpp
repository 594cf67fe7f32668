#include "cache/records.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "core/sampling.h"

namespace aobox {

uint64_t record_priority(size_t p) { return mix64(uint64_t(p) * 0x9e3779b97f4a7c15ull + 1); }

PointSelection choose_first_records(const CacheContext& ctx) {
  const size_t n = ctx.n;
  const SamplePoints& points = ctx.points;
  PointSelection is_record(n, 0);
  std::vector<uint64_t> best(n), next(n);
  for (size_t p = 0; p < n; ++p) best[p] = ctx.has_box(p) ? record_priority(p) : 0;
  const std::vector<uint64_t> own = best;
  for (int ring = 0; ring < ctx.options.record_rings; ++ring) {
    parallel_for(n, 4096, [&](size_t b, size_t e) {
      for (size_t p = b; p < e; ++p) {
        uint64_t m = best[p];
        for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1]; ++i)
          m = std::max(m, best[points.neighbors[i]]);
        next[p] = m;
      }
    });
    best.swap(next);
  }
  for (size_t p = 0; p < n; ++p) is_record[p] = ctx.has_box(p) && own[p] == best[p];
  return is_record;
}

uint64_t choose_next_records(const CacheContext& ctx, const PointSelection& trying, const PointSelection& shared,
                             PointSelection& chosen) {
  const SamplePoints& points = ctx.points;
  uint64_t count = 0;
  for (size_t p = 0; p < ctx.n; ++p) {
    chosen[p] = 0;
    if (!trying[p] || shared[p]) continue;
    bool top = true;
    for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1] && top; ++i) {
      uint32_t m = points.neighbors[i];
      if (trying[m] && !shared[m] && record_priority(m) > record_priority(p)) top = false;
    }
    chosen[p] = top;
    count += top;
  }
  return count;
}

void add_record_slots(const CacheContext& ctx, const PointSelection& selected,
                      const PointSelection& needs_fallback, Records& records) {
  for (size_t p = 0; p < ctx.n; ++p)
    if (selected[p] && !needs_fallback[p]) records.slot[p] = records.count++;
  records.visibility.resize(size_t(records.count) * size_t(ctx.cell_count), kNotInHemisphere);
}

float normal_turn_rate(const CacheContext& ctx, size_t p) {
  const SamplePoints& points = ctx.points;
  float rate = 0;
  for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1]; ++i) {
    uint32_t m = points.neighbors[i];
    float d = length(points.position[m] - points.position[p]);
    float c = std::clamp(dot(points.normal[m], points.normal[p]), -1.0f, 1.0f);
    if (d > 0) rate = std::fmax(rate, std::acos(c) / d);
  }
  return rate;
}

namespace {

// Cosine-weighted fraction of a record's hemisphere its near field leaves open.
float near_open_fraction(const CacheContext& ctx, const NearFields& near, size_t q) {
  const uint64_t* hemi = &near.hemisphere[near.word(q)];
  const uint64_t* blocked = &near.blocked[near.word(q)];
  double open = 0, total = 0;
  for (int c = 0; c < ctx.cell_count; ++c) {
    if (!test_bit(hemi, c)) continue;
    double omega = dot(ctx.points.normal[q], ctx.cells.form_factor(c));
    total += omega;
    if (!test_bit(blocked, c)) open += omega;
  }
  return total > 0 ? float(open / total) : 1.0f;
}

}  // namespace

// A record is read only as far as the surface around it stays smooth: its
// turn rate limits its reach to where the normal has turned by share_turn.
// On a scan the normal turns by 10-20 degrees from one vertex to the next and
// records are read over about a ring; on a subdivided surface by a degree,
// and they are read over all share_rings. And, as irradiance caching's
// validity radius, at most share_reach times the record's harmonic mean
// distance to the geometry around it: near a wall the accessibility changes
// within that distance, however flat the surface (measured in docs/cache.md).
void finish_records(const CacheContext& ctx, const PointSelection& selected, const NearFields& near,
                    Records& records) {
  parallel_for(ctx.n, 1024, [&](size_t b, size_t e) {
    for (size_t q = b; q < e; ++q) {
      if (!selected[q] || records.slot[q] == UINT32_MAX) continue;
      records.open[q] = near_open_fraction(ctx, near, q);
      records.radius[q] = near.radius[q];
      float rate = normal_turn_rate(ctx, q);
      records.turn_rate[q] = rate;
      float turn_reach = rate > 0 ? ctx.options.share_turn / rate : INFINITY;
      records.reach[q] = std::fmin(turn_reach, ctx.options.share_reach * near.harmonic_distance[q]);
    }
  });
}

}  // namespace aobox
