// The cache's stages one at a time (src/cache/cache_stages.h): records,
// the nearby-record search, the corner gather, the near field, and the
// option table every stage reads its options through.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "cache/ambient_cache.h"
#include "cache/ambient_octree.h"
#include "cache/buffers.h"
#include "cache/cache_context.h"
#include "cache/cache_option_table.h"
#include "cache/cache_options_json.h"
#include "cache/gather.h"
#include "cache/mesh_rings.h"
#include "cache/near_field.h"
#include "cache/records.h"
#include "cache/sharing.h"
#include "cache/triangle_bvh.h"
#include "core/error.h"
#include "core/parallel.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "scenes.h"

using namespace aobox;

namespace {

// A scene, its vertex points and the cache's context over them.
struct Staged {
  std::unique_ptr<TracedScene> scene;
  SamplePoints points;
  std::vector<uint32_t> identity;
  std::unique_ptr<CacheContext> ctx;
};

Staged stage(const Mesh& mesh, CacheOptions options = {}) {
  Staged s;
  s.scene = TracedScene::build(mesh, triangulate(mesh));
  s.points = vertex_points(mesh, vertex_normals(mesh), s.scene->frame());
  s.identity.resize(s.points.size());
  for (size_t i = 0; i < s.identity.size(); ++i) s.identity[i] = uint32_t(i);
  s.ctx = std::make_unique<CacheContext>(*s.scene, s.points, s.identity, options);
  return s;
}

Mesh bunny() { return read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj"); }

// Every point's corners gathered and near field traced.
NearFields near_fields_of_all(const CacheContext& ctx, CacheCounters& counters) {
  PointSelection all(ctx.n, 1);
  CornerUses uses;
  uses.offsets.assign(ctx.n + 1, 0);
  BufferStore store;
  gather_corners(ctx, all, uses, store);
  grow_buffer_storage(ctx, store);
  NearFields near = make_near_fields(ctx);
  trace_near_fields(ctx, all, uses, store, near, counters, {});
  return near;
}

}  // namespace

// The octree of a scene where sharing cannot pay stops growing as soon as
// its corners settle the direct decision: fewer box tests than the whole
// build, and a corner count (a lower bound of the whole octree's) that
// already exceeds what direct_threshold allows.
TEST(CacheStages, OctreeStopsOnceTheDirectDecisionIsSettled) {
  Mesh m = bunny();
  std::unique_ptr<TracedScene> scene = TracedScene::build(m, triangulate(m));
  SamplePoints points = vertex_points(m, vertex_normals(m), scene->frame());
  std::vector<uint32_t> identity(points.size());
  for (size_t i = 0; i < identity.size(); ++i) identity[i] = uint32_t(i);
  const CacheOptions options;
  const CacheContext whole(*scene, points, identity, options, whole_work(), OctreeBuild::complete);
  const CacheContext decided(*scene, points, identity, options, whole_work(), OctreeBuild::until_decided);
  const uint64_t limit = octree_options_deciding(decided.options, decided.cell_count, points.size()).stop_above_corners;
  EXPECT_FALSE(whole.octree.stopped_early());
  ASSERT_TRUE(decided.octree.stopped_early());
  EXPECT_GT(decided.octree.distinct_corners(), limit);
  EXPECT_LE(decided.octree.distinct_corners(), whole.octree.distinct_corners());
  EXPECT_LT(decided.octree.box_tests(), whole.octree.box_tests());
  const double threshold = double(options.direct_threshold) * options.direct_rays;
  EXPECT_GT(buffer_rays_of_corners(decided.octree.distinct_corners(), decided.cell_count, decided.options.cell_rays,
                                   points.size()),
            threshold);
  // With the decision off, the build never stops.
  CacheOptions off;
  off.direct_threshold = 0;
  const CacheContext never(*scene, points, identity, off, whole_work(), OctreeBuild::until_decided);
  EXPECT_FALSE(never.octree.stopped_early());
}

// Without a BVH the points stand in for the box test's second surface: two
// plates facing each other across a gap much smaller than the size rule's
// boxes are split where the points of one see those of the other, and one
// plate alone is not. The direct decision's first look uses it, so the
// armadillo scan is sent to Monte Carlo before any BVH or box test (its
// size rule alone predicted 28 buffer rays a point against a limit of 51;
// with the stand-in 54, the full octree 226).
TEST(CacheStages, PointsStandInForTheSecondSurfaceWithoutABvh) {
  // A small square at z = 1 puts the root's centre, and with it a box
  // boundary, away from the gap: both plates then share boxes.
  Mesh plates, plate;
  for (Mesh* m : {&plates, &plate}) {
    test::add_grid(*m, -1, 1, -1, 1, 0.0, 32, true);
    test::add_grid(*m, 0.9, 1, 0.9, 1, 1.0, 2, true);
  }
  test::add_grid(plates, -1, 1, -1, 1, 0.2, 32, false);
  OctreeOptions sizes = octree_options_of(CacheOptions{});
  OctreeOptions stand_in = sizes;
  stand_in.points_stand_in = true;
  for (const Mesh* m : {&plates, &plate}) {
    std::unique_ptr<TracedScene> scene = TracedScene::build(*m, triangulate(*m));
    SamplePoints points = vertex_points(*m, vertex_normals(*m), scene->frame());
    const size_t size_rule = AmbientOctree(points, nullptr, sizes).leaves().size();
    const size_t with_points = AmbientOctree(points, nullptr, stand_in).leaves().size();
    std::printf("[octree] %s: %zu boxes by the size rule, %zu with the points' stand-in\n",
                m == &plates ? "two facing plates" : "one plate", size_rule, with_points);
    if (m == &plates)
      EXPECT_GT(with_points, 2 * size_rule);
    else
      EXPECT_EQ(with_points, size_rule);
  }
  Mesh armadillo = read_mesh(std::string(AOBOX_MESHES) + "/armadillo.ply");
  std::unique_ptr<TracedScene> scene = TracedScene::build(armadillo, triangulate(armadillo));
  SamplePoints points = vertex_points(armadillo, vertex_normals(armadillo), scene->frame());
  CacheStats stats;
  bake_cache(*scene, points, CacheOptions{}, {}, &stats);
  EXPECT_EQ(stats.points_direct, points.size());
  EXPECT_EQ(stats.box_tests, 0u) << "decided only after the BVH and the box tests";
}

// The build looks at its stop every 512 nodes of a level, not only at the
// level's end: a level of many nodes is cut short once the boxes so far and
// the nodes left pass the limit (the CAD engine's crossing level held 22 of
// its 30 ms of box tests). So the count it stops at passes the limit by at
// most what one block adds (7 boxes a node), and where the threads cut the
// level does not matter. With the check at the level's end only, this
// sphere stopped at 17 372 boxes for a limit of 9112; now at 10 236.
TEST(CacheStages, OctreeStopsWithinALevelAtTheSameBlockAtAnyThreadCount) {
  Mesh m = test::sphere(1.0, 7);
  std::unique_ptr<TracedScene> scene = TracedScene::build(m, triangulate(m));
  SamplePoints points = vertex_points(m, vertex_normals(m), scene->frame());
  const TriangleBvh bvh(scene->local_positions(), scene->triangles());
  OctreeOptions options = octree_options_of(CacheOptions{});
  options.box_size = 4;  // many small boxes: levels of several blocks
  const AmbientOctree whole(points, &bvh, options);
  ASSERT_FALSE(whole.stopped_early());
  ASSERT_GT(whole.leaves().size(), 4000u) << "too few boxes for a level of several blocks";
  options.stop_above_corners = whole.leaves().size() / 2;
  uint64_t corners[2], tests[2];
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    const AmbientOctree cut(points, &bvh, options);
    ASSERT_TRUE(cut.stopped_early());
    corners[threads - 1] = cut.distinct_corners();
    tests[threads - 1] = cut.box_tests();
  }
  std::printf("[octree] %zu leaves in full (%llu box tests); stop above %llu: at %llu (%llu box tests)\n",
              whole.leaves().size(), (unsigned long long)whole.box_tests(),
              (unsigned long long)options.stop_above_corners, (unsigned long long)corners[0],
              (unsigned long long)tests[0]);
  EXPECT_EQ(corners[0], corners[1]);
  EXPECT_EQ(tests[0], tests[1]);
  EXPECT_GT(corners[0], options.stop_above_corners);
  EXPECT_LE(corners[0], options.stop_above_corners + 7 * 512);
  EXPECT_LT(tests[0], whole.box_tests());
}

