#include "cache/buffers.h"

#include <cmath>

#include "cache/cache_sampling.h"
#include "core/parallel.h"

namespace aobox {

namespace {

// A buffer whose traced cells mostly hit back faces sits inside a closed
// solid: decided on the first pass that samples at least kInsideMinCells
// rays, from the nearest hits of at most kInsideProbeCells of them.
constexpr float kInsideFraction = 0.5f;
constexpr uint32_t kInsideMinCells = 8;
constexpr size_t kInsideProbeCells = 16;

using NeededCells = std::vector<std::atomic<uint64_t>>;

// Per buffer, W words: the cells some selected point needs that no pass has traced.
void mark_needed_cells(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                       const NearFields& near, const BufferStore& store, NeededCells& needed) {
  const size_t W = size_t(ctx.W);
  parallel_for(ctx.n, 1024, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p) {
      if (!selected[p]) continue;
      for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u) {
        const CornerUse& use = uses.uses[u];
        if (!(use.weight > 0)) continue;
        for (size_t w = 0; w < W; ++w) {
          uint64_t bits = near.hemisphere[near.word(p) + w] & ~near.blocked[near.word(p) + w] &
                          ~store.traced_bits[size_t(use.key) * W + w];
          if (bits) needed[size_t(use.key) * W + w].fetch_or(bits, std::memory_order_relaxed);
        }
      }
    }
  });
}

// One thread's working storage for tracing buffers.
struct BufferScratch {
  std::vector<Ray> rays;
  std::vector<int> ray_cell;
  std::vector<float> t_hit, probe_t;
  std::vector<uint32_t> tri, probe_tri;
  std::vector<Ray> probe_rays;
  std::vector<uint8_t> occluded;
};

// The rays of buffer bi's needed cells: cell_rays points of a Hammersley set
// in the cell, rotated per corner and cell. A buffer that reaches nothing has
// its needed cells set open without rays. Returns the cells traced.
uint64_t make_buffer_rays(const CacheContext& ctx, size_t bi, const NeededCells& needed, BufferStore& store,
                          BufferScratch& scratch) {
  const Buffer& buf = store.buffers[bi];
  const size_t W = size_t(ctx.W);
  const int cell_rays = ctx.options.cell_rays;
  const bool open_untraced = BufferStore::reaches_nothing(buf);
  uint64_t cells = 0;
  scratch.rays.clear();
  scratch.ray_cell.clear();
  for (int c = 0; c < ctx.cell_count; ++c) {
    if (!((needed[bi * W + size_t(c >> 6)].load(std::memory_order_relaxed) >> (c & 63)) & 1u)) continue;
    if (open_untraced) {  // every ray escapes: decided without tracing
      set_bit(&store.traced_bits[bi * W], c);
      set_bit(&store.open_bits[bi * W], c);
      store.open_rays[bi * size_t(ctx.cell_count) + size_t(c)] = uint8_t(cell_rays);
      continue;
    }
    float shift_u = hash_float(ctx.options.seed, store.keys[bi], c, kBufferCell);
    float shift_v = hash_float(ctx.options.seed, store.keys[bi], c, kBufferCell + 16);
    for (int k = 0; k < cell_rays; ++k) {
      float u = shift_u, v = shift_v;  // one ray: a jittered point
      if (cell_rays > 1) rotated_hammersley(uint32_t(k), uint32_t(cell_rays), shift_u, shift_v, u, v);
      scratch.rays.push_back({buf.position, buf.t_start, ctx.cells.direction(c, u, v), buf.t_far});
      scratch.ray_cell.push_back(c);
    }
    set_bit(&store.traced_bits[bi * W], c);
    ++cells;
  }
  return cells;
}

