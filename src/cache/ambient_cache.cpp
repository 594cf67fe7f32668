#include "cache/ambient_cache.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>

#include "cache/ambient_octree.h"
#include "cache/cube_cells.h"
#include "cache/triangle_bvh.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "core/timer.h"
#include "points/spatial_order.h"
#include "reference/monte_carlo.h"
#include "tracing/ray_offset.h"

namespace aobox {

namespace {

constexpr float kSqrt3 = 1.7320508f;
// A corner this far (x box size) behind a point's tangent plane still counts
// as in front: its rays start rho box sizes out, so so shallow a depth hides
// at most the cells within asin(0.01 / rho) (0.05 degrees at rho = 12) of the
// horizon. It matters: a flat floor on a lattice plane has half its corners a
// rounding error below it, and without them a point is left to corners a whole
// box above it, whose parallax darkens it.
constexpr float kBehindTolerance = 0.01f;
// Points are processed in blocks of this many so that per-block outputs can
// be concatenated in index order (determinism at any thread count).
constexpr size_t kBlock = 2048;
// A buffer whose traced cells mostly hit back faces sits inside a closed solid.
constexpr float kInsideFraction = 0.5f;
constexpr uint32_t kInsideMinCells = 8;
constexpr size_t kInsideProbeCells = 16;
// Weights below this (of a full box's 1) leave a point to the fallback.
constexpr float kMinWeight = 1e-4f;
// The near-field emptiness test gives up (and traces) after this many BVH
// nodes: on a scan it is rarely empty, and a long search costs more than rays.
constexpr uint32_t kNearTestNodes = 64;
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
// The second gather (below): neighbours facing within this many degrees, and
// for computed points, within where their normal turns by this many.
constexpr float kSmoothDegrees = 10.0f;
constexpr float kSmoothComputedTurnDegrees = 10.0f;
// ... and a traced neighbour is read at most this many times its own reach away.
constexpr float kSmoothNeighbourReach = 4.0f;

// Random-number domains, so that no two uses of a hash collide.
enum Domain : uint64_t { kNearCell = 1, kNearBlock = 2, kBufferCell = 3 };
constexpr uint64_t kHarmonic = 0x4a7b0c1dull;  // seeds the harmonic-distance rays
constexpr uint32_t kHarmonicRays = 16;

// A record's visibility per cell, in 254ths; this marks a cell outside its hemisphere.
constexpr uint8_t kNotInHemisphere = 255;

// The two inner loops of sharing below, run for every point that tries to
// share (the first) and every pair of it and a record near it (the second):
// 5% of the 1.7 M-vertex bake. Branch-free so that they vectorise; where GCC
// can, they are compiled for AVX2 as well and the CPU's best is chosen when
// the program loads (twice the lanes; AVX2 without FMA, so the rounded
// weights are the same bits either way).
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

struct CornerUse {
  uint64_t key;    // lattice key, later replaced by the buffer index
  float weight;    // tent weight of the gathering box
  uint32_t depth;  // depth of the box through which it was gathered
};

// One thread's working storage for tracing near fields, reused from point
// to point.
struct NearScratch {
  std::vector<Ray> rays;
  std::vector<int> ray_cell;            // the block or cell of each ray
  std::vector<uint8_t> hit;
  std::vector<float> t_hit;             // the harmonic-distance rays' hits
  std::vector<uint8_t> refine;          // per block: trace its cells
  std::vector<uint8_t> hit_block;       // per block: its coarse sample hit
  std::vector<int> coarse_cell;         // per block: the cell its coarse sample fell in, or -1 (none yet)
  std::vector<Vec3f> grazing_sample;    // per block: its coarse sample when it fell within the grazing band, else 0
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

// Elevation (as a sine) of the grazing ray that replaces a near-field sample
// below the horizon: about 1 degree, above the ray offset's reach.
constexpr float kGrazingElevation = 0.02f;

Vec3f grazing_direction(const Vec3f& d, const Vec3f& n) {
  Vec3f tangent = d - n * dot(d, n);
  return normalize_or_zero(normalize_or_zero(tangent) + n * kGrazingElevation);
}

float hash_float(uint64_t a, uint64_t b, uint64_t c, uint64_t d) {
  return to_unit_float(hash_combine(hash_combine(a, b), hash_combine(c, d)));
}

// `count` cosine-distributed rays from origin about normal nrm, up to t_far:
// a Hammersley set rotated by two numbers drawn from `key` (a point's own
// probes and harmonic-distance rays).
void cosine_ray_set(const Vec3f& origin, const Vec3f& nrm, uint64_t key, uint32_t count, float t_far, Ray* out) {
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

}  // namespace

CacheOptions cache_preset(const std::string& quality) {
  CacheOptions o;
  // Measured on the 1.7 M-vertex armadillo (docs/cache.md, docs/accuracy.md):
  // fast RMSE 0.0097 in 0.6 of the default's time, default 0.0052, accurate
  // 0.0044 in 1.5 times it. All three keep rho = 12, which made the error fall the most
  // (at rho = 2, with R = 8, the default was at 0.0075 in about the same time).
  if (quality == "fast") {
    o.buffer_resolution = 6;
  } else if (quality == "default" || quality.empty()) {
  } else if (quality == "accurate") {
    o.box_size = 12;
    o.buffer_resolution = 12;
    o.buffer_cell_rays = 3;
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
      {"points_near_shared", double(points_near_shared)},
      {"points_records", double(points_records)},
      {"points_records_later", double(points_records_later)},
      {"points_computed_alone", double(points_computed_alone)},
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

namespace {

// The cache over points numbered in spatial order (bake_cache below).
// caller_index[p]: the caller's index of point p.
std::vector<float> bake_cache_in_order(const TracedScene& scene, const SamplePoints& points,
                                       const std::vector<uint32_t>& caller_index, const CacheOptions& options,
                                       const ProgressCallback& progress, CacheStats* stats_out,
                                       CacheInspection* inspection) {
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

  // --- Phase 2: records -----------------------------------------------------------
  // Results are shared over the mesh neighbourhood: "records" (points of
  // locally largest priority within `near_record_rings` rings, an independent
  // set) are computed in full first; every other point then interpolates its
  // records when they agree, and is computed in full itself where they do not
  // (creases, contacts, rims). Only computed points gather corners.
  clock.restart();
  std::vector<uint8_t> is_record(n, 0);
  const int record_rings = options.near_share_rings > 0 ? std::max(1, options.near_record_rings) : 0;
  auto priority = [](size_t p) { return mix64(uint64_t(p) * 0x9e3779b97f4a7c15ull + 1); };
  {
    std::vector<uint64_t> best(n), next(n);
    for (size_t p = 0; p < n; ++p) best[p] = octree.leaf_of(p) == UINT32_MAX ? 0 : priority(p);
    const std::vector<uint64_t> own = best;
    for (int ring = 0; ring < record_rings; ++ring) {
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
    for (size_t p = 0; p < n; ++p) is_record[p] = octree.leaf_of(p) != UINT32_MAX && own[p] == best[p];
  }

  // --- Phase 3: gather corners over the mesh neighbourhood --------------------
  // For each point, the corners of its own box and of its neighbours' boxes,
  // each with the tent weight of the box it came from; only corners in front
  // of the point's tangent plane. Gathered in two passes (records, then the
  // points that cannot interpolate); a pass adds buffers for the corners no
  // earlier pass used.
  std::vector<uint32_t> use_offsets(n + 1, 0);
  std::vector<CornerUse> uses;
  std::vector<uint64_t> keys;   // lattice key of each buffer
  std::vector<Buffer> buffers;
  float root_size = octree.leaves().empty() ? 1.0f : octree.leaf_size({0, 0, 0, 0});
  uint32_t shallowest_leaf = AmbientOctree::kMaxDepth;
  for (const auto& leaf : octree.leaves()) shallowest_leaf = std::min(shallowest_leaf, leaf.depth);
  // A point reads a corner at most a gathering box's diagonal away, and no
  // box is larger than the octree's largest leaf; with a maximum distance,
  // buffer rays go that much further than D.
  const float t_far = bounded ? max_distance + 2.0f * kSqrt3 * root_size / float(1u << shallowest_leaf) : INFINITY;
  auto gather_for = [&](const std::function<bool(size_t)>& pick) {
    std::vector<uint32_t> pass_offsets;
    std::vector<CornerUse> pass_uses;
    build_csr(n, pass_offsets, pass_uses, [&](size_t p, std::vector<CornerUse>& out) {
      if (!pick(p)) return;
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
    // New buffers: the distinct keys not yet known, appended in key order.
    std::vector<uint64_t> fresh(pass_uses.size());
    parallel_for(pass_uses.size(), 4096, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) fresh[i] = pass_uses[i].key;
    });
    tbb::parallel_sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    std::vector<uint64_t> known = keys;  // sorted per pass; searched below
    std::vector<uint32_t> known_index(known.size());
    for (size_t i = 0; i < known.size(); ++i) known_index[i] = uint32_t(i);
    std::sort(known_index.begin(), known_index.end(), [&](uint32_t x, uint32_t y) { return known[x] < known[y]; });
    std::sort(known.begin(), known.end());
    fresh.erase(std::remove_if(fresh.begin(), fresh.end(),
                               [&](uint64_t k) { return std::binary_search(known.begin(), known.end(), k); }),
                fresh.end());
    size_t first_new = keys.size();
    keys.insert(keys.end(), fresh.begin(), fresh.end());
    buffers.resize(keys.size());
    parallel_for(pass_uses.size(), 4096, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        uint64_t key = pass_uses[i].key;
        auto it = std::lower_bound(known.begin(), known.end(), key);
        pass_uses[i].key = (it != known.end() && *it == key)
                               ? uint64_t(known_index[size_t(it - known.begin())])
                               : uint64_t(first_new + size_t(std::lower_bound(fresh.begin(), fresh.end(), key) -
                                                              fresh.begin()));
      }
    });
    // Rays start rho x the smallest box using the corner in the pass that
    // made it; a later, smaller user reads it through a longer near radius.
    std::vector<uint32_t> deepest(fresh.size(), 0);
    for (const CornerUse& u : pass_uses)
      if (u.key >= first_new) deepest[u.key - first_new] = std::max(deepest[u.key - first_new], u.depth);
    for (size_t k = 0; k < fresh.size(); ++k) {
      Buffer& buf = buffers[first_new + k];
      buf.position = octree.corner_position(fresh[k]);
      buf.t_start = rho * root_size / float(1u << deepest[k]);
      buf.t_far = t_far;
    }
    // One entry per buffer and point: a corner reached through boxes of two
    // sizes adds both tents, so the evaluation reads each buffer once. The
    // pass's points join the uses of earlier passes.
    std::vector<uint32_t> merged_offsets;
    std::vector<CornerUse> merged;
    build_csr(n, merged_offsets, merged, [&](size_t p, std::vector<CornerUse>& out) {
      if (!pick(p)) {
        out.insert(out.end(), uses.begin() + use_offsets[p], uses.begin() + use_offsets[p + 1]);
        return;
      }
      size_t first = out.size();
      for (uint32_t u = pass_offsets[p]; u < pass_offsets[p + 1]; ++u) {
        bool found = false;
        for (size_t k = first; k < out.size() && !found; ++k)
          if (out[k].key == pass_uses[u].key) {
            out[k].weight += pass_uses[u].weight;
            out[k].depth = std::max(out[k].depth, pass_uses[u].depth);
            found = true;
          }
        if (!found) out.push_back(pass_uses[u]);
      }
    });
    uses.swap(merged);
    use_offsets.swap(merged_offsets);
  };
  stats.seconds_gather = clock.seconds();

  // --- Phase 4: near fields ---------------------------------------------------------
  // Per traced point (records and points computed alone, about a tenth of
  // all), W words from near_word(p): slots are given as passes pick points,
  // so the other points' masks are never allocated (260 MB on the 1.7 M
  // mesh, and memory is slow to touch the first time: docs/performance.md).
  std::vector<uint64_t> near_blocked;   // near rays that hit
  std::vector<uint64_t> hemisphere;     // cells with n.F > 0
  std::vector<uint32_t> traced_slot(n, UINT32_MAX);
  uint32_t traced_count = 0;
  auto near_word = [&](size_t p) { return size_t(traced_slot[p]) * size_t(W); };
  // Traced points' harmonic mean distance to the geometry around them over their
  // near field (irradiance caching's validity radius; a ray that reaches
  // r_near counts as a hit there).
  std::vector<float> harmonic_distance(n, INFINITY);
  std::atomic<uint64_t> rays_near{0}, rays_segment{0}, empty_count{0}, box_tests{0};
  // The near radius reaches past what every corner's buffer skips.
  auto near_radius = [&](size_t p) {
    float r_near = 0;
    for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
      const Buffer& buf = buffers[uses[u].key];
      r_near = std::fmax(r_near, buf.t_start + length(buf.position - points.position[p]));
    }
    return std::fmin(r_near, max_distance);
  };

  // Usable corners: nothing between the point and the corner. Returns the rays traced.
  auto drop_hidden_corners = [&](size_t p, std::vector<Ray>& rays, std::vector<uint8_t>& hit) -> uint64_t {
    const Vec3f& x = points.position[p];
    const Vec3f& nrm = points.normal[p];
    Vec3f origin = offset_ray_origin(x, nrm, frame.radius);
    float lift = dot(origin - x, nrm);
    rays.clear();
    for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
      // A corner on (or within tolerance below) the tangent plane is aimed at
      // from the origin's height, so the segment cannot end in p's own surface.
      Vec3f end = buffers[uses[u].key].position;
      float height = dot(end - x, nrm);
      if (height < lift) end += nrm * (lift - height);
      rays.push_back({origin, 0.0f, end - origin, 1.0f});
    }
    hit.resize(rays.size());
    scene.occluded(rays.data(), rays.size(), hit.data());
    for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u)
      if (hit[u - use_offsets[p]]) uses[u].weight = 0.0f;
    return rays.size();
  };

