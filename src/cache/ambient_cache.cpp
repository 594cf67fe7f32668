#include "cache/ambient_cache.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "cache/ambient_octree.h"
#include "cache/cube_cells.h"
#include "cache/triangle_bvh.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "core/timer.h"
#include "reference/monte_carlo.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {

constexpr float kSqrt3 = 1.7320508f;
// A corner this far (x box size) behind a point's tangent plane still counts
// as in front: its rays start rho box sizes out, so so shallow a depth hides
// at most the cells within asin(1e-3 / rho) of the horizon.
constexpr float kBehindTolerance = 1e-3f;
// Points are processed in blocks of this many so that per-block outputs can
// be concatenated in index order (determinism at any thread count).
constexpr size_t kBlock = 2048;
// A buffer whose traced cells mostly hit back faces sits inside a closed solid.
constexpr float kInsideFraction = 0.5f;
constexpr uint32_t kInsideMinCells = 8;
// Weights below this (of a full box's 1) leave a point to the fallback.
constexpr float kMinWeight = 1e-4f;

// Random-number domains, so that no two uses of a hash collide.
enum Domain : uint64_t { kNearCell = 1, kNearBlock = 2, kBufferCell = 3 };

struct CornerUse {
  uint64_t key;    // lattice key, later replaced by the buffer index
  float weight;    // tent weight of the gathering box
  uint32_t depth;  // depth of the box through which it was gathered
};

struct Buffer {
  Vec3f position;
  float t_start = 0;   // rays start here: rho x the smallest box using the corner
  float t_far = INFINITY;
  bool inside = false;
};

template <typename Item, typename Fn>
void build_csr(size_t count, std::vector<uint32_t>& offsets, std::vector<Item>& items, Fn&& produce) {
  size_t blocks = (count + kBlock - 1) / kBlock;
  std::vector<std::vector<Item>> per_block(blocks);
  std::vector<std::vector<uint32_t>> per_block_counts(blocks);
  parallel_for(blocks, 1, [&](size_t b, size_t e) {
    for (size_t blk = b; blk < e; ++blk) {
      size_t begin = blk * kBlock, end = std::min(count, begin + kBlock);
      for (size_t i = begin; i < end; ++i) {
        size_t before = per_block[blk].size();
        produce(i, per_block[blk]);
        per_block_counts[blk].push_back(uint32_t(per_block[blk].size() - before));
      }
    }
  });
  offsets.assign(count + 1, 0);
  size_t total = 0;
  for (auto& v : per_block) total += v.size();
  items.clear();
  items.reserve(total);
  size_t i = 0;
  for (size_t blk = 0; blk < blocks; ++blk) {
    items.insert(items.end(), per_block[blk].begin(), per_block[blk].end());
    for (uint32_t c : per_block_counts[blk]) {
      offsets[i + 1] = offsets[i] + c;
      ++i;
    }
    std::vector<Item>().swap(per_block[blk]);
  }
}

float hash_float(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return to_unit_float(hash_combine(hash_combine(a, b), hash_combine(c, d)));
}

}  // namespace

CacheOptions cache_preset(const std::string& quality) {
  CacheOptions o;
  if (quality == "fast") {
    o.box_size = 16;
    o.buffer_resolution = 6;
  } else if (quality == "default" || quality.empty()) {
  } else if (quality == "accurate") {
    o.box_size = 4;
    o.buffer_resolution = 12;
  } else {
    throw Error(ErrorCode::usage, "--quality must be fast, default or accurate, got '" + quality + "'");
  }
  return o;
}