// Traces the rays: nearest hits with a maximum distance (hit offsets are
// kept), otherwise the cheaper occlusion query, with nearest hits only on a
// spread subset of kInsideProbeCells for the inside-a-solid test unless an
// earlier pass decided it. Fills t_hit (INFINITY: escaped) and tri
// (UINT32_MAX: no triangle known); returns the rays whose triangle is known.
size_t trace_buffer_rays(const CacheContext& ctx, bool test_inside, BufferScratch& s) {
  const size_t count = s.rays.size();
  s.t_hit.resize(count);
  s.tri.assign(count, UINT32_MAX);
  if (ctx.options.bounded || (test_inside && count <= kInsideProbeCells)) {
    ctx.scene.intersect(s.rays.data(), count, s.t_hit.data(), s.tri.data());
    return count;
  }
  s.occluded.resize(count);
  ctx.scene.occluded(s.rays.data(), count, s.occluded.data());
  for (size_t r = 0; r < count; ++r) s.t_hit[r] = s.occluded[r] ? 1.0f : INFINITY;
  if (!test_inside) return 0;
  size_t stride = count / kInsideProbeCells;
  s.probe_rays.clear();
  for (size_t r = 0; r < count; r += stride) s.probe_rays.push_back(s.rays[r]);
  s.probe_t.resize(s.probe_rays.size());
  s.probe_tri.resize(s.probe_rays.size());
  ctx.scene.intersect(s.probe_rays.data(), s.probe_rays.size(), s.probe_t.data(), s.probe_tri.data());
  for (size_t k = 0, r = 0; k < s.probe_rays.size(); ++k, r += stride) s.tri[r] = s.probe_tri[k];
  return s.probe_rays.size();
}

// Stores the traced rays' results in buffer bi: open bits, escaped counts
// and, with a maximum distance, hit offsets. Returns the rays that hit a
// back face among those whose triangle is known.
uint32_t store_buffer_results(const CacheContext& ctx, size_t bi, bool test_inside, const BufferScratch& s,
                              BufferStore& store) {
  const auto& triangles = ctx.scene.triangles();
  const auto& positions = ctx.scene.local_positions();
  const size_t cell_rays = size_t(ctx.options.cell_rays);
  uint64_t* open = &store.open_bits[bi * size_t(ctx.W)];
  uint8_t* escaped = &store.open_rays[bi * size_t(ctx.cell_count)];
  uint32_t back = 0;
  for (size_t r = 0; r < s.rays.size(); ++r) {
    if (ctx.options.bounded)  // rays of a cell are consecutive: r % cell_rays is the ray's index in its cell
      store.hit_offset[store.hit_base[bi] + size_t(s.ray_cell[r]) * cell_rays + r % cell_rays] =
          std::isfinite(s.t_hit[r]) ? s.rays[r].direction * s.t_hit[r] : Vec3f(INFINITY, 0.0f, 0.0f);
    if (!std::isfinite(s.t_hit[r])) {
      set_bit(open, s.ray_cell[r]);
      ++escaped[s.ray_cell[r]];
      continue;
    }
    if (test_inside && s.tri[r] != UINT32_MAX) {
      const auto& t = triangles[s.tri[r]];
      Vec3f ng = cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
      if (dot(ng, s.rays[r].direction) > 0) ++back;
    }
  }
  return back;
}

// Decided once, on the first pass that samples enough cells. Returns whether
// the buffer was found inside a solid now.
bool decide_inside_solid(size_t bi, size_t sampled, uint32_t back_faces, BufferStore& store) {
  if (sampled < kInsideMinCells) return false;
  store.inside_decided[bi] = 1;
  if (!(float(back_faces) > kInsideFraction * float(sampled))) return false;
  store.buffers[bi].inside = true;
  return true;
}

// The first hit offset of buffers [begin, end) (their offsets are
// contiguous: bases grow with the buffer index, kNoHits aside).
size_t first_hit_offset(const BufferStore& store, size_t begin) {
  for (size_t b = begin; b < store.hit_base.size(); ++b)
    if (store.hit_base[b] != BufferStore::kNoHits) return store.hit_base[b];
  return store.hit_offset.size();
}