TEST(CacheStages, FirstRecordsAreAnIndependentSetWithinTheirRings) {
  Staged s = stage(bunny());
  const CacheContext& ctx = *s.ctx;
  ASSERT_EQ(ctx.options.record_rings, 2);
  PointSelection records = choose_first_records(ctx);
  MeshRings rings(s.points);
  size_t count = 0;
  for (size_t p = 0; p < ctx.n; ++p) {
    if (!records[p]) continue;
    ++count;
    for (uint32_t q : rings.around(p, ctx.options.record_rings)) EXPECT_TRUE(q == p || !records[q]) << p << " " << q;
  }
  // And every other point has a point of larger priority within its rings.
  for (size_t p = 0; p < ctx.n; ++p) {
    if (records[p]) continue;
    bool outranked = false;
    for (uint32_t q : rings.around(p, ctx.options.record_rings)) outranked |= record_priority(q) > record_priority(p);
    EXPECT_TRUE(outranked) << p;
  }
  EXPECT_GT(count, ctx.n / 40);
  EXPECT_LT(count, ctx.n / 5);
}

TEST(CacheStages, BothNearbyRecordSearchesGiveTheSameLists) {
  Staged s = stage(bunny());
  const CacheContext& ctx = *s.ctx;
  Records records;
  records.slot.assign(ctx.n, UINT32_MAX);
  records.is_record = choose_first_records(ctx);
  PointSelection no_fallback(ctx.n, 0), trying(ctx.n, 0);
  // One point in 17 is left to the fallback: it must be left out of both lists.
  for (size_t p = 0; p < ctx.n; p += 17) no_fallback[p] = 1;
  add_record_slots(ctx, records.is_record, no_fallback, records);
  std::vector<uint32_t> record_points;
  for (size_t p = 0; p < ctx.n; ++p) {
    trying[p] = !records.is_record[p] && p % 3 != 0;
    if (records.slot[p] != UINT32_MAX && !no_fallback[p]) record_points.push_back(uint32_t(p));
  }
  MeshRings rings(s.points);
  NearbyRecords from_points = find_nearby_records_from_points(ctx, trying, records, no_fallback, rings);
  NearbyRecords from_records = find_nearby_records_from_records(ctx, trying, record_points, rings);
  EXPECT_EQ(from_points.offsets, from_records.offsets);
  EXPECT_EQ(from_points.records, from_records.records);
  EXPECT_GT(from_points.records.size(), ctx.n);  // several records per point trying
  for (uint32_t q : from_points.records) EXPECT_FALSE(no_fallback[q]);
}