std::map<std::string, double> CacheStats::as_map() const {
  std::map<std::string, double> m = {
      {"boxes", double(boxes)},
      {"max_depth", double(max_depth)},
      {"buffers", double(buffers)},
      {"buffers_inside_solid", double(buffers_inside)},
      {"cells_traced", double(cells_traced)},
      {"cells_possible", double(cells_possible)},
      {"rays_buffer", double(rays_buffer)},
      {"rays_near", double(rays_near)},
      {"rays_segment", double(rays_segment)},
      {"rays_fallback", double(rays_fallback)},
      {"box_tests", double(box_tests)},
      {"points", double(points)},
      {"points_near_empty", double(points_near_empty)},
      {"points_fallback", double(points_fallback)},
      {"points_without_normal", double(points_without_normal)},
      {"seconds_octree", seconds_octree},
      {"seconds_gather", seconds_gather},
      {"seconds_near", seconds_near},
      {"seconds_buffers", seconds_buffers},
      {"seconds_evaluate", seconds_evaluate},
      {"seconds_fallback", seconds_fallback},
  };
  for (size_t d = 0; d < boxes_per_depth.size(); ++d)
    if (boxes_per_depth[d]) m["boxes_depth_" + std::to_string(d)] = double(boxes_per_depth[d]);
  return m;
}