// MPI ranks trace the buffers [begin, end) each and exchange all that
// tracing wrote of them: every buffer's state lives in its own slices.
void exchange_traced_buffers(const CacheContext& ctx, size_t begin, size_t end, BufferStore& store) {
  const WorkShare& share = ctx.share;
  const size_t W = size_t(ctx.W), cells = size_t(ctx.cell_count);
  exchange_slices(share, store.buffers, begin, end);
  exchange_slices(share, store.inside_decided, begin, end);
  exchange_slices(share, store.traced_bits, begin * W, end * W);
  exchange_slices(share, store.open_bits, begin * W, end * W);
  exchange_slices(share, store.open_rays, begin * cells, end * cells);
  if (ctx.options.bounded)
    exchange_slices(share, store.hit_offset, first_hit_offset(store, begin), first_hit_offset(store, end));
}

}  // namespace

void grow_buffer_storage(const CacheContext& ctx, BufferStore& store) {
  const size_t count = store.buffers.size();
  store.open_bits.resize(count * size_t(ctx.W), 0);
  store.traced_bits.resize(count * size_t(ctx.W), 0);
  store.open_rays.resize(count * size_t(ctx.cell_count), 0);
  if (ctx.options.bounded) {
    size_t stored = store.hit_offset.size();
    for (size_t b = store.hit_base.size(); b < count; ++b) {
      store.hit_base.push_back(BufferStore::reaches_nothing(store.buffers[b]) ? BufferStore::kNoHits : stored);
      if (store.hit_base.back() != BufferStore::kNoHits)
        stored += size_t(ctx.cell_count) * size_t(ctx.options.cell_rays);
    }
    store.hit_offset.resize(stored);
  }
  store.inside_decided.resize(count, 0);
}

void trace_buffers(const CacheContext& ctx, const PointSelection& selected, const CornerUses& uses,
                   const NearFields& near, BufferStore& store, CacheCounters& counters,
                   const ProgressCallback& progress) {
  NeededCells needed(store.size() * size_t(ctx.W));
  for (auto& w : needed) w.store(0, std::memory_order_relaxed);
  mark_needed_cells(ctx, selected, uses, near, store, needed);
  // MPI ranks: a contiguous range of the buffers each (docs/scaling.md).
  const auto [first, last] =
      ctx.share.exchanges() ? ctx.share.range(store.size()) : std::make_pair(size_t(0), store.size());
  ProgressCounter counter(progress, "buffers", last - first);
  std::atomic<uint64_t> cells_traced{0}, rays_buffer{0}, buffers_inside{0};
  parallel_for(last - first, 16, [&, first = first](size_t b, size_t e) {
    enable_fast_float_mode();
    BufferScratch scratch;
    uint64_t cells = 0, rays = 0, inside = 0;
    for (size_t bi = first + b; bi < first + e; ++bi) {
      cells += make_buffer_rays(ctx, bi, needed, store, scratch);
      if (scratch.rays.empty()) continue;
      const bool test_inside = !store.inside_decided[bi];
      size_t sampled = trace_buffer_rays(ctx, test_inside, scratch);
      rays += scratch.rays.size();
      uint32_t back = store_buffer_results(ctx, bi, test_inside, scratch, store);
      if (test_inside) inside += decide_inside_solid(bi, sampled, back, store);
    }
    cells_traced += cells;
    rays_buffer += rays;
    buffers_inside += inside;
    counter.add(e - b);
  });
  exchange_traced_buffers(ctx, first, last, store);
  counters.cells_traced += sum_over_ranks(ctx.share, cells_traced);
  counters.rays_buffer += sum_over_ranks(ctx.share, rays_buffer);
  counters.buffers_inside += sum_over_ranks(ctx.share, buffers_inside);
}

}  // namespace aobox