TEST(CacheStages, CornerGatherEqualsABruteForceGather) {
  Mesh mesh = test::sphere(1.0, 2);
  test::append(mesh, test::plane(6));
  CacheOptions small_boxes;
  small_boxes.box_size = 4;
  Staged s = stage(mesh, small_boxes);
  const CacheContext& ctx = *s.ctx;
  const AmbientOctree& octree = ctx.octree;
  PointSelection all(ctx.n, 1);
  CornerUses uses;
  uses.offsets.assign(ctx.n + 1, 0);
  BufferStore store;
  gather_corners(ctx, all, uses, store);
  ASSERT_GT(store.size(), 8u);
  std::map<uint64_t, uint32_t> deepest;  // per corner key, the deepest box that gathered it
  for (size_t p = 0; p < ctx.n; ++p) {
    // Brute force: every distinct box among p's and its neighbours', every
    // corner in front of p (within 1% of a box), summed per key over the
    // distinct (key, depth) pairs.
    std::set<uint32_t> boxes;
    if (octree.leaf_of(p) == UINT32_MAX) continue;
    boxes.insert(octree.leaf_of(p));
    for (uint32_t i = s.points.neighbor_offsets[p]; i < s.points.neighbor_offsets[p + 1]; ++i)
      if (octree.leaf_of(s.points.neighbors[i]) != UINT32_MAX) boxes.insert(octree.leaf_of(s.points.neighbors[i]));
    std::map<uint64_t, double> expected;
    std::set<std::pair<uint64_t, uint32_t>> seen;
    for (uint32_t b : boxes) {
      const auto& leaf = octree.leaves()[b];
      const double size = octree.leaf_size(leaf);
      for (int c = 0; c < 8; ++c) {
        uint64_t key = octree.corner_key(leaf, c);
        Vec3f cp = octree.corner_position(key), x = s.points.position[p];
        double w = 1;
        for (int a = 0; a < 3; ++a) w *= std::max(0.0, 1.0 - std::fabs(double(cp[a]) - x[a]) / size);
        if (!(w > 0) || dot(s.points.normal[p], cp - x) < -0.01 * size) continue;
        if (!seen.insert({key, leaf.depth}).second) continue;
        expected[key] += w;
        deepest[key] = std::max(deepest[key], leaf.depth);
      }
    }
    std::map<uint64_t, double> gathered;
    for (uint32_t u = uses.offsets[p]; u < uses.offsets[p + 1]; ++u) {
      uint64_t key = store.keys[uses.uses[u].key];
      EXPECT_EQ(gathered.count(key), 0u) << "one entry per buffer and point";
      gathered[key] = uses.uses[u].weight;
    }
    ASSERT_EQ(gathered.size(), expected.size()) << p;
    for (const auto& [key, w] : expected) EXPECT_NEAR(gathered[key], w, 1e-5) << p;
  }
  ASSERT_EQ(deepest.size(), store.size()) << "a buffer for every gathered corner, and no other";
  for (size_t b = 0; b < store.size(); ++b)
    EXPECT_FLOAT_EQ(store.buffers[b].t_start, ctx.options.rho * ctx.root_size / float(1u << deepest[store.keys[b]]));
}