  // The harmonic mean distance to the geometry around p within r_near
  // (irradiance caching's validity radius), from kHarmonicRays
  // cosine-distributed rays (a rotated Hammersley set) with nearest hits: it
  // limits how far a record is read (sharing) and how far a record or lone
  // point reads and is read (the second gather). Cosine-weighted, so that
  // grazing hits on the point's own curved surface do not dominate. (Taking
  // it from the near field's own rays made all of them nearest-hit queries,
  // 30% of the near field's time on the 1.7 M mesh.) Returns the rays traced.
  auto measure_harmonic = [&](size_t p, const Vec3f& origin, float r_near, std::vector<float>& t_hit, Ray* rays) -> uint64_t {
    cosine_ray_set(origin, points.normal[p], hash_combine(options.seed ^ kHarmonic, p), kHarmonicRays, r_near, rays);
    t_hit.resize(kHarmonicRays);
    scene.intersect(rays, kHarmonicRays, t_hit.data());
    double inverse = 0;
    for (uint32_t i = 0; i < kHarmonicRays; ++i) inverse += 1.0 / double(std::fmax(std::fmin(t_hit[i], r_near), 1e-6f * r_near));
    harmonic_distance[p] = float(double(kHarmonicRays) / inverse);
    return kHarmonicRays;
  };

