#include "cache/ambient_octree.h"

#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/morton.h"
#include "core/parallel.h"

namespace aobox {

namespace {

constexpr int kBits = AmbientOctree::kMaxDepth;
constexpr uint32_t kLattice = 1u << kBits;

// Representative points of a node for the multi-surface test: a few spread
// over its Morton-ordered range (testing every point would cost as much as
// the bake).
constexpr uint32_t kRepresentatives = 2;

// Nodes of one level refined between two looks at the build's stop.
constexpr size_t kStopCheckNodes = 512;

// Representative r of `reps` spread over a node's Morton range
// keyed[begin, begin + count): the middle of its r-th part.
uint32_t representative(const std::vector<std::pair<uint64_t, uint32_t>>& keyed, uint32_t begin, uint32_t count,
                        uint32_t r, uint32_t reps) {
  return keyed[begin + (uint64_t(count) * r) / reps + (count / reps) / 2].second;
}

// Points of a node the stand-in second-surface test looks at, at most,
// spread over its Morton range: enough to find a facing surface, and the
// test stays a small part of the size rule's build.
constexpr uint32_t kStandInPoints = 64;

// The points' stand-in for the box test (OctreeOptions::points_stand_in):
// does a representative of keyed[begin, end) see another of its points in
// front of its tangent plane, turned against it?
bool points_face_each_other(const std::vector<std::pair<uint64_t, uint32_t>>& keyed, uint32_t begin, uint32_t end,
                            const SamplePoints& points, float size, const OctreeOptions& options) {
  const uint32_t count = end - begin, reps = std::min(count, kRepresentatives);
  const uint32_t step = std::max<uint32_t>(1, count / kStandInPoints);
  for (uint32_t r = 0; r < reps; ++r) {
    const uint32_t p = representative(keyed, begin, count, r, reps);
    const Vec3f &x = points.position[p], &n = points.normal[p];
    for (uint32_t i = begin; i < end; i += step) {
      const uint32_t q = keyed[i].second;
      if (dot(n, points.normal[q]) < options.refine_facing &&
          dot(n, points.position[q] - x) > options.refine_tolerance * size)
        return true;
    }
  }
  return false;
}

}  // namespace

AmbientOctree::AmbientOctree(const SamplePoints& points, const TriangleBvh* bvh, const OctreeOptions& options) {
  const float k = std::clamp(options.box_size, 4.0f, 32.0f);
  point_leaf_.assign(points.size(), UINT32_MAX);

  std::vector<uint32_t> active;
  Box3f bounds;
  float min_spacing = INFINITY;
  for (size_t i = 0; i < points.size(); ++i) {
    if (points.normal[i] == Vec3f()) continue;
    active.push_back(uint32_t(i));
    bounds.extend(points.position[i]);
    if (points.spacing[i] > 0) min_spacing = std::fmin(min_spacing, points.spacing[i]);
  }
  if (active.empty()) return;
  float extent = max_component(bounds.extent());
  if (!std::isfinite(min_spacing)) min_spacing = std::fmax(extent, 1e-30f);
  // A margin so no point sits on the root's upper faces.
  root_size_ = std::fmax(extent * 1.001f, 1e-30f) + 1e-6f * std::fmax(extent, 1e-30f);
  Vec3f centre = bounds.center();
  root_lo_ = centre - Vec3f(0.5f * root_size_, 0.5f * root_size_, 0.5f * root_size_);

  // Morton-sort the points; every node is then a contiguous range.
  std::vector<std::pair<uint64_t, uint32_t>> keyed(active.size());
  float to_lattice = float(kLattice) / root_size_;
  parallel_for(active.size(), 4096, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      Vec3f q = (points.position[active[i]] - root_lo_) * to_lattice;
      uint32_t x = uint32_t(std::fmin(std::fmax(q.x, 0.0f), float(kLattice - 1)));  // NaN -> 0
      uint32_t y = uint32_t(std::fmin(std::fmax(q.y, 0.0f), float(kLattice - 1)));  // NaN -> 0
      uint32_t z = uint32_t(std::fmin(std::fmax(q.z, 0.0f), float(kLattice - 1)));  // NaN -> 0
      keyed[i] = {morton3(x, y, z), active[i]};
    }
  });
  tbb::parallel_sort(keyed.begin(), keyed.end());
  if (options.keep_point_order) {
    point_order_.resize(keyed.size());
    for (size_t i = 0; i < keyed.size(); ++i) point_order_[i] = keyed[i].second;
  }

  // Per point: the largest box it allows (k h) and the smallest it still
  // refines for a second surface (h). A point with no spacing (isolated
  // vertex) imposes nothing.
  auto s_max = [&](uint32_t p) { return points.spacing[p] > 0 ? k * points.spacing[p] : INFINITY; };
  auto s_min = [&](uint32_t p) { return points.spacing[p] > 0 ? points.spacing[p] : min_spacing; };

  struct Node {
    uint32_t begin, end, x, y, z, depth;
  };
  std::vector<Node> level{{0, uint32_t(keyed.size()), 0, 0, 0, 0}};
  std::atomic<uint64_t> tests{0};
  while (!level.empty()) {
    std::vector<std::vector<Node>> children(level.size());
    std::vector<uint8_t> is_leaf(level.size(), 0);
    auto refine_node = [&](size_t ni) {
      const Node& node = level[ni];
      float size = root_size_ / float(1u << node.depth);
      bool refine = false;
      if (node.depth < uint32_t(kMaxDepth)) {
        float largest = INFINITY, smallest = INFINITY;
        for (uint32_t i = node.begin; i < node.end; ++i) {
          largest = std::fmin(largest, s_max(keyed[i].second));
          smallest = std::fmin(smallest, s_min(keyed[i].second));
        }
        refine = size > largest;
        if (!refine && !bvh && options.points_stand_in && size > smallest)
          refine = points_face_each_other(keyed, node.begin, node.end, points, size, options);
        if (!refine && bvh && size > smallest) {
          Box3f box{root_lo_ + Vec3f(float(node.x), float(node.y), float(node.z)) * size,
                    root_lo_ + Vec3f(float(node.x + 1), float(node.y + 1), float(node.z + 1)) * size};
          Box3f grown{box.lo - Vec3f(0.5f * size, 0.5f * size, 0.5f * size),
                      box.hi + Vec3f(0.5f * size, 0.5f * size, 0.5f * size)};
          uint32_t count = node.end - node.begin;
          uint32_t reps = std::min(count, kRepresentatives);
          for (uint32_t r = 0; r < reps && !refine; ++r) {
            uint32_t p = representative(keyed, node.begin, count, r, reps);
            refine = bvh->any_in_box_front(grown, points.position[p], points.normal[p], options.refine_tolerance * size,
                                           options.refine_facing);
            tests.fetch_add(1, std::memory_order_relaxed);
          }
        }
      }
      if (!refine) {
        is_leaf[ni] = 1;
        return;
      }
      // Children: split the range by the next three Morton bits.
      int shift = 3 * (kBits - 1 - int(node.depth));
      uint32_t i = node.begin;
      while (i < node.end) {
        uint32_t octant = uint32_t((keyed[i].first >> shift) & 7u);
        uint32_t j = i;
        while (j < node.end && uint32_t((keyed[j].first >> shift) & 7u) == octant) ++j;
        children[ni].push_back({i, j, 2 * node.x + (octant & 1u), 2 * node.y + ((octant >> 1) & 1u),
                                2 * node.z + ((octant >> 2) & 1u), node.depth + 1});
        i = j;
      }
    };
    // Every node is at least one box (a leaf, or its children), so the boxes
    // so far plus the nodes left bound the level's count from below: once
    // that passes stop_above_corners, the rest of the level's box tests are
    // skipped. The nodes go in fixed blocks, so where the build stops does
    // not depend on the threads. On the CAD engine the level that crossed
    // the limit held 22 of the octree's 30 ms of box tests.
    uint64_t at_least = leaves_.size() + level.size();
    for (size_t block = 0; block < level.size(); block += kStopCheckNodes) {
      const size_t block_end = std::min(level.size(), block + kStopCheckNodes);
      parallel_for(block_end - block, 1, [&](size_t b, size_t e) {
        for (size_t ni = block + b; ni < block + e; ++ni) refine_node(ni);
      });
      for (size_t ni = block; ni < block_end; ++ni)
        if (!is_leaf[ni]) at_least += children[ni].size() - 1;
      if (at_least > options.stop_above_corners) {
        stopped_early_ = true;
        corners_at_stop_ = at_least;
        box_tests_ = tests.load();
        return;
      }
    }
    std::vector<Node> next;
    for (size_t ni = 0; ni < level.size(); ++ni) {
      if (is_leaf[ni]) {
        const Node& node = level[ni];
        uint32_t leaf = uint32_t(leaves_.size());
        leaves_.push_back({node.x, node.y, node.z, node.depth});
        for (uint32_t i = node.begin; i < node.end; ++i) point_leaf_[keyed[i].second] = leaf;
      }
      next.insert(next.end(), children[ni].begin(), children[ni].end());
    }
    level.swap(next);
  }
  box_tests_ = tests.load();
}