TEST(CacheStages, APlanesNearFieldTracesNothing) {
  Staged s = stage(test::plane(16));
  const CacheContext& ctx = *s.ctx;
  CacheCounters counters;
  NearFields near = near_fields_of_all(ctx, counters);
  EXPECT_EQ(counters.rays_near.load(), 0u);
  EXPECT_EQ(counters.near_empty.load(), ctx.n);
  for (uint64_t word : near.blocked) EXPECT_EQ(word, 0u);
}

TEST(CacheStages, ANearFieldBlocksOnlyCellsOfTheHemisphere) {
  // A floor at the foot of a wall: the floor points near the wall trace their
  // near fields, and what they find blocked lies above their horizon.
  Staged s = stage(test::floor_and_wall(1.0));
  const CacheContext& ctx = *s.ctx;
  CacheCounters counters;
  NearFields near = near_fields_of_all(ctx, counters);
  EXPECT_GT(counters.rays_near.load(), 0u);
  size_t blocked_cells = 0;
  for (size_t p = 0; p < ctx.n; ++p)
    for (int c = 0; c < ctx.cell_count; ++c) {
      if (!test_bit(&near.blocked[near.word(p)], c)) continue;
      ++blocked_cells;
      EXPECT_TRUE(test_bit(&near.hemisphere[near.word(p)], c));
      EXPECT_GT(dot(ctx.cells.form_factor(c), s.points.normal[p]), 0.0f);
    }
  EXPECT_GT(blocked_cells, 0u);
}

TEST(CacheOptionTable, PresetsClampsAndNames) {
  CacheOptions fast = cache_preset("fast"), standard = cache_preset("default"), accurate = cache_preset("accurate");
  EXPECT_EQ(fast.buffer_resolution, 6);
  EXPECT_EQ(standard.buffer_resolution, CacheOptions().buffer_resolution);
  EXPECT_EQ(accurate.box_size, 12.0f);
  EXPECT_EQ(accurate.buffer_resolution, 12);
  EXPECT_EQ(accurate.buffer_cell_rays, 3);
  EXPECT_THROW(cache_preset("fastest"), Error);

  CacheOptions wild;
  wild.buffer_resolution = 1;
  wild.buffer_cell_rays = 64;
  wild.box_size = 100;
  wild.horizon_degrees = -5;
  CacheOptions clamped = clamp_cache_options(wild);
  EXPECT_EQ(clamped.buffer_resolution, 2);
  EXPECT_EQ(clamped.buffer_cell_rays, 16);
  EXPECT_EQ(clamped.box_size, 32.0f);
  EXPECT_EQ(clamped.horizon_degrees, 0.0f);
  EXPECT_EQ(resolve_cache_options(wild).cell_rays, 16);

  EXPECT_EQ(find_cache_option("R"), find_cache_option("buffer_resolution"));
  EXPECT_EQ(find_cache_option("buffer_res"), find_cache_option("buffer_resolution"));
  EXPECT_EQ(find_cache_option("nonsense"), nullptr);
  nlohmann::json j = cache_options_json(standard);
  EXPECT_EQ(j.size(), cache_option_table().size());
  for (const CacheOptionSpec& spec : cache_option_table()) {
    ASSERT_TRUE(j.contains(spec.name)) << spec.name;
    EXPECT_DOUBLE_EQ(j[spec.name].get<double>(), spec.get(standard)) << spec.name;
    EXPECT_EQ(spec.get(clamp_cache_options(standard)), spec.get(standard)) << spec.name << ": default out of range";
  }
}
