#include "cache/near_field.h"

#include <cmath>

#include "cache/cache_sampling.h"
#include "cache/stage_share.h"
#include "core/parallel.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {

// The near-field emptiness test gives up (and traces) after this many BVH
// nodes: on a scan it is rarely empty, and a long search costs more than rays.
constexpr uint32_t kNearTestNodes = 64;
constexpr uint32_t kHarmonicRays = 16;
// Elevation (as a sine) of the grazing ray that replaces a near-field sample
// below the horizon: about 1 degree, above the ray offset's reach.
constexpr float kGrazingElevation = 0.02f;

Vec3f grazing_direction(const Vec3f& d, const Vec3f& n) {
  Vec3f tangent = d - n * dot(d, n);
  return normalize_or_zero(normalize_or_zero(tangent) + n * kGrazingElevation);
}

// One point's near field as its passes see it.
struct NearPoint {
  size_t p;
  Vec3f x, nrm, origin;
  float r_near;
  const uint64_t* hemisphere;
  uint64_t* blocked;
};

// Per block of span x span cells, the coarse pass's state.
struct NearBlocks {
  int per_edge = 0;
  std::vector<uint8_t> refine;        // trace the block's cells
  std::vector<uint8_t> hit;           // its coarse sample hit
  std::vector<int> coarse_cell;       // the cell its coarse sample fell in, or -1 (none yet)
  std::vector<Vec3f> grazing_sample;  // its coarse sample when it fell within the grazing band, else 0

  void reset(int blocks_per_edge) {
    per_edge = blocks_per_edge;
    size_t count = size_t(6 * per_edge * per_edge);
    refine.assign(count, 0);
    hit.assign(count, 0);
    coarse_cell.assign(count, -1);
    grazing_sample.assign(count, Vec3f());
  }
  size_t index(int face, int bj, int bi) const { return size_t((face * per_edge + bj) * per_edge + bi); }
};

// One thread's working storage, reused from point to point.
struct NearScratch {
  std::vector<Ray> rays;
  std::vector<int> ray_cell;  // the block or cell of each ray
  std::vector<uint8_t> hit;
  std::vector<float> t_hit;  // the harmonic-distance rays' hits
  NearBlocks blocks;
};

struct NearTally {
  uint64_t rays = 0, empty = 0, tests = 0;
};

// The harmonic mean distance to the geometry around p within r_near, from
// kHarmonicRays cosine-distributed rays (a rotated Hammersley set) with
// nearest hits: it limits how far a record is read (sharing) and how far a
// record or lone point reads and is read (smoothing). Cosine-weighted, so
// that grazing hits on the point's own curved surface do not dominate.
float measure_harmonic(const CacheContext& ctx, const NearPoint& pt, std::vector<float>& t_hit, Ray* rays) {
  cosine_ray_set(pt.origin, pt.nrm, hash_combine(ctx.options.seed ^ kHarmonicSeed, pt.p), kHarmonicRays, pt.r_near,
                 rays);
  t_hit.resize(kHarmonicRays);
  ctx.scene.intersect(rays, kHarmonicRays, t_hit.data());
  double inverse = 0;
  for (uint32_t i = 0; i < kHarmonicRays; ++i)
    inverse += 1.0 / double(std::fmax(std::fmin(t_hit[i], pt.r_near), 1e-6f * pt.r_near));
  return float(double(kHarmonicRays) / inverse);
}

// The harmonic-distance rays are near-field samples too: the first one in a
// block is its coarse sample (and its cell's sample if it is refined).
// Cosine-distributed, so it estimates the cell's cosine-weighted visibility,
// which is what the cell contributes. Rays within the grazing band are left
// out: the cosine density puts almost none there (docs/cache.md).
void seed_blocks_from_harmonic(const CacheContext& ctx, const NearPoint& pt, const Ray* harmonic_rays,
                               const std::vector<float>& t_hit, NearBlocks& blocks) {
  const int R = ctx.R, span = ctx.span;
  for (uint32_t i = 0; i < kHarmonicRays; ++i) {
    const Vec3f& d = harmonic_rays[i].direction;
    if (!(dot(d, pt.nrm) > kGrazingElevation)) continue;
    int cell = ctx.cells.cell_of(d);
    if (!test_bit(pt.hemisphere, cell)) continue;
    int face = cell / (R * R), row = (cell / R) % R, column = cell % R;
    size_t block = blocks.index(face, row / span, column / span);
    if (blocks.coarse_cell[block] >= 0) continue;  // an earlier ray fell in this block
    blocks.coarse_cell[block] = cell;
    blocks.hit[block] = t_hit[i] < pt.r_near;
  }
}