  // Traces p's near field into near_blocked (and drops corners hidden from p).
  // Makes p's hemisphere mask first: only points that trace need one (records,
  // then the points that cannot interpolate).
  auto trace_near = [&](size_t p, NearScratch& scratch, uint64_t& local_near, uint64_t& local_segment,
                        uint64_t& local_empty, uint64_t& local_tests) {
    std::vector<Ray>& rays = scratch.rays;
    std::vector<int>& ray_cell = scratch.ray_cell;
    std::vector<uint8_t>& hit = scratch.hit;
    std::vector<float>& t_hit = scratch.t_hit;
    std::vector<uint8_t>& refine = scratch.refine;
    std::vector<uint8_t>& hit_block = scratch.hit_block;
    std::vector<int>& coarse_cell = scratch.coarse_cell;
    std::vector<Vec3f>& grazing_sample = scratch.grazing_sample;
    const Vec3f& nrm = points.normal[p];
    cells.hemisphere_mask(nrm, &hemisphere[near_word(p)]);
    const uint64_t* hemi = &hemisphere[near_word(p)];
    uint64_t* blocked = &near_blocked[near_word(p)];
    const Vec3f& x = points.position[p];
    float r_near = near_radius(p);
    float offset = ray_offset_distance(x, frame.radius);
    ++local_tests;
    if (!bvh.any_above_horizon(x, nrm, r_near, sin_horizon, 4.0f * offset, kNearTestNodes)) {
      ++local_empty;
      harmonic_distance[p] = r_near;
      return;
    }
    Vec3f origin = offset_ray_origin(x, nrm, frame.radius);
    Ray harmonic_rays[kHarmonicRays];
    local_near += measure_harmonic(p, origin, r_near, t_hit, harmonic_rays);
    // Coarse pass: one short ray per block of span x span cells.
    int blocks_per_edge = R / span;
    refine.assign(size_t(6 * blocks_per_edge * blocks_per_edge), 0);
    hit_block.assign(refine.size(), 0);
    coarse_cell.assign(refine.size(), -1);
    grazing_sample.assign(refine.size(), Vec3f());
    // The harmonic-distance rays are near-field samples too: the first one in
    // a block is its coarse sample (and its cell's sample if it is refined).
    // Cosine-distributed, so it estimates the cell's cosine-weighted
    // visibility, which is what the cell contributes. (Taking the first of a
    // stratified set that falls in a block is not exactly that density within
    // the block; the error is of second order and did not show in the RMSE.)
    // Rays within the grazing band are left out: the cosine density puts
    // almost none there. 7% fewer near rays on the 1.7 M mesh at the same
    // RMSE (docs/cache.md).
    if (span > 1)
      for (uint32_t i = 0; i < kHarmonicRays; ++i) {
        const Vec3f& d = harmonic_rays[i].direction;
        if (!(dot(d, nrm) > kGrazingElevation)) continue;
        int cell = cells.cell_of(d);
        if (!test_bit(hemi, cell)) continue;
        int face = cell / (R * R), row = (cell / R) % R, column = cell % R;
        int block = (face * blocks_per_edge + row / span) * blocks_per_edge + column / span;
        if (coarse_cell[size_t(block)] >= 0) continue;  // an earlier ray fell in this block
        coarse_cell[size_t(block)] = cell;
        hit_block[size_t(block)] = t_hit[i] < r_near;
      }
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
          if (coarse_cell[size_t(block)] >= 0) continue;  // a harmonic-distance ray fell in it
          if (span == 1) {
            refine[size_t(block)] = 1;  // no coarse level: trace every cell
            continue;
          }
          float a = hash_float(options.seed, p, block, kNearBlock), b = hash_float(options.seed, p, block, kNearBlock + 16);
          Vec3f d = cells.block_direction(cell0, span, a, b);
          float elevation = dot(d, nrm);
          if (elevation <= 0.0f) {
            refine[size_t(block)] = 1;  // sample fell below the horizon: decide per cell
            continue;
          }
          // The sample is uniform within the cell it falls in, so it is that
          // cell's own sample if the block is refined. Within the grazing
          // band the fine pass aims a grazing ray in its azimuth instead, as
          // it does with its own samples: drawing a fresh sample there would
          // favour the part of the cell above the band.
          coarse_cell[size_t(block)] = cells.cell_in_block(cell0, span, a, b);
          if (elevation <= kGrazingElevation) grazing_sample[size_t(block)] = d;
          rays.push_back({origin, 0.0f, d, r_near});
          ray_cell.push_back(block);
        }
    hit.resize(rays.size());
    scene.occluded(rays.data(), rays.size(), hit.data());
    local_near += rays.size();
    // A block that hit is refined with its neighbours on the same face, since
    // an occluder's edge may pass into them between samples.
    for (size_t r = 0; r < rays.size(); ++r)
      if (hit[r]) hit_block[size_t(ray_cell[r])] = 1;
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
          int block = (f * blocks_per_edge + bj) * blocks_per_edge + bi;
          if (!refine[size_t(block)]) continue;
          for (int dj = 0; dj < span; ++dj)
            for (int di = 0; di < span; ++di) {
              int cell = (f * R + bj * span + dj) * R + bi * span + di;
              if (!test_bit(hemi, cell)) continue;
              const bool coarse_sample = cell == coarse_cell[size_t(block)];
              if (coarse_sample && grazing_sample[size_t(block)] == Vec3f()) {  // traced in the coarse pass
                if (hit_block[size_t(block)]) set_bit(blocked, cell);
                continue;
              }
              Vec3f d = coarse_sample ? grazing_sample[size_t(block)]
                                      : cells.direction(cell, hash_float(options.seed, p, cell, kNearCell),
                                                        hash_float(options.seed, p, cell, kNearCell + 16));
              // A cell that straddles the horizon gets a grazing ray in the same
              // azimuth when its sample fell below: light from there is grazing.
              if (dot(d, nrm) <= kGrazingElevation) d = grazing_direction(d, nrm);
              rays.push_back({origin, 0.0f, d, r_near});
              ray_cell.push_back(cell);
            }
        }
    hit.resize(rays.size());
    scene.occluded(rays.data(), rays.size(), hit.data());
    local_near += rays.size();
    for (size_t r = 0; r < rays.size(); ++r)
      if (hit[r]) set_bit(blocked, ray_cell[r]);
    local_segment += drop_hidden_corners(p, rays, hit);
  };

  // Runs trace_near over the points selected by `pick`, in parallel.
  auto trace_near_of = [&](const char* phase, const std::function<bool(size_t)>& pick) {
    ProgressCounter counter(progress, phase, n);
    parallel_for(n, 256, [&](size_t b, size_t e) {
      enable_fast_float_mode();
      NearScratch scratch;
      uint64_t local_near = 0, local_segment = 0, local_empty = 0, local_tests = 0;
      for (size_t p = b; p < e; ++p)
        if (pick(p)) trace_near(p, scratch, local_near, local_segment, local_empty, local_tests);
      rays_near += local_near;
      rays_segment += local_segment;
      empty_count += local_empty;
      box_tests += local_tests;
      counter.add(e - b);
    });
  };