uint64_t AmbientOctree::distinct_corners() const {
  if (stopped_early_) return corners_at_stop_;
  std::vector<uint64_t> corners;
  corners.reserve(leaves_.size() * 8);
  for (const Leaf& leaf : leaves_)
    for (int c = 0; c < 8; ++c) corners.push_back(corner_key(leaf, c));
  tbb::parallel_sort(corners.begin(), corners.end());
  return uint64_t(std::unique(corners.begin(), corners.end()) - corners.begin());
}

Box3f AmbientOctree::leaf_box(const Leaf& leaf) const {
  float size = leaf_size(leaf);
  return {root_lo_ + Vec3f(float(leaf.x), float(leaf.y), float(leaf.z)) * size,
          root_lo_ + Vec3f(float(leaf.x + 1), float(leaf.y + 1), float(leaf.z + 1)) * size};
}

uint64_t AmbientOctree::corner_key(const Leaf& leaf, int corner) const {
  uint32_t shift = uint32_t(kBits) - leaf.depth;
  uint32_t x = uint32_t(leaf.x + (corner & 1)) << shift;
  uint32_t y = uint32_t(leaf.y + ((corner >> 1) & 1)) << shift;
  uint32_t z = uint32_t(leaf.z + ((corner >> 2) & 1)) << shift;
  // Interleaved (each coordinate <= 2^20 fits in 21 bits), so that buffers,
  // which are traced in key order, follow one another through space.
  return morton3(x, y, z);
}

Vec3f AmbientOctree::corner_position(uint64_t key) const {
  float unit = root_size_ / float(kLattice);
  return root_lo_ +
         Vec3f(float(compact_bits3(key)), float(compact_bits3(key >> 1)), float(compact_bits3(key >> 2))) * unit;
}

}  // namespace aobox