// One short ray per block of span x span cells that holds a hemisphere cell
// and no harmonic-distance sample; marks the blocks that hit.
uint64_t trace_coarse_pass(const CacheContext& ctx, const NearPoint& pt, NearScratch& scratch) {
  const int R = ctx.R, span = ctx.span;
  NearBlocks& blocks = scratch.blocks;
  scratch.rays.clear();
  scratch.ray_cell.clear();
  for (int f = 0; f < 6; ++f)
    for (int bj = 0; bj < blocks.per_edge; ++bj)
      for (int bi = 0; bi < blocks.per_edge; ++bi) {
        int cell0 = (f * R + bj * span) * R + bi * span;
        bool any = false;
        for (int dj = 0; dj < span; ++dj)
          for (int di = 0; di < span; ++di) any |= test_bit(pt.hemisphere, cell0 + dj * R + di);
        if (!any) continue;
        size_t block = blocks.index(f, bj, bi);
        if (blocks.coarse_cell[block] >= 0) continue;  // a harmonic-distance ray fell in it
        if (span == 1) {
          blocks.refine[block] = 1;  // no coarse level: trace every cell
          continue;
        }
        float a = hash_float(ctx.options.seed, pt.p, block, kNearBlock);
        float b = hash_float(ctx.options.seed, pt.p, block, kNearBlock + 16);
        Vec3f d = ctx.cells.block_direction(cell0, span, a, b);
        float elevation = dot(d, pt.nrm);
        if (elevation <= 0.0f) {
          blocks.refine[block] = 1;  // sample fell below the horizon: decide per cell
          continue;
        }
        // The sample is uniform within the cell it falls in, so it is that
        // cell's own sample if the block is refined. Within the grazing band
        // the fine pass aims a grazing ray in its azimuth instead, as it does
        // with its own samples: drawing a fresh sample there would favour the
        // part of the cell above the band.
        blocks.coarse_cell[block] = ctx.cells.cell_in_block(cell0, span, a, b);
        if (elevation <= kGrazingElevation) blocks.grazing_sample[block] = d;
        scratch.rays.push_back({pt.origin, 0.0f, d, pt.r_near});
        scratch.ray_cell.push_back(int(block));
      }
  scratch.hit.resize(scratch.rays.size());
  ctx.scene.occluded(scratch.rays.data(), scratch.rays.size(), scratch.hit.data());
  for (size_t r = 0; r < scratch.rays.size(); ++r)
    if (scratch.hit[r]) blocks.hit[size_t(scratch.ray_cell[r])] = 1;
  return scratch.rays.size();
}

// A block that hit is refined with its neighbours on the same face, since an
// occluder's edge may pass into them between samples.
void refine_around_hits(NearBlocks& blocks) {
  for (int f = 0; f < 6; ++f)
    for (int bj = 0; bj < blocks.per_edge; ++bj)
      for (int bi = 0; bi < blocks.per_edge; ++bi) {
        if (!blocks.hit[blocks.index(f, bj, bi)]) continue;
        for (int dj = -1; dj <= 1; ++dj)
          for (int di = -1; di <= 1; ++di) {
            int nj = bj + dj, ni = bi + di;
            if (nj < 0 || ni < 0 || nj >= blocks.per_edge || ni >= blocks.per_edge) continue;
            blocks.refine[blocks.index(f, nj, ni)] = 1;
          }
      }
}