std::vector<float> bake_cache(const TracedScene& scene, const SamplePoints& points, const CacheOptions& options,
                              const ProgressCallback& progress, CacheStats* stats_out) {
  CacheStats stats;
  const size_t n = points.size();
  const SceneFrame& frame = scene.frame();
  const float rho = std::fmax(options.near_factor, 0.0f);
  const float max_distance = options.max_distance > 0 ? options.max_distance : INFINITY;
  const bool bounded = std::isfinite(max_distance);
  const float sin_horizon = std::sin(std::clamp(options.horizon_degrees, 0.0f, 45.0f) * kPi / 180.0f);
  CubeCells cells(options.buffer_resolution);
  const int R = cells.resolution(), W = cells.words(), cell_count = cells.count();
  // Near rays are first traced per block of 2 x 2 cells, refined where they hit.
  const int span = (R % 2 == 0 && R >= 4) ? 2 : 1;
  std::vector<float> result(n, 0.0f);
  stats.points = n;

  // --- Phase 1: ambient boxes ------------------------------------------------
  Stopwatch clock;
  TriangleBvh bvh(scene.local_positions(), scene.triangles());
  OctreeOptions octree_options;
  octree_options.box_size = options.box_size;
  octree_options.refine_tolerance = options.refine_tolerance;
  octree_options.refine_facing = options.refine_facing;
  AmbientOctree octree(points, bvh, octree_options);
  stats.boxes = octree.leaves().size();
  for (const auto& leaf : octree.leaves()) {
    if (stats.boxes_per_depth.size() <= leaf.depth) stats.boxes_per_depth.resize(leaf.depth + 1, 0);
    ++stats.boxes_per_depth[leaf.depth];
    stats.max_depth = std::max(stats.max_depth, leaf.depth);
  }
  stats.box_tests += octree.box_tests();
  stats.seconds_octree = clock.seconds();

  // --- Phase 2: gather corners over the mesh neighbourhood --------------------
  // For each point, the corners of its own box and of its neighbours' boxes,
  // each with the tent weight of the box it came from; only corners in front
  // of the point's tangent plane.
  clock.restart();
  std::vector<uint32_t> use_offsets;
  std::vector<CornerUse> uses;
  build_csr(n, use_offsets, uses, [&](size_t p, std::vector<CornerUse>& out) {
    uint32_t own = octree.leaf_of(p);
    if (own == UINT32_MAX) return;
    const Vec3f& x = points.position[p];
    const Vec3f& nrm = points.normal[p];
    size_t first = out.size();
    uint32_t boxes[64];
    int box_count = 0;
    boxes[box_count++] = own;
    for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1] && box_count < 64; ++i) {
      uint32_t b = octree.leaf_of(points.neighbors[i]);
      if (b == UINT32_MAX || std::find(boxes, boxes + box_count, b) != boxes + box_count) continue;
      boxes[box_count++] = b;
    }
    for (int bi = 0; bi < box_count; ++bi) {
      const auto& leaf = octree.leaves()[boxes[bi]];
      float size = octree.leaf_size(leaf);
      for (int c = 0; c < 8; ++c) {
        uint64_t key = octree.corner_key(leaf, c);
        Vec3f cp = octree.corner_position(key);
        Vec3f d = abs(cp - x);
        float w = std::fmax(0.0f, 1.0f - d.x / size) * std::fmax(0.0f, 1.0f - d.y / size) *
                  std::fmax(0.0f, 1.0f - d.z / size);
        if (!(w > 0.0f)) continue;
        if (dot(nrm, cp - x) < -kBehindTolerance * size) continue;
        bool seen = false;
        for (size_t k = first; k < out.size(); ++k)
          if (out[k].key == key && out[k].depth == leaf.depth) seen = true;
        if (!seen) out.push_back({key, w, leaf.depth});
      }
    }
  });

  // Buffers: one per distinct corner key, in key order.
  std::vector<uint64_t> keys(uses.size());
  for (size_t i = 0; i < uses.size(); ++i) keys[i] = uses[i].key;
  tbb::parallel_sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  std::vector<Buffer> buffers(keys.size());
  std::vector<uint32_t> deepest(keys.size(), 0), shallowest(keys.size(), AmbientOctree::kMaxDepth);
  for (CornerUse& u : uses) {
    uint32_t b = uint32_t(std::lower_bound(keys.begin(), keys.end(), u.key) - keys.begin());
    u.key = b;
    deepest[b] = std::max(deepest[b], u.depth);
    shallowest[b] = std::min(shallowest[b], u.depth);
  }
  float root_size = octree.leaves().empty() ? 1.0f : octree.leaf_size({0, 0, 0, 0});
  for (size_t b = 0; b < keys.size(); ++b) {
    buffers[b].position = octree.corner_position(keys[b]);
    buffers[b].t_start = rho * root_size / float(1u << deepest[b]);
    // A point reads a corner at most a gathering box's diagonal away.
    float reach = 2.0f * kSqrt3 * root_size / float(1u << shallowest[b]);
    buffers[b].t_far = bounded ? max_distance + reach : INFINITY;
  }
  stats.buffers = buffers.size();
  stats.seconds_gather = clock.seconds();

  // --- Phase 3: each point's near field ---------------------------------------
  clock.restart();
  std::vector<uint64_t> near_blocked(n * size_t(W), 0);   // near rays that hit
  std::vector<uint64_t> hemisphere(n * size_t(W), 0);     // cells with n.F > 0
  std::vector<uint8_t> near_empty(n, 0);
  std::atomic<uint64_t> rays_near{0}, rays_segment{0}, empty_count{0}, box_tests{0};
  {
    ProgressCounter counter(progress, "near field", n);
    parallel_for(n, 256, [&](size_t b, size_t e) {
      enable_fast_float_mode();
      std::vector<Ray> rays;
      std::vector<int> ray_cell;
      std::vector<uint8_t> hit;
      std::vector<uint8_t> refine;
      uint64_t local_near = 0, local_segment = 0, local_empty = 0, local_tests = 0;
      for (size_t p = b; p < e; ++p) {
        const Vec3f& nrm = points.normal[p];
        if (octree.leaf_of(p) == UINT32_MAX) continue;
        uint64_t* hemi = &hemisphere[p * size_t(W)];
        uint64_t* blocked = &near_blocked[p * size_t(W)];
        cells.hemisphere_mask(nrm, hemi);
        const Vec3f& x = points.position[p];
        float r_near = 0;
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
          const Buffer& buf = buffers[uses[u].key];
          r_near = std::fmax(r_near, buf.t_start + length(buf.position - x));
        }
        r_near = std::fmin(r_near, max_distance);
        float offset = ray_offset_distance(x, frame.radius);
        ++local_tests;
        if (!bvh.any_above_horizon(x, nrm, r_near, sin_horizon, 4.0f * offset)) {
          near_empty[p] = 1;
          ++local_empty;
          continue;
        }
        Vec3f origin = offset_ray_origin(x, nrm, frame.radius);
        // Coarse pass: one short ray per block of span x span cells.
        int blocks_per_edge = R / span;
        refine.assign(size_t(6 * blocks_per_edge * blocks_per_edge), 0);
        rays.clear();
        ray_cell.clear();
        for (int f = 0; f < 6; ++f)
          for (int bj = 0; bj < blocks_per_edge; ++bj)
            for (int bi = 0; bi < blocks_per_edge; ++bi) {
              int cell0 = (f * R + bj * span) * R + bi * span;
              bool any = false;
              for (int dj = 0; dj < span; ++dj)
                for (int di = 0; di < span; ++di) any |= test_bit(hemi, cell0 + dj * R + di);
              if (!any) continue;
              int block = (f * blocks_per_edge + bj) * blocks_per_edge + bi;
              if (span == 1) {
                refine[size_t(block)] = 1;  // no coarse level: trace every cell
                continue;
              }
              Vec3f d = cells.block_direction(cell0, span, hash_float(options.seed, p, block, kNearBlock),
                                              hash_float(options.seed, p, block, kNearBlock + 16));
              if (dot(d, nrm) <= 0.0f) {
                refine[size_t(block)] = 1;  // sample fell below the horizon: decide per cell
                continue;
              }
              rays.push_back({origin, 0.0f, d, r_near});
              ray_cell.push_back(block);
            }
        hit.resize(rays.size());
        scene.occluded(rays.data(), rays.size(), hit.data());
        local_near += rays.size();
        // A block that hit is refined with its neighbours on the same face,
        // since an occluder's edge may pass into them between samples.
        std::vector<uint8_t> hit_block(refine.size(), 0);
        for (size_t r = 0; r < rays.size(); ++r)
          if (hit[r]) hit_block[size_t(ray_cell[r])] = 1;
        if (!options.near_refine) {
          // Coarse near field only: a hit blocks its whole block.
          for (size_t r = 0; r < rays.size(); ++r) {
            if (!hit[r]) continue;
            int block = ray_cell[r], f = block / (blocks_per_edge * blocks_per_edge);
            int bj = (block / blocks_per_edge) % blocks_per_edge, bi = block % blocks_per_edge;
            for (int dj = 0; dj < span; ++dj)
              for (int di = 0; di < span; ++di) set_bit(blocked, (f * R + bj * span + dj) * R + bi * span + di);
          }
          std::fill(hit_block.begin(), hit_block.end(), uint8_t(0));
        }
        for (int f = 0; f < 6; ++f)
          for (int bj = 0; bj < blocks_per_edge; ++bj)
            for (int bi = 0; bi < blocks_per_edge; ++bi) {
              if (!hit_block[size_t((f * blocks_per_edge + bj) * blocks_per_edge + bi)]) continue;
              for (int dj = -1; dj <= 1; ++dj)
                for (int di = -1; di <= 1; ++di) {
                  int nj = bj + dj, ni = bi + di;
                  if (nj < 0 || ni < 0 || nj >= blocks_per_edge || ni >= blocks_per_edge) continue;
                  refine[size_t((f * blocks_per_edge + nj) * blocks_per_edge + ni)] = 1;
                }
            }
        // Fine pass: one short ray per hemisphere cell of the refined blocks.
        rays.clear();
        ray_cell.clear();
        for (int f = 0; f < 6; ++f)
          for (int bj = 0; bj < blocks_per_edge; ++bj)
            for (int bi = 0; bi < blocks_per_edge; ++bi) {
              if (!refine[size_t((f * blocks_per_edge + bj) * blocks_per_edge + bi)]) continue;
              for (int dj = 0; dj < span; ++dj)
                for (int di = 0; di < span; ++di) {
                  int cell = (f * R + bj * span + dj) * R + bi * span + di;
                  if (!test_bit(hemi, cell)) continue;
                  Vec3f d = cells.direction(cell, hash_float(options.seed, p, cell, kNearCell),
                                            hash_float(options.seed, p, cell, kNearCell + 16));
                  if (dot(d, nrm) <= 0.0f) continue;  // below the horizon: no light from there anyway
                  rays.push_back({origin, 0.0f, d, r_near});
                  ray_cell.push_back(cell);
                }
            }
        hit.resize(rays.size());
        scene.occluded(rays.data(), rays.size(), hit.data());
        local_near += rays.size();
        for (size_t r = 0; r < rays.size(); ++r)
          if (hit[r]) set_bit(blocked, ray_cell[r]);
        // Usable corners: nothing between the point and the corner.
        rays.clear();
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u)
          rays.push_back({origin, 0.0f, buffers[uses[u].key].position - origin, 1.0f});
        hit.resize(rays.size());
        scene.occluded(rays.data(), rays.size(), hit.data());
        local_segment += rays.size();
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u)
          if (hit[u - use_offsets[p]]) uses[u].weight = 0.0f;
      }
      rays_near += local_near;
      rays_segment += local_segment;
      empty_count += local_empty;
      box_tests += local_tests;
      counter.add(e - b);
    });
  }
  stats.rays_near = rays_near;
  stats.rays_segment = rays_segment;
  stats.points_near_empty = empty_count;
  stats.box_tests += box_tests;
  stats.seconds_near = clock.seconds();

  // --- Phase 4: lazy buffers ---------------------------------------------------
  // A cell is traced only if some point that uses the buffer has it in its
  // hemisphere and its own near field open there.
  clock.restart();
  std::vector<std::atomic<uint64_t>> needed(buffers.size() * size_t(W));
  for (auto& w : needed) w.store(0, std::memory_order_relaxed);
  parallel_for(n, 1024, [&](size_t b, size_t e) {
    for (size_t p = b; p < e; ++p)
      for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
        if (!(uses[u].weight > 0)) continue;
        for (int w = 0; w < W; ++w) {
          uint64_t bits = hemisphere[p * size_t(W) + size_t(w)] & ~near_blocked[p * size_t(W) + size_t(w)];
          if (bits) needed[size_t(uses[u].key) * size_t(W) + size_t(w)].fetch_or(bits, std::memory_order_relaxed);
        }
      }
  });
  std::vector<uint64_t> open_bits(buffers.size() * size_t(W), 0);
  std::vector<Vec3f> hit_offset(bounded ? buffers.size() * size_t(cell_count) : 0);
  std::atomic<uint64_t> cells_traced{0}, inside_count{0};
  const auto& triangles = scene.triangles();
  const auto& positions = scene.local_positions();
  {
    ProgressCounter counter(progress, "buffers", buffers.size());
    parallel_for(buffers.size(), 16, [&](size_t b, size_t e) {
      enable_fast_float_mode();
      std::vector<Ray> rays;
      std::vector<int> ray_cell;
      std::vector<float> t_hit;
      std::vector<uint32_t> tri;
      uint64_t local_cells = 0;
      for (size_t bi = b; bi < e; ++bi) {
        Buffer& buf = buffers[bi];
        rays.clear();
        ray_cell.clear();
        for (int c = 0; c < cell_count; ++c) {
          if (!test_bit(reinterpret_cast<const uint64_t*>(&needed[bi * size_t(W)]), c)) continue;
          Vec3f d = cells.direction(c, hash_float(options.seed, keys[bi], c, kBufferCell),
                                    hash_float(options.seed, keys[bi], c, kBufferCell + 16));
          rays.push_back({buf.position, buf.t_start, d, buf.t_far});
          ray_cell.push_back(c);
        }
        t_hit.resize(rays.size());
        tri.resize(rays.size());
        scene.intersect(rays.data(), rays.size(), t_hit.data(), tri.data());
        local_cells += rays.size();
        uint32_t back = 0;
        uint64_t* open = &open_bits[bi * size_t(W)];
        for (size_t r = 0; r < rays.size(); ++r) {
          if (!std::isfinite(t_hit[r])) {
            set_bit(open, ray_cell[r]);
            continue;
          }
          const auto& t = triangles[tri[r]];
          Vec3f ng = cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
          if (dot(ng, rays[r].direction) > 0) ++back;
          if (bounded) hit_offset[bi * size_t(cell_count) + size_t(ray_cell[r])] = rays[r].direction * t_hit[r];
        }
        if (rays.size() >= kInsideMinCells && float(back) > kInsideFraction * float(rays.size())) {
          buf.inside = true;
          inside_count.fetch_add(1, std::memory_order_relaxed);
        }
      }
      cells_traced += local_cells;
      counter.add(e - b);
    });
  }
  stats.cells_traced = cells_traced;
  stats.rays_buffer = cells_traced;
  stats.cells_possible = uint64_t(buffers.size()) * uint64_t(cell_count);
  stats.buffers_inside = inside_count;
  stats.seconds_buffers = clock.seconds();

  // --- Phase 5: evaluate each point with its own normal ---------------------------
  // A = sum_k max(0, n.F_k) near_k sum_j w_j V_jk / sum_k max(0, n.F_k): the
  // normalisation makes an unoccluded point read exactly 1.
  clock.restart();
  std::vector<uint8_t> needs_fallback(n, 0);
  {
    ProgressCounter counter(progress, "evaluate", n);
    parallel_for(n, 512, [&](size_t b, size_t e) {
      std::vector<std::pair<int, float>> open_cells;
      for (size_t p = b; p < e; ++p) {
        if (octree.leaf_of(p) == UINT32_MAX) {
          needs_fallback[p] = 1;
          continue;
        }
        const Vec3f& nrm = points.normal[p];
        const Vec3f& x = points.position[p];
        const uint64_t* hemi = &hemisphere[p * size_t(W)];
        const uint64_t* blocked = &near_blocked[p * size_t(W)];
        float weight_sum = 0;
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u)
          if (uses[u].weight > 0 && !buffers[uses[u].key].inside) weight_sum += uses[u].weight;
        if (weight_sum < kMinWeight) {
          needs_fallback[p] = 1;
          continue;
        }
        open_cells.clear();
        float total = 0;
        for (int c = 0; c < cell_count; ++c) {
          if (!test_bit(hemi, c)) continue;
          float omega = dot(nrm, cells.form_factor(c));
          total += omega;
          if (!test_bit(blocked, c)) open_cells.push_back({c, omega});
        }
        double a = 0;
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
          const CornerUse& use = uses[u];
          const Buffer& buf = buffers[use.key];
          if (!(use.weight > 0) || buf.inside) continue;
          const uint64_t* open = &open_bits[size_t(use.key) * size_t(W)];
          float sum = 0;
          if (!bounded) {
            for (const auto& [c, omega] : open_cells)
              if (test_bit(open, c)) sum += omega;
          } else {
            const Vec3f* hits = &hit_offset[size_t(use.key) * size_t(cell_count)];
            for (const auto& [c, omega] : open_cells)
              if (test_bit(open, c) || length(buf.position + hits[c] - x) > max_distance) sum += omega;
          }
          a += double(use.weight) * sum;
        }
        result[p] = total > 0 ? float(a / (double(weight_sum) * total)) : 1.0f;
      }
      counter.add(e - b);
    });
  }
  stats.seconds_evaluate = clock.seconds();

  // --- Phase 6: fallback -----------------------------------------------------------
  clock.restart();
  std::vector<uint32_t> fallback;
  for (size_t p = 0; p < n; ++p)
    if (needs_fallback[p]) {
      fallback.push_back(uint32_t(p));
      if (points.normal[p] == Vec3f())
        ++stats.points_without_normal;
      else
        ++stats.points_fallback;
    }
  if (!fallback.empty()) {
    MonteCarloOptions mc;
    mc.rays = options.fallback_rays;
    mc.seed = options.seed;
    mc.max_distance = max_distance;
    MonteCarloStats mc_stats;
    std::vector<float> traced = bake_monte_carlo(scene, frame, points, mc, {}, &mc_stats, &fallback);
    for (size_t i = 0; i < fallback.size(); ++i) result[fallback[i]] = traced[i];
    stats.rays_fallback = mc_stats.rays_traced;
  }
  stats.seconds_fallback = clock.seconds();
  for (float& a : result) a = std::clamp(a, 0.0f, 1.0f);
  if (stats_out) *stats_out = stats;
  return result;
}

}  // namespace aobox
