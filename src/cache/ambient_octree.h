// The adaptive octree whose leaves are the points' ambient boxes.
#pragma once

#include <cstdint>
#include <vector>

#include "cache/triangle_bvh.h"
#include "core/vec.h"
#include "points/sample_points.h"

namespace aobox {

struct OctreeOptions {
  float box_size = 8.0f;           // k: refine while the edge > k x local spacing
  float refine_tolerance = 0.05f;  // multi-surface test tolerance, x box size
  float refine_facing = 0.0f;      // ... counting only surfaces whose normal n' has n'.n < this
  // The build stops once its boxes (the leaves so far and the nodes still
  // to refine) outnumber this. Every such box holds at least one leaf of the
  // finished octree, and distinct leaves have distinct lowest corners, so
  // their count is a lower bound of its distinct corners (the corners of
  // the boxes are not one: a box's corner may lie in none of its children,
  // since children without points are never made). The cache's direct
  // decision needs no more than that (ambient_cache.cpp).
  uint64_t stop_above_corners = UINT64_MAX;
  // Without a BVH, the points stand in for the second-surface test: a node
  // larger than h is refined where a representative point has another point
  // of the node in front of its tangent plane (beyond refine_tolerance x the
  // box) and turned against it (normals' dot < refine_facing). The direct
  // decision's first look (ambient_cache.cpp) uses it: the size rule alone
  // could not tell armadillo's scan, bunny or the CAD engine from their
  // subdivisions (CacheStages.PointsStandInForTheSecondSurfaceWithoutABvh).
  bool points_stand_in = false;
  // Keep the points' Morton order (point_order()): the direct decision's
  // Monte Carlo bake traces in it instead of sorting the points again.
  bool keep_point_order = false;
};

class AmbientOctree {
 public:
  static constexpr int kMaxDepth = 20;  // corner keys use 21 bits an axis

  struct Leaf {
    uint32_t x, y, z;  // integer cell coordinates at `depth`
    uint32_t depth;
  };

  // Builds the octree over the points that have a normal. Refines a node that
  // holds points while (a) its edge exceeds min(k h) of its points, or (b) it
  // holds more than one surface (some of its points sees, in the node grown by
  // half its size, geometry more than tolerance x size above its tangent
  // plane) and its edge still exceeds the points' spacing. Nodes without
  // points are never created. Without a BVH only (a) refines, and with
  // points_stand_in the points' own test for (b): the leaves are then
  // nearly a subset of the full octree's, bought without a box test
  // (ambient_cache.cpp decides with them whether to build the rest).
  AmbientOctree(const SamplePoints& points, const TriangleBvh* bvh, const OctreeOptions& options);

  const std::vector<Leaf>& leaves() const { return leaves_; }
  uint32_t leaf_of(size_t point) const { return point_leaf_[point]; }  // UINT32_MAX: no box (no normal)
  float leaf_size(const Leaf& leaf) const { return root_size_ / float(1u << leaf.depth); }
  Box3f leaf_box(const Leaf& leaf) const;
  // Corner c (bit 0: +x, bit 1: +y, bit 2: +z) as a lattice key shared by all
  // boxes that have that corner.
  uint64_t corner_key(const Leaf& leaf, int corner) const;
  Vec3f corner_position(uint64_t key) const;
  uint64_t box_tests() const { return box_tests_; }
  // Whether the build stopped at OctreeOptions::stop_above_corners: the
  // leaves are then incomplete, and distinct_corners() the lower bound it
  // stopped at (the boxes' count), not the corners themselves.
  bool stopped_early() const { return stopped_early_; }
  uint64_t distinct_corners() const;
  // With OctreeOptions::keep_point_order: the points that have a normal, in
  // Morton order (a spatial order); else empty.
  const std::vector<uint32_t>& point_order() const { return point_order_; }

 private:
  Vec3f root_lo_;
  float root_size_ = 1.0f;
  std::vector<Leaf> leaves_;
  std::vector<uint32_t> point_leaf_;
  std::vector<uint32_t> point_order_;
  uint64_t box_tests_ = 0;
  bool stopped_early_ = false;
  uint64_t corners_at_stop_ = 0;
};

}  // namespace aobox