// One short ray per hemisphere cell of the refined blocks (a cell whose
// coarse sample was traced keeps that sample's answer); sets the blocked bits.
uint64_t trace_fine_pass(const CacheContext& ctx, const NearPoint& pt, NearScratch& scratch) {
  const int R = ctx.R, span = ctx.span;
  const NearBlocks& blocks = scratch.blocks;
  scratch.rays.clear();
  scratch.ray_cell.clear();
  for (int f = 0; f < 6; ++f)
    for (int bj = 0; bj < blocks.per_edge; ++bj)
      for (int bi = 0; bi < blocks.per_edge; ++bi) {
        size_t block = blocks.index(f, bj, bi);
        if (!blocks.refine[block]) continue;
        for (int dj = 0; dj < span; ++dj)
          for (int di = 0; di < span; ++di) {
            int cell = (f * R + bj * span + dj) * R + bi * span + di;
            if (!test_bit(pt.hemisphere, cell)) continue;
            const bool coarse_sample = cell == blocks.coarse_cell[block];
            if (coarse_sample && blocks.grazing_sample[block] == Vec3f()) {  // traced in the coarse pass
              if (blocks.hit[block]) set_bit(pt.blocked, cell);
              continue;
            }
            Vec3f d = coarse_sample ? blocks.grazing_sample[block]
                                    : ctx.cells.direction(cell, hash_float(ctx.options.seed, pt.p, cell, kNearCell),
                                                          hash_float(ctx.options.seed, pt.p, cell, kNearCell + 16));
            // A cell that straddles the horizon gets a grazing ray in the same
            // azimuth when its sample fell below: light from there is grazing.
            if (dot(d, pt.nrm) <= kGrazingElevation) d = grazing_direction(d, pt.nrm);
            scratch.rays.push_back({pt.origin, 0.0f, d, pt.r_near});
            scratch.ray_cell.push_back(cell);
          }
      }
  scratch.hit.resize(scratch.rays.size());
  ctx.scene.occluded(scratch.rays.data(), scratch.rays.size(), scratch.hit.data());
  for (size_t r = 0; r < scratch.rays.size(); ++r)
    if (scratch.hit[r]) set_bit(pt.blocked, scratch.ray_cell[r]);
  return scratch.rays.size();
}

// Point p's hemisphere mask and near field.
void trace_point_near_field(const CacheContext& ctx, size_t p, const CornerUses& uses, const BufferStore& store,
                            NearFields& near, NearScratch& scratch, NearTally& tally) {
  const Vec3f& nrm = ctx.points.normal[p];
  ctx.cells.hemisphere_mask(nrm, &near.hemisphere[near.word(p)]);
  NearPoint pt{p,
               ctx.points.position[p],
               nrm,
               Vec3f(),
               near_radius(ctx, uses, store, p),
               &near.hemisphere[near.word(p)],
               &near.blocked[near.word(p)]};
  near.radius[p] = pt.r_near;
  float offset = ray_offset_distance(pt.x, ctx.frame.radius);
  ++tally.tests;
  if (!ctx.bvh.any_above_horizon(pt.x, nrm, pt.r_near, ctx.options.sin_horizon, 4.0f * offset, kNearTestNodes)) {
    ++tally.empty;
    near.empty[p] = 1;
    near.harmonic_distance[p] = pt.r_near;
    return;
  }
  pt.origin = offset_ray_origin(pt.x, nrm, ctx.frame.radius);
  Ray harmonic_rays[kHarmonicRays];
  near.harmonic_distance[p] = measure_harmonic(ctx, pt, scratch.t_hit, harmonic_rays);
  tally.rays += kHarmonicRays;
  scratch.blocks.reset(ctx.R / ctx.span);
  if (ctx.span > 1) seed_blocks_from_harmonic(ctx, pt, harmonic_rays, scratch.t_hit, scratch.blocks);
  tally.rays += trace_coarse_pass(ctx, pt, scratch);
  refine_around_hits(scratch.blocks);
  tally.rays += trace_fine_pass(ctx, pt, scratch);
}