  // --- Phase 5: lazy buffers ---------------------------------------------------
  // A cell is traced only if some point that uses the buffer has it in its
  // hemisphere and open in its near field, and only once: the buffers are
  // traced in passes, one for each level of records, then one for the points
  // computed alone (points that interpolate need no buffer at all).
  // Per buffer: cells some of whose rays escaped (open_bits), cells traced,
  // and per cell how many of its rays escaped; with a maximum distance, every
  // ray's hit offset from the corner (D is applied from the reading point).
  const int cell_rays = std::clamp(options.buffer_cell_rays, 1, 64);
  // Sized as gathering passes add buffers (compute_points below).
  std::vector<uint64_t> open_bits, traced_bits;
  std::vector<uint8_t> open_rays, inside_decided;
  // With a maximum distance, each buffer's rays' hit offsets, from
  // hit_base[buffer]; kNoHits for a buffer whose rays would start beyond
  // t_far: nothing it could hit lies within D of a point that reads it, so
  // it is open everywhere, untraced and without storage (with rho = 12 and a
  // short D, most buffers).
  constexpr size_t kNoHits = SIZE_MAX;
  std::vector<Vec3f> hit_offset;
  std::vector<size_t> hit_base;
  auto reaches_nothing = [&](const Buffer& buf) { return !(buf.t_start < buf.t_far); };
  std::atomic<uint64_t> cells_traced{0}, buffer_rays{0}, inside_count{0};
  const auto& triangles = scene.triangles();
  const auto& positions = scene.local_positions();
  auto trace_buffers_for = [&](const char* phase, const std::function<bool(size_t)>& pick) {
    std::vector<std::atomic<uint64_t>> needed(buffers.size() * size_t(W));
    for (auto& w : needed) w.store(0, std::memory_order_relaxed);
    parallel_for(n, 1024, [&](size_t b, size_t e) {
      for (size_t p = b; p < e; ++p) {
        if (!pick(p)) continue;
        for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
          if (!(uses[u].weight > 0)) continue;
          for (int w = 0; w < W; ++w) {
            uint64_t bits = hemisphere[near_word(p) + size_t(w)] & ~near_blocked[near_word(p) + size_t(w)] &
                            ~traced_bits[size_t(uses[u].key) * size_t(W) + size_t(w)];
            if (bits) needed[size_t(uses[u].key) * size_t(W) + size_t(w)].fetch_or(bits, std::memory_order_relaxed);
          }
        }
      }
    });
    ProgressCounter counter(progress, phase, buffers.size());
    parallel_for(buffers.size(), 16, [&](size_t b, size_t e) {
      enable_fast_float_mode();
      std::vector<Ray> rays;
      std::vector<int> ray_cell;
      std::vector<float> t_hit, probe_t;
      std::vector<uint32_t> tri, probe_tri;
      std::vector<Ray> probe_rays;
      std::vector<uint8_t> occluded;
      uint64_t local_cells = 0, local_rays = 0;
      for (size_t bi = b; bi < e; ++bi) {
        Buffer& buf = buffers[bi];
        rays.clear();
        ray_cell.clear();
        const bool open_untraced = reaches_nothing(buf);
        for (int c = 0; c < cell_count; ++c) {
          if (!((needed[bi * size_t(W) + size_t(c >> 6)].load(std::memory_order_relaxed) >> (c & 63)) & 1u)) continue;
          if (open_untraced) {  // every ray escapes: decided without tracing
            set_bit(&traced_bits[bi * size_t(W)], c);
            set_bit(&open_bits[bi * size_t(W)], c);
            open_rays[bi * size_t(cell_count) + size_t(c)] = uint8_t(cell_rays);
            continue;
          }
          // cell_rays points of a Hammersley set in the cell, rotated per corner and cell.
          float shift_u = hash_float(options.seed, keys[bi], c, kBufferCell);
          float shift_v = hash_float(options.seed, keys[bi], c, kBufferCell + 16);
          for (int k = 0; k < cell_rays; ++k) {
            float u = shift_u, v = shift_v;  // one ray: a jittered point
            if (cell_rays > 1) rotated_hammersley(uint32_t(k), uint32_t(cell_rays), shift_u, shift_v, u, v);
            rays.push_back({buf.position, buf.t_start, cells.direction(c, u, v), buf.t_far});
            ray_cell.push_back(c);
          }
          set_bit(&traced_bits[bi * size_t(W)], c);
          ++local_cells;
        }
        if (rays.empty()) continue;
        // Unbounded distance needs only visibility: trace most cells with the
        // cheaper occlusion query and find hit triangles (for the inside-a-solid
        // test) on a spread subset of kInsideProbeCells, unless a first pass
        // has already decided.
        bool test_inside = !inside_decided[bi];
        t_hit.resize(rays.size());
        tri.assign(rays.size(), UINT32_MAX);
        size_t sampled = 0;
        if (bounded || (test_inside && rays.size() <= kInsideProbeCells)) {
          scene.intersect(rays.data(), rays.size(), t_hit.data(), tri.data());
          sampled = rays.size();
        } else {
          occluded.resize(rays.size());
          scene.occluded(rays.data(), rays.size(), occluded.data());
          for (size_t r = 0; r < rays.size(); ++r) t_hit[r] = occluded[r] ? 1.0f : INFINITY;
          if (test_inside) {
            size_t stride = rays.size() / kInsideProbeCells;
            probe_rays.clear();
            for (size_t r = 0; r < rays.size(); r += stride) probe_rays.push_back(rays[r]);
            probe_t.resize(probe_rays.size());
            probe_tri.resize(probe_rays.size());
            scene.intersect(probe_rays.data(), probe_rays.size(), probe_t.data(), probe_tri.data());
            for (size_t k = 0, r = 0; k < probe_rays.size(); ++k, r += stride) tri[r] = probe_tri[k];
            sampled = probe_rays.size();
          }
        }
        local_rays += rays.size();
        uint32_t back = 0;
        uint64_t* open = &open_bits[bi * size_t(W)];
        uint8_t* escaped = &open_rays[bi * size_t(cell_count)];
        for (size_t r = 0; r < rays.size(); ++r) {
          if (bounded)  // rays of a cell are consecutive: r % cell_rays is the ray's index in its cell
            hit_offset[hit_base[bi] + size_t(ray_cell[r]) * size_t(cell_rays) + r % size_t(cell_rays)] =
                std::isfinite(t_hit[r]) ? rays[r].direction * t_hit[r] : Vec3f(INFINITY, 0.0f, 0.0f);
          if (!std::isfinite(t_hit[r])) {
            set_bit(open, ray_cell[r]);
            ++escaped[ray_cell[r]];
            continue;
          }
          if (test_inside && tri[r] != UINT32_MAX) {
            const auto& t = triangles[tri[r]];
            Vec3f ng = cross(positions[t[1]] - positions[t[0]], positions[t[2]] - positions[t[0]]);
            if (dot(ng, rays[r].direction) > 0) ++back;
          }
        }
        // Decided once, on the first pass that samples enough cells.
        if (test_inside && sampled >= kInsideMinCells) {
          inside_decided[bi] = 1;
          if (float(back) > kInsideFraction * float(sampled)) {
            buf.inside = true;
            inside_count.fetch_add(1, std::memory_order_relaxed);
          }
        }
      }
      cells_traced += local_cells;
      buffer_rays += local_rays;
      counter.add(e - b);
    });
  };

  // --- Phase 6: evaluate each point with its own normal ---------------------------
  // A = sum_k max(0, n.F_k) near_k sum_j w_j V_jk / sum_k max(0, n.F_k): the
  // normalisation makes an unoccluded point read exactly 1.
  std::vector<uint8_t> needs_fallback(n, 0);
  for (size_t p = 0; p < n; ++p) needs_fallback[p] = octree.leaf_of(p) == UINT32_MAX;
  // Each record keeps its visibility per direction cell, so that a point
  // interpolating it evaluates it with its own normal (below): 0..254 the
  // open fraction in 254ths, kNotInHemisphere for a cell the record did not
  // see. 1 byte a cell: 600 bytes a record at R = 10.
  std::vector<uint32_t> record_slot(n, UINT32_MAX);  // assigned per level of records
  uint32_t record_count = 0;
  std::vector<uint8_t> record_visibility;
  std::vector<float> open_fraction(size_t(cell_rays) + 1);
  for (int k = 0; k <= cell_rays; ++k) open_fraction[size_t(k)] = float(k) / float(cell_rays);
  auto evaluate = [&](size_t p, std::vector<float>& omega, std::vector<float>& visibility) {
    const Vec3f& nrm = points.normal[p];
    const Vec3f& x = points.position[p];
    const uint64_t* hemi = &hemisphere[near_word(p)];
    const uint64_t* blocked = &near_blocked[near_word(p)];
    float weight_sum = 0;
    for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u)
      if (uses[u].weight > 0 && !buffers[uses[u].key].inside) weight_sum += uses[u].weight;
    if (weight_sum < kMinWeight) {
      needs_fallback[p] = 1;
      return;
    }
    // Cells are visited through the set bits of their masks, in ascending
    // order everywhere, so that an unoccluded point (every mask full) adds
    // exactly the normaliser's terms in the normaliser's order and reads 1.
    omega.assign(size_t(cell_count), 0.0f);
    float total = 0;
    for (int w = 0; w < W; ++w)
      for (uint64_t bits = hemi[w]; bits; bits &= bits - 1) {
        int c = w * 64 + __builtin_ctzll(bits);
        omega[size_t(c)] = dot(nrm, cells.form_factor(c));
        total += omega[size_t(c)];
      }
    const bool keep_visibility = record_slot[p] != UINT32_MAX;
    if (keep_visibility) visibility.assign(size_t(cell_count), 0.0f);
    double a = 0, norm = 0;
    for (uint32_t u = use_offsets[p]; u < use_offsets[p + 1]; ++u) {
      const CornerUse& use = uses[u];
      const Buffer& buf = buffers[use.key];
      if (!(use.weight > 0) || buf.inside) continue;
      const uint64_t* open = &open_bits[size_t(use.key) * size_t(W)];
      const uint8_t* escaped = &open_rays[size_t(use.key) * size_t(cell_count)];
      const Vec3f* hits =
          bounded && hit_base[use.key] != kNoHits ? &hit_offset[hit_base[use.key]] : nullptr;
      float sum = 0;
      for (int w = 0; w < W; ++w) {
        // With a maximum distance every cell may be open: a hit farther than
        // D from p (not from the corner) counts as open too.
        uint64_t candidates = (bounded ? ~uint64_t(0) : open[w]) & hemi[w] & ~blocked[w];
        for (uint64_t bits = candidates; bits; bits &= bits - 1) {
          int c = w * 64 + __builtin_ctzll(bits);
          int open_count = escaped[c];
          if (hits)
            for (int k = 0; k < cell_rays; ++k) {
              const Vec3f& h = hits[size_t(c) * size_t(cell_rays) + size_t(k)];
              if (std::isfinite(h.x) && length(buf.position + h - x) > max_distance) ++open_count;
            }
          // open_fraction[cell_rays] is exactly 1, so an unoccluded point reads 1.
          sum += omega[size_t(c)] * open_fraction[size_t(open_count)];
          if (keep_visibility) visibility[size_t(c)] += use.weight * open_fraction[size_t(open_count)];
        }
      }
      a += double(use.weight) * sum;
      norm += double(use.weight) * total;
    }
    result[p] = norm > 0 ? float(a / norm) : 1.0f;
    if (keep_visibility) {
      uint8_t* kept = &record_visibility[size_t(record_slot[p]) * size_t(cell_count)];
      for (int w = 0; w < W; ++w)
        for (uint64_t bits = hemi[w]; bits; bits &= bits - 1) {
          int c = w * 64 + __builtin_ctzll(bits);
          kept[c] = uint8_t(std::lround(std::clamp(visibility[size_t(c)] / weight_sum, 0.0f, 1.0f) * 254.0f));
        }
    }
  };
  auto evaluate_of = [&](const char* phase, const std::function<bool(size_t)>& pick) {
    ProgressCounter counter(progress, phase, n);
    parallel_for(n, 512, [&](size_t b, size_t e) {
      std::vector<float> omega, visibility;
      for (size_t p = b; p < e; ++p)
        if (pick(p) && octree.leaf_of(p) != UINT32_MAX) evaluate(p, omega, visibility);
      counter.add(e - b);
    });
  };

  // Non-records: the accessibility of the records within their rings, each
  // evaluated with the point's own normal and interpolated, when those agree
  // (spread below near_share_spread), face about the same way and lie around
  // the point; otherwise their own near field and buffers. (Interpolating
  // the records' own values limited sharing to records facing within 10
  // degrees: AO changes with the normal, and at 20 degrees they disagree.
  // Carrying over only the near field, as a factor A / A_far times the
  // point's own far field, was tried and made seams where boxes of different
  // sizes meet: the factor depends on where the near radius puts the split
  // between near and far, which changes with the box size.)
  std::vector<uint8_t> shared(n, 0);
  std::vector<float> shared_value(n, 1.0f), shared_open(n, 1.0f), shared_radius(n, 0.0f);
  // Cosine-weighted fraction of a record's hemisphere its near field leaves open.
  auto compute_near_open_fraction = [&](size_t q) {
    const uint64_t* hemi = &hemisphere[near_word(q)];
    const uint64_t* blocked = &near_blocked[near_word(q)];
    double open = 0, total = 0;
    for (int c = 0; c < cell_count; ++c) {
      if (!test_bit(hemi, c)) continue;
      double omega = dot(points.normal[q], cells.form_factor(c));
      total += omega;
      if (!test_bit(blocked, c)) open += omega;
    }
    return total > 0 ? float(open / total) : 1.0f;
  };
  std::vector<float> record_open(n, 1.0f), record_radius(n, 0.0f);
  const float share_cos = std::cos(std::clamp(options.near_share_degrees, 0.0f, 90.0f) * kPi / 180.0f);
  const int share_rings = options.near_share_rings;
  // The points within `rings` mesh rings of p, p first (breadth-first; small:
  // about 40 points for 3 rings). Per thread, the number of the search that
  // last visited each point gives an O(1) visited test without clearing
  // anything between searches.
  struct RingSearch {
    std::vector<uint32_t> visited, ring, frontier, next_frontier;
    uint32_t stamp = 0;
  };
  tbb::enumerable_thread_specific<RingSearch> ring_searches;
  auto rings_of = [&](size_t p, int rings, RingSearch& search) -> const std::vector<uint32_t>& {
    if (search.visited.empty() || ++search.stamp == 0) {
      search.visited.assign(n, 0);
      search.stamp = 1;
    }
    const uint32_t stamp = search.stamp;
    search.ring.assign(1, uint32_t(p));
    search.frontier.assign(1, uint32_t(p));
    search.visited[p] = stamp;
    for (int r = 0; r < rings; ++r) {
      search.next_frontier.clear();
      for (uint32_t q : search.frontier)
        for (uint32_t i = points.neighbor_offsets[q]; i < points.neighbor_offsets[q + 1]; ++i) {
          uint32_t m = points.neighbors[i];
          if (search.visited[m] == stamp) continue;
          search.visited[m] = stamp;
          search.ring.push_back(m);
          search.next_frontier.push_back(m);
        }
      search.frontier.swap(search.next_frontier);
    }
    return search.ring;
  };
  // A record's accessibility seen with normal n: its visibility weighted by
  // n's cosines over the cells both hemispheres hold. The weights are 14-bit
  // integers so that the sum over all cells vectorises and is exact: a record
  // open everywhere reads exactly 1. Form factors by component, scaled so
  // that no cell's weight exceeds 16383.
  const size_t cell_total = size_t(cell_count);
  std::vector<float> form_x(cell_total), form_y(cell_total), form_z(cell_total);
  {
    float largest = 0;
    for (int c = 0; c < cell_count; ++c) largest = std::max(largest, length(cells.form_factor(c)));
    const float scale = 16383.0f / largest;
    for (int c = 0; c < cell_count; ++c) {
      form_x[size_t(c)] = cells.form_factor(c).x * scale;
      form_y[size_t(c)] = cells.form_factor(c).y * scale;
      form_z[size_t(c)] = cells.form_factor(c).z * scale;
    }
  }
  auto cell_weights = [&](const Vec3f& nrm, std::vector<int16_t>& weight) {
    weight.resize(cell_total);
    rounded_cell_weights(form_x.data(), form_y.data(), form_z.data(), nrm, cell_count, weight.data());
  };
  auto seen_with = [&](const std::vector<int16_t>& weight, uint32_t slot, float& value) {
    int64_t num = 0, den = 0;
    weighted_visibility(weight.data(), &record_visibility[size_t(slot) * cell_total], cell_count, num, den);
    if (den <= 0) return false;
    value = float(double(num) / (254.0 * double(den)));
    return true;
  };
  // The records within share_rings rings of each point that tries to share,
  // listed in index order (at any thread count). Found from whichever side
  // is smaller: on the first level the records are one point in 15 to 20, so
  // flooding out from each visits a fifteenth of the edges that a search
  // around every point would; on later levels the points still trying are
  // fewer than the records.
  std::vector<uint32_t> nearby_offsets(n + 1, 0), nearby_records;
  auto find_nearby_records = [&](const std::vector<uint8_t>& trying) {
    std::vector<uint32_t> records;
    for (size_t q = 0; q < n; ++q)
      if (record_slot[q] != UINT32_MAX && !needs_fallback[q]) records.push_back(uint32_t(q));
    size_t trying_count = 0;
    for (uint8_t t : trying) trying_count += t;
    if (trying_count < records.size()) {
      build_csr(n, nearby_offsets, nearby_records, [&](size_t p, std::vector<uint32_t>& out) {
        if (!trying[p]) return;
        size_t first = out.size();
        for (uint32_t q : rings_of(p, share_rings, ring_searches.local()))
          if (record_slot[q] != UINT32_MAX && !needs_fallback[q]) out.push_back(q);
        std::sort(out.begin() + first, out.end());
      });
      return;
    }
    // Pairs are counted into place in the records' order.
    nearby_offsets.assign(n + 1, 0);
    size_t blocks = (records.size() + kBlock - 1) / kBlock;
    std::vector<std::vector<std::pair<uint32_t, uint32_t>>> pairs(blocks);  // (point, record)
    parallel_for(blocks, 1, [&](size_t b, size_t e) {
      RingSearch& search = ring_searches.local();
      for (size_t blk = b; blk < e; ++blk)
        for (size_t i = blk * kBlock; i < std::min(records.size(), (blk + 1) * kBlock); ++i)
          for (uint32_t p : rings_of(records[i], share_rings, search))
            if (trying[p]) pairs[blk].push_back({p, records[i]});
    });
    for (const auto& block : pairs)
      for (const auto& pq : block) ++nearby_offsets[pq.first + 1];
    for (size_t p = 0; p < n; ++p) nearby_offsets[p + 1] += nearby_offsets[p];
    nearby_records.resize(nearby_offsets[n]);
    std::vector<uint32_t> fill(nearby_offsets.begin(), nearby_offsets.end() - 1);
    for (auto& block : pairs) {
      for (const auto& pq : block) nearby_records[fill[pq.first]++] = pq.second;
      std::vector<std::pair<uint32_t, uint32_t>>().swap(block);
    }
  };
  // A record is read only as far as the surface around it stays smooth: how
  // fast its normal turns (radians per unit length, the fastest towards a
  // neighbour) limits its reach to where the normal has turned by
  // near_share_turn_degrees. On a scan the normal turns by 10-20 degrees from
  // one vertex to the next and records are read over about a ring; on a
  // subdivided surface it turns by a degree and they are read over all
  // share_rings. (Without it, 5 rings on armadillo's 26 k-vertex scan
  // interpolate across its bumps: RMSE 0.0201 instead of 0.0145.) And, as
  // irradiance caching's validity radius, at most near_share_reach times the
  // record's harmonic mean distance to the geometry around it: near a wall
  // the accessibility changes within that distance, however flat the surface
  // (a box's lightmap: RMSE 0.032 against Monte Carlo without it, 0.012 with).
  const float share_turn = std::clamp(options.near_share_turn_degrees, 0.0f, 180.0f) * kPi / 180.0f;
  const float share_reach = std::fmax(options.near_share_reach, 0.0f);
  // Per record: how fast its normal turns (radians per unit length, the
  // fastest towards a neighbour; the second gather reads it too) and its reach.
  std::vector<float> record_turn_rate(n, 0.0f), record_reach(n, 0.0f);
  auto turn_rate = [&](size_t q) {
    float rate = 0;
    for (uint32_t i = points.neighbor_offsets[q]; i < points.neighbor_offsets[q + 1]; ++i) {
      uint32_t m = points.neighbors[i];
      float d = length(points.position[m] - points.position[q]);
      float c = std::clamp(dot(points.normal[m], points.normal[q]), -1.0f, 1.0f);
      if (d > 0) rate = std::fmax(rate, std::acos(c) / d);
    }
    return rate;
  };
  // What points reading a record need of it besides its visibility.
  auto finish_records = [&](const std::function<bool(size_t)>& pick) {
    parallel_for(n, 1024, [&](size_t b, size_t e) {
      for (size_t q = b; q < e; ++q) {
        if (!pick(q) || record_slot[q] == UINT32_MAX) continue;
        record_open[q] = compute_near_open_fraction(q);
        record_radius[q] = near_radius(q);
        float rate = turn_rate(q);
        record_turn_rate[q] = rate;
        float turn_reach = rate > 0 ? share_turn / rate : INFINITY;
        record_reach[q] = std::fmin(turn_reach, share_reach * harmonic_distance[q]);
      }
    });
  };
  // One sharing pass over the points marked `trying`, against every record
  // so far.
  auto share_pass = [&](const std::vector<uint8_t>& trying) {
    parallel_for(n, 1024, [&](size_t b, size_t e) {
      std::vector<int16_t> weight;
      for (size_t p = b; p < e; ++p) {
        if (!trying[p]) continue;
        bool weighted = false;
        double wsum = 0, vsum = 0, osum = 0;
        float radius = 0;  // the records' largest near radius: what their open fraction was measured over
        float lo = INFINITY, hi = -INFINITY;
        int agreeing = 0;
        Vec3f around;
        for (uint32_t i = nearby_offsets[p]; i < nearby_offsets[p + 1]; ++i) {
          uint32_t q = nearby_records[i];
          if (dot(points.normal[q], points.normal[p]) < share_cos) continue;
          float distance = length(points.position[q] - points.position[p]);
          if (!(distance <= record_reach[q])) continue;
          if (!weighted) cell_weights(points.normal[p], weight);
          weighted = true;
          float value;
          if (!seen_with(weight, record_slot[q], value)) continue;
          double w = 1.0 / (double(distance) + 1e-30);
          wsum += w;
          vsum += w * value;
          osum += w * record_open[q];
          radius = std::fmax(radius, record_radius[q]);
          ++agreeing;
          lo = std::fmin(lo, value);
          hi = std::fmax(hi, value);
          Vec3f d = points.position[q] - points.position[p];
          around += normalize_or_zero(d - points.normal[p] * dot(d, points.normal[p]));
        }
        // Interpolate, never extrapolate: the records must lie around the
        // point (their mean tangent direction short), not all to one side of
        // it, as they do at a rim or the edge of a contact, where AO jumps.
        bool surrounded = agreeing > 0 && length(around) <= kShareMaxOneSided * float(agreeing);
        bool enough = agreeing >= std::max(1, options.near_share_min_records) && surrounded;
        if (enough && hi - lo <= options.near_share_spread) {
          shared[p] = 1;
          shared_value[p] = float(vsum / wsum);
          shared_open[p] = float(osum / wsum);
          shared_radius[p] = radius;
        }
      }
    });
    // A point about to share checks the records against a few probes of its
    // own: cosine-distributed short rays whose open fraction must match the
    // records' near-open fraction. This catches what agreement between records
    // cannot, such as an interior point between two records on a rim.
    // The probes come in two halves of kShareProbes / 2, each a rotated
    // Hammersley set: a point whose first half matches within
    // kShareProbeFirstHalf is settled by it (most are: their near fields are
    // open), the others trace the second half and are judged on all of them.
    // Halves the probes of a dense mesh's points.
    {
      constexpr uint32_t kHalf = kShareProbes / 2;
      std::vector<uint8_t> first_open(n, 0), unsettled(n, 0);
      std::atomic<uint64_t> probe_rays{0};
      // The probes of up to kProbeBatch points go to the tracer in one call:
      // a few rays a call cost more in overhead than in tracing.
      constexpr size_t kProbeBatch = 64;
      auto probe = [&](uint32_t half, const std::function<bool(size_t)>& pick,
                       const std::function<void(uint32_t, uint32_t)>& judge) {
        parallel_for(n, 512, [&](size_t b, size_t e) {
          enable_fast_float_mode();
          Ray rays[kProbeBatch * kHalf];
          uint8_t hit[kProbeBatch * kHalf];
          uint32_t batch_points[kProbeBatch];
          size_t batch = 0;
          uint64_t local = 0;
          auto flush = [&] {
            scene.occluded(rays, batch * kHalf, hit);
            local += batch * kHalf;
            for (size_t k = 0; k < batch; ++k) {
              uint32_t open = 0;
              for (uint32_t i = 0; i < kHalf; ++i) open += hit[k * kHalf + i] ? 0u : 1u;
              judge(batch_points[k], open);
            }
            batch = 0;
          };
          for (size_t p = b; p < e; ++p) {
            if (!pick(p)) continue;
            const Vec3f& nrm = points.normal[p];
            Vec3f origin = offset_ray_origin(points.position[p], nrm, frame.radius);
            cosine_ray_set(origin, nrm, hash_combine(options.seed ^ (0x5eedull + half), p), kHalf, shared_radius[p],
                           &rays[batch * kHalf]);
            batch_points[batch++] = uint32_t(p);
            if (batch == kProbeBatch) flush();
          }
          if (batch) flush();
          probe_rays += local;
        });
      };
      probe(0, [&](size_t p) { return trying[p] && shared[p]; }, [&](uint32_t p, uint32_t open) {
        first_open[p] = uint8_t(open);
        unsettled[p] = std::fabs(float(open) / float(kHalf) - shared_open[p]) > kShareProbeFirstHalf;
      });
      probe(1, [&](size_t p) { return unsettled[p] != 0; }, [&](uint32_t p, uint32_t open) {
        float fraction = float(first_open[p] + open) / float(kShareProbes);
        if (std::fabs(fraction - shared_open[p]) > kShareProbeTolerance) shared[p] = 0;
      });
      rays_near += probe_rays;
    }
  };
  // Computes the points `pick` selects in full: gathers their corners
  // (adding buffers for corners no earlier pass used), traces their near
  // fields and the buffer cells they need that no earlier pass traced, and
  // evaluates them.
  auto compute_points = [&](const std::function<bool(size_t)>& pick) {
    clock.restart();
    gather_for(pick);
    // The new buffers start untraced and undecided.
    open_bits.resize(buffers.size() * size_t(W), 0);
    traced_bits.resize(buffers.size() * size_t(W), 0);
    open_rays.resize(buffers.size() * size_t(cell_count), 0);
    if (bounded) {
      size_t stored = hit_offset.size();
      for (size_t b = hit_base.size(); b < buffers.size(); ++b) {
        hit_base.push_back(reaches_nothing(buffers[b]) ? kNoHits : stored);
        if (hit_base.back() != kNoHits) stored += size_t(cell_count) * size_t(cell_rays);
      }
      hit_offset.resize(stored);
    }
    inside_decided.resize(buffers.size(), 0);
    stats.seconds_gather += clock.seconds();
    clock.restart();
    for (size_t p = 0; p < n; ++p)
      if (pick(p) && traced_slot[p] == UINT32_MAX) traced_slot[p] = traced_count++;
    near_blocked.resize(size_t(traced_count) * size_t(W), 0);
    hemisphere.resize(size_t(traced_count) * size_t(W), 0);
    trace_near_of("near field", pick);
    stats.seconds_near += clock.seconds();
    clock.restart();
    trace_buffers_for("buffers", pick);
    stats.seconds_buffers += clock.seconds();
    clock.restart();
    evaluate_of("evaluate", pick);
    stats.seconds_evaluate += clock.seconds();
  };

  // Records come in levels. The first level is spread over near_record_rings
  // rings; the points that cannot interpolate it (at creases, rims, where
  // the records around them face away) choose the next level among
  // themselves, one ring apart, and try again with every record so far. Only
  // the points that fail the last level are computed on their own.
  std::vector<uint8_t> new_record = is_record;
  const int levels = share_rings > 0 ? std::max(1, options.near_record_levels) : 1;
  for (int level = 0; level < levels; ++level) {
    auto fresh = [&](size_t p) { return new_record[p] != 0; };
    for (size_t p = 0; p < n; ++p)
      if (new_record[p] && !needs_fallback[p]) record_slot[p] = record_count++;
    record_visibility.resize(size_t(record_count) * size_t(cell_count), kNotInHemisphere);
    compute_points(fresh);
    clock.restart();
    finish_records(fresh);  // the second gather reads them even without sharing
    std::vector<uint8_t> trying(n, 0);
    if (share_rings > 0) {
      for (size_t p = 0; p < n; ++p) trying[p] = !is_record[p] && !shared[p] && !needs_fallback[p];
      find_nearby_records(trying);
      share_pass(trying);
    }
    stats.seconds_evaluate += clock.seconds();
    if (share_rings <= 0 || level + 1 == levels) break;
    // The next level: local priority maxima within one ring among the points
    // still unshared.
    uint64_t chosen = 0;
    for (size_t p = 0; p < n; ++p) {
      new_record[p] = 0;
      if (!trying[p] || shared[p]) continue;
      bool top = true;
      for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1] && top; ++i) {
        uint32_t m = points.neighbors[i];
        if (trying[m] && !shared[m] && priority(m) > priority(p)) top = false;
      }
      new_record[p] = top;
      chosen += top;
    }
    if (chosen == 0) break;
    for (size_t p = 0; p < n; ++p) is_record[p] |= new_record[p];
    stats.points_records_later += chosen;
  }
  uint64_t shared_count = 0;
  for (size_t p = 0; p < n; ++p) shared_count += shared[p];
  stats.points_near_shared = shared_count;

  // Points that could not share are computed on their own.
  auto own_near = [&](size_t p) { return !is_record[p] && !shared[p] && !needs_fallback[p]; };
  for (size_t p = 0; p < n; ++p) {
    stats.points_records += is_record[p];
    stats.points_computed_alone += own_near(p);
  }
  compute_points(own_near);
  clock.restart();
  for (size_t p = 0; p < n; ++p)
    if (shared[p]) result[p] = shared_value[p];
  // A second, wider gather: the mean of the values within share_smooth_rings
  // rings that face within kSmoothDegrees and agree within
  // near_share_spread. What is left of the error of a point that interpolated
  // is the buffers' sampling noise, which neighbouring points read from the
  // same corners; a wider mean spreads it (measured in docs/cache.md).
  // Records take the mean only as far as their normal turns by
  // kSmoothComputedTurnDegrees and within near_share_reach of their harmonic
  // distance, which on a subdivided surface is every ring (1.7 M-vertex
  // armadillo, R = 6: the computed points' RMSE 0.0124 -> 0.0102) and on a
  // scan less than one (its bumps would be smoothed away). Points computed
  // alone keep their own values: they are where the surface or the
  // occlusion changes.
  if (options.share_smooth_rings > 0) {
    const float smooth_cos = std::cos(kSmoothDegrees * kPi / 180.0f);
    const float computed_turn = kSmoothComputedTurnDegrees * kPi / 180.0f;
    // A traced point's reach limits what it reads, and, kSmoothNeighbourReach
    // times wider, who reads it: an open point whose reach is large would
    // otherwise take in a neighbour's wall shadow from far outside that
    // neighbour's own reach (Stability.DensePatchBesideCoarseTriangle: 0.988
    // at a corner 1000 from the wall). Reading within 1x the neighbour's
    // reach measured RMSE 0.0137 on armadillo's scan and 0.0095 on bunny00,
    // 4x 0.0134 and 0.0084, reading without it 0.0129 and 0.0083.
    // Points computed alone keep their own values but are read by the
    // others within their reach too.
    std::vector<float> smooth_reach(n, INFINITY);
    parallel_for(n, 4096, [&](size_t b, size_t e) {
      for (size_t p = b; p < e; ++p) {
        if (shared[p] || needs_fallback[p]) continue;
        float rate = record_slot[p] != UINT32_MAX ? record_turn_rate[p] : turn_rate(p);
        smooth_reach[p] = std::fmin(rate > 0 ? computed_turn / rate : INFINITY, share_reach * harmonic_distance[p]);
      }
    });
    std::vector<float> gathered = result;
    parallel_for(n, 1024, [&](size_t b, size_t e) {
      RingSearch& search = ring_searches.local();
      for (size_t p = b; p < e; ++p) {
        if (needs_fallback[p] || (!shared[p] && record_slot[p] == UINT32_MAX)) continue;
        double sum = 0;
        uint32_t count = 0;
        for (uint32_t q : rings_of(p, options.share_smooth_rings, search)) {
          if (needs_fallback[q]) continue;
          if (dot(points.normal[q], points.normal[p]) < smooth_cos) continue;
          float reach = std::fmin(smooth_reach[p], kSmoothNeighbourReach * smooth_reach[q]);
          if (q != p && !(length(points.position[q] - points.position[p]) <= reach)) continue;
          if (std::fabs(result[q] - result[p]) > options.near_share_spread) continue;
          sum += result[q];
          ++count;
        }
        gathered[p] = float(sum / double(count));  // count >= 1: p itself
      }
    });
    result.swap(gathered);
  }
  stats.buffers = buffers.size();
  stats.cells_traced = cells_traced;
  stats.rays_buffer = buffer_rays;
  stats.cells_possible = uint64_t(buffers.size()) * uint64_t(cell_count);
  stats.buffers_inside = inside_count;
  stats.rays_near = rays_near;
  stats.rays_segment = rays_segment;
  stats.points_near_empty = empty_count;
  stats.box_tests += box_tests;
  stats.seconds_evaluate += clock.seconds();

  // --- Phase 7: fallback -----------------------------------------------------------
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
    // Seeded by the caller's index of the point, so that a fallback point
    // reads exactly what the Monte Carlo baker gives it.
    parallel_for(fallback.size(), 16, [&](size_t b, size_t e) {
      enable_fast_float_mode();
      for (size_t i = b; i < e; ++i) {
        uint32_t p = fallback[i];
        result[p] = monte_carlo_point(scene, frame, points.position[p], points.normal[p], caller_index[p], mc);
      }
    });
    stats.rays_fallback = uint64_t(fallback.size()) * std::max<uint32_t>(mc.rays, 1);
  }
  stats.seconds_fallback = clock.seconds();
  for (float& a : result) a = std::clamp(a, 0.0f, 1.0f);
  if (stats_out) *stats_out = stats;
  if (inspection) {
    inspection->boxes.clear();
    for (const auto& leaf : octree.leaves()) inspection->boxes.push_back(octree.leaf_box(leaf));
    inspection->buffer_positions.clear();
    for (const Buffer& b : buffers) inspection->buffer_positions.push_back(b.position);
    inspection->point_source.assign(n, 0);
    for (size_t p = 0; p < n; ++p)
      inspection->point_source[p] = points.normal[p] == Vec3f() ? 3 : needs_fallback[p] ? 2 : shared[p] ? 1 : 0;
  }
  return result;
}

}  // namespace

