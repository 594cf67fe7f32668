#include "cache/evaluate.h"

#include <algorithm>
#include <cmath>

#include "cache/stage_share.h"
#include "core/parallel.h"

namespace aobox {

namespace {

// Weights below this (of a full box's 1) leave a point to the fallback.
constexpr float kMinWeight = 1e-4f;

struct EvaluateScratch {
  std::vector<float> omega;       // per cell, n . F for the point's hemisphere cells
  std::vector<float> visibility;  // per cell, a record's weighted visibility
};

// Sum of the usable corners' weights (not hidden, not inside a solid).
float usable_weight(const CornerUses& uses, const BufferStore& store, size_t p) {
  float weight_sum = 0;
  for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u)
    if (uses.uses[u].weight > 0 && !store.buffers[uses.uses[u].key].inside) weight_sum += uses.uses[u].weight;
  return weight_sum;
}

// Corner `use`'s buffer read by p over the open cells of p's hemisphere:
// sum_k omega_k V_k. Adds weight x V_k to visibility when it is given.
float read_buffer(const CacheContext& ctx, size_t p, const CornerUse& use, const uint64_t* hemi,
                  const uint64_t* blocked, const BufferStore& store, const std::vector<float>& omega,
                  float* visibility) {
  const bool bounded = ctx.options.bounded;
  const int cell_rays = ctx.options.cell_rays;
  const Buffer& buf = store.buffers[use.key];
  const uint64_t* open = &store.open_bits[size_t(use.key) * size_t(ctx.W)];
  const uint8_t* escaped = &store.open_rays[size_t(use.key) * size_t(ctx.cell_count)];
  const Vec3f* hits =
      bounded && store.hit_base[use.key] != BufferStore::kNoHits ? &store.hit_offset[store.hit_base[use.key]] : nullptr;
  const Vec3f& x = ctx.points.position[p];
  float sum = 0;
  for (int w = 0; w < ctx.W; ++w) {
    // With a maximum distance every cell may be open: a hit farther than D
    // from p (not from the corner) counts as open too.
    uint64_t candidates = (bounded ? ~uint64_t(0) : open[w]) & hemi[w] & ~blocked[w];
    for (uint64_t bits = candidates; bits; bits &= bits - 1) {
      int c = w * 64 + __builtin_ctzll(bits);
      int open_count = escaped[c];
      if (hits)
        for (int k = 0; k < cell_rays; ++k) {
          const Vec3f& h = hits[size_t(c) * size_t(cell_rays) + size_t(k)];
          if (std::isfinite(h.x) && length(buf.position + h - x) > ctx.options.max_distance) ++open_count;
        }
      // open_fraction[cell_rays] is exactly 1, so an unoccluded point reads 1.
      sum += omega[size_t(c)] * ctx.open_fraction[size_t(open_count)];
      if (visibility) visibility[size_t(c)] += use.weight * ctx.open_fraction[size_t(open_count)];
    }
  }
  return sum;
}

// Stores a record's visibility per hemisphere cell, in 254ths of the usable weight.
void keep_record_visibility(const CacheContext& ctx, const uint64_t* hemi, const std::vector<float>& visibility,
                            float weight_sum, uint8_t* kept) {
  for (int w = 0; w < ctx.W; ++w)
    for (uint64_t bits = hemi[w]; bits; bits &= bits - 1) {
      int c = w * 64 + __builtin_ctzll(bits);
      kept[c] = uint8_t(std::lround(std::clamp(visibility[size_t(c)] / weight_sum, 0.0f, 1.0f) * 254.0f));
    }
}

void evaluate_point(const CacheContext& ctx, size_t p, const CornerUses& uses, const NearFields& near,
                    const BufferStore& store, Records& records, PointResults& results, EvaluateScratch& scratch) {
  const Vec3f& nrm = ctx.points.normal[p];
  const uint64_t* hemi = &near.hemisphere[near.word(p)];
  const uint64_t* blocked = &near.blocked[near.word(p)];
  const float weight_sum = usable_weight(uses, store, p);
  if (weight_sum < kMinWeight) {
    results.needs_fallback[p] = 1;
    return;
  }
  // Cells are visited through the set bits of their masks, in ascending
  // order everywhere, so that an unoccluded point (every mask full) adds
  // exactly the normaliser's terms in the normaliser's order and reads 1.
  scratch.omega.assign(size_t(ctx.cell_count), 0.0f);
  float total = 0;
  for (int w = 0; w < ctx.W; ++w)
    for (uint64_t bits = hemi[w]; bits; bits &= bits - 1) {
      int c = w * 64 + __builtin_ctzll(bits);
      scratch.omega[size_t(c)] = dot(nrm, ctx.cells.form_factor(c));
      total += scratch.omega[size_t(c)];
    }
  const bool keep_visibility = records.slot[p] != UINT32_MAX;
  if (keep_visibility) scratch.visibility.assign(size_t(ctx.cell_count), 0.0f);
  double a = 0, norm = 0;
  for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u) {
    const CornerUse& use = uses.uses[u];
    if (!(use.weight > 0) || store.buffers[use.key].inside) continue;
    float sum = read_buffer(ctx, p, use, hemi, blocked, store, scratch.omega,
                            keep_visibility ? scratch.visibility.data() : nullptr);
    a += double(use.weight) * sum;
    norm += double(use.weight) * total;
  }
  results.value[p] = norm > 0 ? float(a / norm) : 1.0f;
  if (keep_visibility)
    keep_record_visibility(ctx, hemi, scratch.visibility, weight_sum,
                           &records.visibility[size_t(records.slot[p]) * size_t(ctx.cell_count)]);
}

