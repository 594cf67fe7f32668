#include "cache/gather.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cmath>

#include "cache/point_rows.h"
#include "core/parallel.h"

namespace aobox {

namespace {

// A corner this far (x box size) behind a point's tangent plane still counts
// as in front: its rays start rho box sizes out, so so shallow a depth hides
// at most the cells within asin(0.01 / rho) (0.05 degrees at rho = 12) of the
// horizon. It matters: a flat floor on a lattice plane has half its corners a
// rounding error below it, and without them a point is left to corners a whole
// box above it, whose parallax darkens it.
constexpr float kBehindTolerance = 0.01f;
// A point gathers the boxes of at most this many of its neighbours and itself.
constexpr int kMaxGatheredBoxes = 64;

// Point p's corners, keyed by lattice key, one entry per (key, depth).
void gather_point_corners(const CacheContext& ctx, size_t p, std::vector<CornerUse>& out) {
  const AmbientOctree& octree = ctx.octree;
  const SamplePoints& points = ctx.points;
  uint32_t own = octree.leaf_of(p);
  if (own == UINT32_MAX) return;
  const Vec3f& x = points.position[p];
  const Vec3f& nrm = points.normal[p];
  size_t first = out.size();
  uint32_t boxes[kMaxGatheredBoxes];
  int box_count = 0;
  boxes[box_count++] = own;
  for (uint32_t i = points.neighbor_offsets[p]; i < points.neighbor_offsets[p + 1] && box_count < kMaxGatheredBoxes;
       ++i) {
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
}

// The distinct keys of pass_uses that no buffer has yet, in key order.
std::vector<uint64_t> fresh_keys(const std::vector<CornerUse>& pass_uses, const std::vector<uint64_t>& known_sorted) {
  std::vector<uint64_t> fresh(pass_uses.size());
  parallel_for(pass_uses.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) fresh[i] = pass_uses[i].key;
  });
  tbb::parallel_sort(fresh.begin(), fresh.end());
  fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
  fresh.erase(std::remove_if(fresh.begin(), fresh.end(),
                             [&](uint64_t k) { return std::binary_search(known_sorted.begin(), known_sorted.end(), k); }),
              fresh.end());
  return fresh;
}

// Appends buffers for the keys of pass_uses no buffer has yet (in key
// order), and replaces each use's key by its buffer's index. Rays start rho x
// the smallest box using the corner in the pass that made it; a later,
// smaller user reads it through a longer near radius.
void add_new_buffers(const CacheContext& ctx, std::vector<CornerUse>& pass_uses, BufferStore& store) {
  std::vector<uint64_t> known = store.keys;
  std::vector<uint32_t> known_index(known.size());
  for (size_t i = 0; i < known.size(); ++i) known_index[i] = uint32_t(i);
  std::sort(known_index.begin(), known_index.end(), [&](uint32_t x, uint32_t y) { return known[x] < known[y]; });
  std::sort(known.begin(), known.end());
  const std::vector<uint64_t> fresh = fresh_keys(pass_uses, known);
  const size_t first_new = store.keys.size();
  store.keys.insert(store.keys.end(), fresh.begin(), fresh.end());
  store.buffers.resize(store.keys.size());
  parallel_for(pass_uses.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      uint64_t key = pass_uses[i].key;
      auto it = std::lower_bound(known.begin(), known.end(), key);
      pass_uses[i].key =
          (it != known.end() && *it == key)
              ? uint64_t(known_index[size_t(it - known.begin())])
              : uint64_t(first_new + size_t(std::lower_bound(fresh.begin(), fresh.end(), key) - fresh.begin()));
    }
  });
  std::vector<uint32_t> deepest(fresh.size(), 0);
  for (const CornerUse& u : pass_uses)
    if (u.key >= first_new) deepest[u.key - first_new] = std::max(deepest[u.key - first_new], u.depth);
  for (size_t k = 0; k < fresh.size(); ++k) {
    Buffer& buf = store.buffers[first_new + k];
    buf.position = ctx.octree.corner_position(fresh[k]);
    buf.t_start = ctx.options.rho * ctx.root_size / float(1u << deepest[k]);
    buf.t_far = ctx.t_far;
  }
}

// One entry per buffer and point: a corner reached through boxes of two
// sizes adds both tents, so the evaluation reads each buffer once. The
// selected points' pass joins the uses of earlier passes.
void merge_corner_uses(const CacheContext& ctx, const PointSelection& selected, const CornerUses& pass,
                       CornerUses& uses) {
  CornerUses merged;
  build_point_rows(ctx.n, merged.offsets, merged.uses, [&](size_t p, std::vector<CornerUse>& out) {
    if (!selected[p]) {
      out.insert(out.end(), uses.uses.begin() + uses.offsets[p], uses.uses.begin() + uses.offsets[p + 1]);
      return;
    }
    size_t first = out.size();
    for (uint32_t u = pass.offsets[p]; u < pass.offsets[p + 1]; ++u) {
      const CornerUse& use = pass.uses[u];
      bool found = false;
      for (size_t k = first; k < out.size() && !found; ++k)
        if (out[k].key == use.key) {
          out[k].weight += use.weight;
          out[k].depth = std::max(out[k].depth, use.depth);
          found = true;
        }
      if (!found) out.push_back(use);
    }
  });
  uses = std::move(merged);
}

}  // namespace

void gather_corners(const CacheContext& ctx, const PointSelection& selected, CornerUses& uses, BufferStore& store) {
  CornerUses pass;
  build_point_rows(ctx.n, pass.offsets, pass.uses, [&](size_t p, std::vector<CornerUse>& out) {
    if (selected[p]) gather_point_corners(ctx, p, out);
  });
  add_new_buffers(ctx, pass.uses, store);
  merge_corner_uses(ctx, selected, pass, uses);
}

}  // namespace aobox