std::vector<float> bake_cache(const TracedScene& scene, const SamplePoints& points, const CacheOptions& options,
                              const ProgressCallback& progress, CacheStats* stats, CacheInspection* inspection) {
  // Every phase walks the points in index order and reaches their mesh
  // neighbours; numbered in spatial order, consecutive points share BVH
  // nodes, boxes and buffers in the caches (points/spatial_order.h). The
  // points are renumbered here and the results put back in the caller's order.
  const size_t n = points.size();
  const std::vector<uint32_t> order = spatial_order(points.position);
  std::vector<uint32_t> rank(n);
  SamplePoints sorted;
  sorted.position.resize(n);
  sorted.normal.resize(n);
  sorted.spacing.resize(n);
  sorted.neighbor_offsets.assign(n + 1, 0);
  sorted.neighbors.resize(points.neighbors.size());
  // The copies in parallel (random reads of 1.7 M points); the offsets' prefix sum serially.
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint32_t p = order[i];
      rank[p] = uint32_t(i);
      sorted.position[i] = points.position[p];
      sorted.normal[i] = points.normal[p];
      sorted.spacing[i] = points.spacing[p];
      sorted.neighbor_offsets[i + 1] = points.neighbor_offsets[p + 1] - points.neighbor_offsets[p];
    }
  });
  for (size_t i = 0; i < n; ++i) sorted.neighbor_offsets[i + 1] += sorted.neighbor_offsets[i];
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) {
      uint32_t p = order[i], out = sorted.neighbor_offsets[i];
      for (uint32_t k = points.neighbor_offsets[p]; k < points.neighbor_offsets[p + 1]; ++k)
        sorted.neighbors[out++] = rank[points.neighbors[k]];
    }
  });
  std::vector<float> values = bake_cache_in_order(scene, sorted, order, options, progress, stats, inspection);
  std::vector<float> result(n);
  parallel_for(n, 4096, [&](size_t begin, size_t end) {
    for (size_t i = begin; i < end; ++i) result[order[i]] = values[i];
  });
  if (inspection && inspection->point_source.size() == n) {
    std::vector<uint8_t> source(n);
    for (size_t i = 0; i < n; ++i) source[order[i]] = inspection->point_source[i];
    inspection->point_source.swap(source);
  }
  return result;
}

}  // namespace aobox