// MPI ranks evaluated the listed points [begin, end) each: every rank gets
// every listed point's value and fallback flag, and the records' visibility.
void exchange_evaluated(const CacheContext& ctx, const StageShare& stage, Records& records, PointResults& results) {
  const size_t count = stage.listed.size(), cells = size_t(ctx.cell_count);
  std::vector<float> value(count);
  std::vector<uint8_t> fallback(count);
  std::vector<uint32_t> record_points;  // the listed records, in list order
  size_t record_begin = 0, record_end = 0;
  for (size_t i = 0; i < count; ++i) {
    const uint32_t p = stage.listed[i];
    value[i] = results.value[p];
    fallback[i] = results.needs_fallback[p];
    if (i == stage.begin) record_begin = record_points.size();
    if (i == stage.end) record_end = record_points.size();
    if (records.slot[p] != UINT32_MAX) record_points.push_back(p);
  }
  if (stage.end == count) record_end = record_points.size();
  if (stage.begin == count) record_begin = record_points.size();
  std::vector<uint8_t> visibility(record_points.size() * cells);
  for (size_t r = record_begin; r < record_end; ++r)
    std::copy_n(&records.visibility[size_t(records.slot[record_points[r]]) * cells], cells, &visibility[r * cells]);
  exchange_slices(ctx.share, value, stage.begin, stage.end);
  exchange_slices(ctx.share, fallback, stage.begin, stage.end);
  exchange_slices(ctx.share, visibility, record_begin * cells, record_end * cells);
  for (size_t i = 0; i < count; ++i) {
    results.value[stage.listed[i]] = value[i];
    results.needs_fallback[stage.listed[i]] = fallback[i];
  }
  for (size_t r = 0; r < record_points.size(); ++r)
    std::copy_n(&visibility[r * cells], cells, &records.visibility[size_t(records.slot[record_points[r]]) * cells]);
}

}  // namespace

void evaluate_points(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                     const NearFields& near, const BufferStore& store, Records& records, PointResults& results,
                     const ProgressCallback& progress) {
  // MPI ranks: a contiguous range of the selected points each (stage_share.h).
  const StageShare stage = share_stage(ctx, selected);
  ProgressCounter counter(progress, "evaluate", ctx.n);
  parallel_for(ctx.n, 512, [&](size_t b, size_t e) {
    EvaluateScratch scratch;
    for (size_t p = b; p < e; ++p)
      if (stage.mine[p] && ctx.has_box(p)) evaluate_point(ctx, p, uses, near, store, records, results, scratch);
    counter.add(e - b);
  });
  if (ctx.share.exchanges()) exchange_evaluated(ctx, stage, records, results);
}

}  // namespace aobox