// What tracing wrote of one point besides its masks, as MPI ranks exchange it.
struct NearScalars {
  float radius, harmonic_distance;
  uint32_t empty;
};

// MPI ranks traced the listed points [begin, end) each: every rank gets
// every listed point's masks, radius, harmonic distance and empty flag.
void exchange_near_fields(const CacheContext& ctx, const StageShare& stage, NearFields& near) {
  const size_t W = size_t(near.words), count = stage.listed.size();
  std::vector<uint64_t> masks(count * 2 * W);
  std::vector<NearScalars> scalars(count);
  for (size_t i = stage.begin; i < stage.end; ++i) {
    const size_t p = stage.listed[i];
    std::copy_n(&near.hemisphere[near.word(p)], W, &masks[i * 2 * W]);
    std::copy_n(&near.blocked[near.word(p)], W, &masks[i * 2 * W + W]);
    scalars[i] = {near.radius[p], near.harmonic_distance[p], near.empty[p]};
  }
  exchange_slices(ctx.share, masks, stage.begin * 2 * W, stage.end * 2 * W);
  exchange_slices(ctx.share, scalars, stage.begin, stage.end);
  for (size_t i = 0; i < count; ++i) {
    if (i >= stage.begin && i < stage.end) continue;  // this rank's own are in place
    const size_t p = stage.listed[i];
    std::copy_n(&masks[i * 2 * W], W, &near.hemisphere[near.word(p)]);
    std::copy_n(&masks[i * 2 * W + W], W, &near.blocked[near.word(p)]);
    near.radius[p] = scalars[i].radius;
    near.harmonic_distance[p] = scalars[i].harmonic_distance;
    near.empty[p] = uint8_t(scalars[i].empty);
  }
}

}  // namespace

NearFields make_near_fields(const CacheContext& ctx) {
  NearFields near;
  near.words = ctx.W;
  near.slot.assign(ctx.n, UINT32_MAX);
  near.empty.assign(ctx.n, 0);
  near.radius.assign(ctx.n, 0.0f);
  near.harmonic_distance.assign(ctx.n, INFINITY);
  return near;
}

float near_radius(const CacheContext& ctx, const CornerUses& uses, const BufferStore& store, size_t p) {
  float r_near = 0;
  for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u) {
    const Buffer& buf = store.buffers[uses.uses[u].key];
    r_near = std::fmax(r_near, buf.t_start + length(buf.position - ctx.points.position[p]));
  }
  return std::fmin(r_near, ctx.options.max_distance);
}

void trace_near_fields(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                       const BufferStore& store, NearFields& near, CacheCounters& counters,
                       const ProgressCallback& progress) {
  for (size_t p = 0; p < ctx.n; ++p)
    if (selected[p] && near.slot[p] == UINT32_MAX) near.slot[p] = near.traced++;
  near.blocked.resize(size_t(near.traced) * size_t(near.words), 0);
  near.hemisphere.resize(size_t(near.traced) * size_t(near.words), 0);
  // MPI ranks: a contiguous range of the selected points each (stage_share.h).
  const StageShare stage = share_stage(ctx, selected);
  const uint64_t rays_before = counters.rays_near, empty_before = counters.near_empty,
                 tests_before = counters.box_tests;
  ProgressCounter counter(progress, "near field", ctx.n);
  parallel_for(ctx.n, 256, [&](size_t b, size_t e) {
    enable_fast_float_mode();
    NearScratch scratch;
    NearTally tally;
    for (size_t p = b; p < e; ++p)
      if (stage.mine[p]) trace_point_near_field(ctx, p, uses, store, near, scratch, tally);
    counters.rays_near += tally.rays;
    counters.near_empty += tally.empty;
    counters.box_tests += tally.tests;
    counter.add(e - b);
  });
  if (!ctx.share.exchanges()) return;
  exchange_near_fields(ctx, stage, near);
  add_other_ranks(ctx.share, counters.rays_near, rays_before);
  add_other_ranks(ctx.share, counters.near_empty, empty_before);
  add_other_ranks(ctx.share, counters.box_tests, tests_before);
}

}  // namespace aobox
