// Lightmap bakes: texel points (conservative coverage, seams), closed forms
// per texel through both bakers, padding, EXR and PNG round trips read back
// with OpenEXR and stb_image, and the real binary.
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfStringAttribute.h>
#include <gtest/gtest.h>
#include <half.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

#define STB_IMAGE_IMPLEMENTATION
#define STB_IMAGE_STATIC
#include <stb_image.h>

#include "bake/bake_job.h"
#include "bake/lightmap_bake.h"
#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "output/lightmap.h"
#include "output/lightmap_exr.h"
#include "output/mesh_writer.h"
#include "points/texel_points.h"
#include "points/unwrap.h"
#include "scenes.h"
#include "tracing/scene.h"

namespace aobox {
namespace {

bool exists(const std::string& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0;
}

std::string write_uv_mesh(const std::string& dir, const std::string& name, const Mesh& mesh) {
  std::string p = dir + "/" + name;
  write_mesh(p, mesh, vertex_normals(mesh));
  return p;
}

// Bakes `mesh` (written as OBJ with its UVs) into an EXR and reads it back.
ExrLightmap bake_lightmap(const Mesh& mesh, int texels, BakeMethod method, double distance, uint32_t rays,
                          const std::string& tag, int padding = 0) {
  std::string dir = test::temp_dir(tag);
  BakeJob job;
  job.input = write_uv_mesh(dir, "mesh.obj", mesh);
  job.output = dir + "/lightmap.exr";
  job.method = method;
  job.monte_carlo.rays = rays;
  job.cache = cache_preset("default");
  if (std::isfinite(distance)) job.distance.value = distance;
  job.lightmap.texels = texels;
  job.lightmap.padding = padding;
  job.lightmap.coverage = true;
  run_bake(job);
  return read_lightmap_exr(job.output);
}

float at(const Lightmap& m, double x, double y) {
  return m.value[size_t(std::floor(y)) * size_t(m.width) + size_t(std::floor(x))];
}

// 4 standard errors of K independent samples (docs/accessibility.md §6).
double tolerance(double a, uint32_t rays) { return 4.0 * std::sqrt(std::max(a * (1 - a), 0.01) / rays); }

TEST(Lightmap, PlaneEveryCoveredTexelIsOne) {
  for (BakeMethod method : {BakeMethod::monte_carlo, BakeMethod::cache}) {
    ExrLightmap r = bake_lightmap(test::uv_plane(4), 32, method, INFINITY, 64, "lm-plane");
    ASSERT_EQ(r.map.width, 32);
    ASSERT_TRUE(r.has_coverage);
    size_t covered = 0;
    for (size_t i = 0; i < r.map.value.size(); ++i) {
      if (r.map.state[i] != TexelState::baked) continue;
      ++covered;
      EXPECT_EQ(r.map.value[i], 1.0f) << "texel " << i << " method " << to_string(method);
    }
    EXPECT_EQ(covered, 32u * 32u);  // the UV map fills the square
  }
}

TEST(Lightmap, InsideBoxFaceCentresEdgesCorners) {
  const int R = 96;
  const uint32_t K = 1024;
  Mesh box = test::uv_box({0, 0, 0}, {1, 1, 1}, true, R);
  ExrLightmap r = bake_lightmap(box, R, BakeMethod::monte_carlo, 0.2, K, "lm-box");
  for (int f = 0; f < 6; ++f) {
    double x0, y0, s;
    test::uv_box_chart(f, R, x0, y0, s);
    // Texel centres sit on the chart corners (x0, y0) + (i, j).
    EXPECT_EQ(at(r.map, x0 + s / 2, y0 + s / 2), 1.0f) << "face " << f;  // 0.5 from every wall > D
    EXPECT_NEAR(at(r.map, x0 + s / 2, y0), 0.5, tolerance(0.5, K)) << "edge middle, face " << f;
    EXPECT_NEAR(at(r.map, x0, y0 + s / 2), 0.5, tolerance(0.5, K)) << "edge middle, face " << f;
    EXPECT_NEAR(at(r.map, x0, y0), 0.25, tolerance(0.25, K)) << "corner, face " << f;
    EXPECT_NEAR(at(r.map, x0 + s, y0 + s), 0.25, tolerance(0.25, K)) << "corner, face " << f;
  }
  // Unbounded: nothing escapes a closed box.
  ExrLightmap dark = bake_lightmap(box, R, BakeMethod::monte_carlo, INFINITY, 64, "lm-box-dark");
  for (size_t i = 0; i < dark.map.value.size(); ++i)
    if (dark.map.state[i] == TexelState::baked) ASSERT_EQ(dark.map.value[i], 0.0f) << i;
}

TEST(Lightmap, CacheInsideBoxAndSeams) {
  const int R = 96;
  Mesh box = test::uv_box({0, 0, 0}, {1, 1, 1}, true, R);
  ExrLightmap mc = bake_lightmap(box, R, BakeMethod::monte_carlo, 0.2, 1024, "lm-seam-mc");
  ExrLightmap cache = bake_lightmap(box, R, BakeMethod::cache, 0.2, 1024, "lm-seam-cache");
  // Against Monte Carlo over every covered texel.
  double sum2 = 0;
  size_t n = 0;
  for (size_t i = 0; i < mc.map.value.size(); ++i)
    if (mc.map.state[i] == TexelState::baked) sum2 += std::pow(double(cache.map.value[i] - mc.map.value[i]), 2), ++n;
  double rmse = std::sqrt(sum2 / double(n));
  std::printf("[lightmap] inside box, D = 0.2: cache vs Monte Carlo RMSE %.4f\n", rmse);
  // Measured 0.012; 0.032 when records were read regardless of how near
  // their occluders are (CacheOptions::near_share_reach).
  EXPECT_LT(rmse, 0.02) << "cache vs MC (1024 rays) over " << n << " texels";

  // Seams: the border texels of two charts that meet at a cube edge sample the
  // same edge points; their values must agree.
  Mesh plain = test::uv_box({0, 0, 0}, {1, 1, 1}, true, R);
  std::unique_ptr<TracedScene> scene = TracedScene::build(plain, triangulate(plain));
  TexelOptions to;
  to.width = to.height = R;
  TexelPoints tp = texel_points(plain, triangulate(plain), vertex_normals(plain), scene->frame(), to);
  EXPECT_EQ(tp.stats.charts, 6u);
  EXPECT_EQ(tp.stats.seam_edges, 12u);
  EXPECT_GT(tp.stats.seam_links, 12u * 20u);
  for (const ExrLightmap* m : {&mc, &cache}) {
    double worst = 0, total = 0;
    size_t pairs = 0;
    for (size_t g = 0; g < tp.texels.size(); ++g)
      for (uint32_t k = tp.points.neighbor_offsets[g]; k < tp.points.neighbor_offsets[g + 1]; ++k) {
        uint32_t h = tp.points.neighbors[k];
        if (tp.chart[h] == tp.chart[g]) continue;
        // Only texel pairs at the same 3D point (both on the edge).
        if (length(tp.points.position[h] - tp.points.position[g]) > 1e-4f) continue;
        double d = std::fabs(double(m->map.value[tp.texels[g]] - m->map.value[tp.texels[h]]));
        worst = std::max(worst, d), total += d, ++pairs;
      }
    ASSERT_GT(pairs, 100u);
    // Stated bound: two 1024-ray estimates of one value differ by 0.022 (one
    // standard deviation at A = 0.5); the cache shares buffers across seams.
    EXPECT_LT(total / double(pairs), 0.03) << (m == &mc ? "mc" : "cache");
    // Worst pair: 4 standard deviations for Monte Carlo; the cache's worst
    // (0.16 to 0.23 measured while the cache changed) is where its near field
    // and buffers switch between the two sides of an edge.
    EXPECT_LT(worst, m == &mc ? 0.12 : 0.3) << (m == &mc ? "mc" : "cache");
  }
}

// Texel points read each triangle's UVs through its source corners, so a
// triangulation with another fan than triangulate()'s (the quad split along
// its other diagonal) still maps every texel centre to the point with its UV.
TEST(Lightmap, TexelPointsReadUvsThroughSourceCorners) {
  const int R = 16;
  Mesh m;
  m.positions = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  m.add_face({0, 1, 2, 3});
  m.texcoords = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};  // u = x / 2, v = y
  m.corner_texcoord = {0, 1, 2, 3};
  Triangulation other;
  other.triangles = {{1, 2, 3}, {1, 3, 0}};
  other.source_face = {0, 0};
  other.source_corners = {{1, 2, 3}, {1, 3, 0}};
  for (const Triangulation& tri : {triangulate(m), other}) {
    std::unique_ptr<TracedScene> scene = TracedScene::build(m, tri);
    TexelOptions to;
    to.width = to.height = R;
    TexelPoints tp = texel_points(m, tri, vertex_normals(m), scene->frame(), to);
    ASSERT_EQ(tp.texels.size(), size_t(R * R));
    EXPECT_EQ(tp.stats.charts, 1u);
    EXPECT_EQ(tp.stats.triangles_degenerate_uv, 0u);
    for (size_t g = 0; g < tp.texels.size(); ++g) {
      int x = int(tp.texels[g] % R), y = int(tp.texels[g] / R);
      Vec3d p = scene->frame().to_world(tp.points.position[g]);
      // The centre's point, up to the nudge towards the triangle's centroid
      // (1/1000 of a texel of 2 / R world units, or 4 ray offsets).
      EXPECT_NEAR(p.x, 2.0 * (x + 0.5) / R, 1e-3) << x << " " << y;
      EXPECT_NEAR(p.y, 1.0 - (y + 0.5) / R, 1e-3) << x << " " << y;
      EXPECT_NEAR(p.z, 0.0, 1e-6);
    }
  }
}

TEST(Lightmap, SliverTriangleGetsItsTexels) {
  const int R = 64;
  Mesh m;
  m.positions = {{0, 0, 0}, {8, 0, 0}, {4, 0.01, 0}};
  // In UV the triangle is 0.8 wide and 0.1 texel tall: thinner than a texel.
  m.texcoords = {{0.1f, 0.5f}, {0.9f, 0.5f}, {0.5f, 0.5f + 0.1f / R}};
  m.add_face({0, 1, 2});
  m.corner_texcoord = {0, 1, 2};
  std::unique_ptr<TracedScene> scene = TracedScene::build(m, triangulate(m));
  TexelOptions to;
  to.width = to.height = R;
  TexelPoints tp = texel_points(m, triangulate(m), vertex_normals(m), scene->frame(), to);
  // The base lies on the border between rows 31 and 32 (v = 0.5); the
  // triangle is above it (v > 0.5), i.e. in row 31. Columns 6.4 .. 57.6.
  std::vector<int> expected;
  for (int x = 6; x <= 57; ++x) expected.push_back(31 * R + x);
  ASSERT_EQ(tp.texels.size(), expected.size());
  for (size_t i = 0; i < expected.size(); ++i) EXPECT_EQ(int(tp.texels[i]), expected[i]);
  EXPECT_EQ(tp.stats.centre_outside_texels, expected.size());  // no centre inside: nearest points
  for (size_t i = 0; i < tp.points.size(); ++i) {
    Vec3d p = scene->frame().to_world(tp.points.position[i]);
    EXPECT_NEAR(p.z, 0.0, 1e-6);
    EXPECT_GE(p.x, -1e-6);
    EXPECT_LE(p.x, 8 + 1e-6);
  }
  // Baked: no covered texel without a value.
  ExrLightmap r = bake_lightmap(m, R, BakeMethod::monte_carlo, INFINITY, 16, "lm-sliver");
  size_t covered = 0;
  for (size_t i = 0; i < r.map.value.size(); ++i)
    if (r.map.state[i] == TexelState::baked) {
      ++covered;
      EXPECT_EQ(r.map.value[i], 1.0f);
    }
  EXPECT_EQ(covered, expected.size());
}

TEST(Lightmap, SupersampleAndFaceNormals) {
  Mesh box = test::uv_box({0, 0, 0}, {1, 1, 1}, true, 48);
  std::unique_ptr<TracedScene> scene = TracedScene::build(box, triangulate(box));
  TexelOptions to;
  to.width = to.height = 48;
  to.supersample = 3;
  to.normals = TexelNormals::face;
  TexelPoints tp = texel_points(box, triangulate(box), vertex_normals(box), scene->frame(), to);
  ASSERT_EQ(tp.points.size(), tp.texels.size() * 9);
  for (size_t s = 0; s < tp.points.size(); ++s) {
    Vec3f n = tp.points.normal[s];
    EXPECT_NEAR(length(n), 1.0f, 1e-5f);
    EXPECT_NEAR(max_component(abs(n)), 1.0f, 1e-5f);  // axis-aligned face normals
    // Every sample has its 8 sibling samples as neighbours.
    EXPECT_GE(tp.points.neighbor_offsets[s + 1] - tp.points.neighbor_offsets[s], 8u);
  }
}

namespace {

// Bakes `job`'s lightmap with the cache's default preset into dir/cache.exr
// and with Monte Carlo at `mc_rays` into dir/mc.exr; returns the cache's summary.
BakeSummary bake_cache_and_monte_carlo(BakeJob job, const std::string& dir, uint32_t mc_rays) {
  job.lightmap.padding = 0;
  job.method = BakeMethod::cache;
  job.cache = cache_preset("default");
  job.output = dir + "/cache.exr";
  BakeSummary cache = run_bake(job);
  job.method = BakeMethod::monte_carlo;
  job.monte_carlo.rays = mc_rays;
  job.output = dir + "/mc.exr";
  run_bake(job);
  return cache;
}

// A floor with its own chart and a box of [lo, hi] over it (D = 0.5), baked
// at texels^2.
BakeJob floor_with_box_job(const std::string& dir, const Vec3d& lo, const Vec3d& hi, int texels) {
  BakeJob job;
  job.input = write_uv_mesh(dir, "mesh.obj", test::uv_floor_with_box(lo, hi));
  job.distance.value = 0.5;
  job.lightmap.texels = texels;
  return job;
}

// The cellar's own UVs at texels^2, D = 10% of the diagonal.
BakeJob cellar_job(int texels) {
  BakeJob job;
  job.input = std::string(AOBOX_MESHES) + "/cellar.obj";
  job.distance.fraction_of_diagonal = true;
  job.distance.value = 0.1;
  job.lightmap.texels = texels;
  return job;
}

// The error of the cache's lightmap against Monte Carlo's (dir/cache.exr and
// dir/mc.exr) over the texels both baked.
struct BakedError {
  double rmse = 0, texels = 0;
  float worst = 0;
};
BakedError baked_error(const std::string& dir) {
  Lightmap a = read_lightmap_exr(dir + "/cache.exr").map, b = read_lightmap_exr(dir + "/mc.exr").map;
  BakedError out;
  if (a.value.size() != b.value.size()) return out;
  double sum = 0;
  for (size_t i = 0; i < a.value.size(); ++i) {
    if (a.state[i] != TexelState::baked || b.state[i] != TexelState::baked) continue;
    const float e = std::fabs(a.value[i] - b.value[i]);
    out.worst = std::max(out.worst, e);
    sum += double(e) * e;
    ++out.texels;
  }
  out.rmse = out.texels > 0 ? std::sqrt(sum / out.texels) : 0.0;
  return out;
}

}  // namespace

// The cache's texel gather (cache/texel_gather.h): a large flat chart with a
// box just above it, whose shadow is a smooth gradient within D, is mostly
// interpolated, and within 0.02 RMSE of a 1024-ray Monte Carlo bake.
TEST(Lightmap, CacheInterpolatesMostOfALargeFlatChart) {
  const int R = 128;
  std::string dir = test::temp_dir("lm-gather");
  // Floating: a shadow without a contact.
  BakeSummary cache =
      bake_cache_and_monte_carlo(floor_with_box_job(dir, {0.8, 0.8, 0.05}, {1.2, 1.2, 0.45}, R), dir, 1024);
  const CacheStats& s = cache.cache_stats;
  const double texels = double(s.texels_computed + s.texels_interpolated);
  ASSERT_GT(texels, 0.9 * R * R);
  EXPECT_GE(double(s.texels_interpolated), 0.8 * texels);
  EXPECT_EQ(cache.rays_traced, s.rays_texels);  // the inside test runs lazily, on the computed texels
  Lightmap a = read_lightmap_exr(dir + "/cache.exr").map, b = read_lightmap_exr(dir + "/mc.exr").map;
  double sum = 0, shadowed = 0;
  for (size_t i = 0; i < a.value.size(); ++i) {
    sum += (double(a.value[i]) - b.value[i]) * (double(a.value[i]) - b.value[i]);
    shadowed += b.value[i] < 0.9f;
  }
  EXPECT_LT(std::sqrt(sum / double(a.value.size())), 0.02);
  EXPECT_GT(shadowed, 0.05 * R * R);  // the scene has a shadow to interpolate
}

// Texels read along lines (cache/texel_lines.h): a box standing on the
// floor casts contact shadows that change across its sides and not along
// them. The cells over them fail; the texels between two agreeing texels
// along a side are read from those, each checked by a probe of its own, and
// the lightmap stays within the accuracy of one read texel by texel.
TEST(Lightmap, ContactShadowsAreReadAlongTheirLines) {
  const int R = 128;
  std::string dir = test::temp_dir("lm-lines");
  // Standing: four contact lines.
  BakeSummary cache =
      bake_cache_and_monte_carlo(floor_with_box_job(dir, {0.7, 0.7, 0.0}, {1.3, 1.3, 0.4}, R), dir, 1024);
  EXPECT_GT(cache.cache_stats.texels_on_lines, 60u);  // 153 measured; 0 without the stage
  const BakedError e = baked_error(dir);
  ASSERT_GT(e.texels, 0.5 * R * R);
  EXPECT_LT(e.rmse, 0.02);   // 0.0062 measured
  EXPECT_LT(e.worst, 0.2f);  // 0.074 measured
}

// The texel gather's cell limit per chart (texel_gather.cpp,
// kCellsPerChart = 64): an open plane, one chart, everything agreeing. At
// 24^2 (576 texels, room for 36 cells of 4) it interpolates cells of 2 at
// most, so a quarter of its texels are the cells' corners: computed, or
// read along a line between the 4-lattice's (texel_lines.h) and probed; at
// 64^2 (room for 256) it interpolates cells of 4 and computes about a
// sixteenth, reading none along lines.
TEST(Lightmap, SmallChartsInterpolateOnlySmallCells) {
  const Mesh plane = test::uv_plane(4);
  std::string dir = test::temp_dir("lm-cells");
  auto computed_share = [&](int R) {
    BakeJob job;
    job.input = write_uv_mesh(dir, "plane.obj", plane);
    job.lightmap.texels = R;
    job.lightmap.padding = 0;
    job.method = BakeMethod::cache;
    job.cache = cache_preset("default");
    job.output = dir + "/cache.exr";
    const CacheStats s = run_bake(job).cache_stats;
    return double(s.texels_computed + s.texels_on_lines) / double(s.texels_computed + s.texels_interpolated);
  };
  const double small = computed_share(24), large = computed_share(64);
  EXPECT_GT(small, 0.25);  // the 2-lattice: 13^2 of 24^2 texels
  EXPECT_LT(large, 0.15);  // the 4-lattice: 17^2 of 64^2, and the centres checked
}

// The texel gather's probed border fill (cache/texel_border.h,
// kProbeRays, kProbeTolerance): the cellar's charts are its triangles, so a
// third of its texels lie on chart borders, some of them at contacts where
// a texel reads far darker than every neighbour. Those must be caught by
// their probe and computed: without the probe check the worst texel at
// 512^2 is 0.99 off a Monte Carlo bake, with it 0.30. Since a cell or a
// border texel beside a texel found inside geometry is no longer read from
// the others (corners_agree, neighbour_mean), 0.090: the contact shadows at
// the foot of the geometry standing on the floor are computed.
TEST(Lightmap, ProbedBorderTexelsStayWithinTheirProbe) {
  std::string dir = test::temp_dir("lm-probe");
  BakeSummary cache = bake_cache_and_monte_carlo(cellar_job(512), dir, 256);
  const CacheStats& s = cache.cache_stats;
  EXPECT_GT(s.texels_probed, 1000u);
  const BakedError e = baked_error(dir);
  ASSERT_GT(e.texels, 20000);
  EXPECT_LT(e.worst, 0.2f);  // 0.090 measured; 0.49 with texels found inside left out
  EXPECT_LT(e.rmse, 0.025);
}

// With supersampling a texel at the edge of geometry can read 1.0 at one
// sample and 0 at another, so a probe spreads its rays over the texel's
// samples (cache/texel_border.h). Probed at its middle sample alone, a
// cellar texel at 512^2 with 2 x 2 samples read 1.0 where Monte Carlo reads
// 0.45.
TEST(Lightmap, SupersampledProbesCoverEverySample) {
  std::string dir = test::temp_dir("lm-probe-ss");
  BakeJob job = cellar_job(512);
  job.lightmap.supersample = 2;
  job.lightmap.coverage = true;  // the inside channel: texels either bake fills are left out
  bake_cache_and_monte_carlo(job, dir, 256);
  const BakedError e = baked_error(dir);
  ASSERT_GT(e.texels, 20000);
  EXPECT_LT(e.worst, 0.3f);  // 0.142 measured; 0.552 with the middle sample alone
  EXPECT_LT(e.rmse, 0.02);   // 0.0089 measured
}

TEST(Lightmap, InsideGeometryTexelsAreMarkedAndFilled) {
  // A floor 2 x 2 with its own UV chart, and a closed box standing on it that
  // covers the floor's middle: floor texels under the box see its inside.
  const int R = 64;
  Mesh m = test::uv_plane(8);
  for (Vec3d& p : m.positions) p = p * 2.0;
  test::append(m, test::box({0.75, 0.75, -0.25}, {1.25, 1.25, 0.25}));
  m.corner_texcoord.resize(m.corner_count(), -1);  // the box has no UVs: it only occludes
  std::unique_ptr<TracedScene> scene = TracedScene::build(m, triangulate(m));
  TexelOptions to;
  to.width = to.height = R;
  std::vector<Vec3f> normals = vertex_normals(m);
  TexelPoints tp = texel_points(m, triangulate(m), normals, scene->frame(), to);
  EXPECT_EQ(tp.stats.triangles_without_uv, 12u);
  std::vector<uint8_t> inside = mark_texels_inside(*scene, tp);
  // Texel centres at x = (i + 0.5) / 32 strictly inside (0.75, 1.25): i = 24 .. 39, 16 x 16.
  size_t expected = 0;
  for (size_t g = 0; g < tp.texels.size(); ++g) {
    int x = int(tp.texels[g] % R), y = int(tp.texels[g] / R);
    bool under = x >= 24 && x <= 39 && y >= 24 && y <= 39;
    expected += under;
    if (x >= 23 && x <= 40 && y >= 23 && y <= 40 && !(x == 23 || x == 40 || y == 23 || y == 40))
      EXPECT_TRUE(inside[g]) << x << "," << y;
    if (x < 22 || x > 41 || y < 22 || y > 41) EXPECT_FALSE(inside[g]) << x << "," << y;
  }
  EXPECT_GE(tp.stats.inside_texels, expected);
  EXPECT_LE(tp.stats.inside_texels, expected + 4 * 18);  // at most the ring the box's walls cross
  // The rays counted are those traced, and no more than settle the answer:
  // 8 where the first half met no back face (most of the floor), 9 under
  // the box (every ray hits its inside: the 9th makes a majority), up to 16
  // at the rim.
  std::vector<uint16_t> rays;
  mark_texels_inside(*scene, tp, 16, &rays);
  size_t counted = 0, settled_at_nine = 0;
  for (size_t g = 0; g < tp.texels.size(); ++g) {
    EXPECT_GE(rays[g], inside[g] ? 9 : 8) << g;
    EXPECT_LE(rays[g], 16) << g;
    settled_at_nine += inside[g] && rays[g] == 9;
    counted += rays[g];
  }
  EXPECT_EQ(tp.stats.inside_rays_traced, counted);
  EXPECT_GE(settled_at_nine, expected * 3 / 4);
  // One ray a texel still tests (a majority of one).
  std::vector<uint8_t> one_ray = mark_texels_inside(*scene, tp, 1, &rays);
  EXPECT_EQ(tp.stats.inside_rays_traced, tp.texels.size());
  EXPECT_GE(size_t(std::count(one_ray.begin(), one_ray.end(), uint8_t(1))), expected * 3 / 4);
  EXPECT_LT(counted, 16 * tp.texels.size() * 2 / 3);

  Lightmap map(4, 4);
  for (size_t i = 0; i < 16; ++i) map.state[i] = TexelState::baked, map.value[i] = 0.5f;
  map.state[5] = map.state[6] = TexelState::filled;
  map.value[5] = map.value[6] = 0.0f;
  EXPECT_EQ(fill_marked_texels(map), 0u);
  EXPECT_FLOAT_EQ(map.value[5], 0.5f);
  EXPECT_FLOAT_EQ(map.value[6], 0.5f);
}

// The cache tests texels for being inside geometry before their bake only
// on the first lattice and near texels found inside; the others after it,
// when they read dark. Under a strip 2 texels wide standing on the floor,
// between two lattice columns, no texel the cache bakes reads as the inside
// of geometry (every ray hitting the strip's back faces, about 0): those it
// computed were found inside and filled, as Monte Carlo's test of every
// texel finds them; those it interpolated read their corners.
TEST(Lightmap, CacheFindsTexelsUnderThinGeometryInside) {
  const int R = 128;  // a texel is 1/64 of the 2 x 2 floor
  Mesh m = test::uv_floor_with_box({0.75, 0.75, -0.25}, {1.25, 1.25, 0.25});
  // Columns 21 and 22 (centres 21.5 / 64 and 22.5 / 64), between the lattice's 20 and 24.
  test::append(m, test::box({21.05 / 64, 0.2, -0.1}, {22.95 / 64, 1.8, 0.2}));
  m.corner_texcoord.resize(m.corner_count(), -1);  // the strip only occludes
  std::string dir = test::temp_dir("lm-thin-inside");
  BakeJob job;
  job.input = write_uv_mesh(dir, "mesh.obj", m);
  job.distance.value = 0.5;
  job.lightmap.texels = R;
  job.lightmap.padding = 0;
  job.lightmap.coverage = true;
  job.method = BakeMethod::cache;
  job.cache = cache_preset("default");
  job.output = dir + "/cache.exr";
  const BakeSummary cache = run_bake(job);
  job.method = BakeMethod::monte_carlo;
  job.output = dir + "/mc.exr";
  const BakeSummary mc = run_bake(job);
  const LightmapFile cache_map = read_lightmap(dir + "/cache.exr"), mc_map = read_lightmap(dir + "/mc.exr");
  ASSERT_TRUE(cache_map.has_inside_marks && mc_map.has_inside_marks);
  size_t under = 0, found = 0;
  for (int y = 0; y < R; ++y)
    for (int x = 21; x <= 22; ++x) {
      const size_t t = size_t(y) * R + size_t(x);
      if (mc_map.map.state[t] != TexelState::filled) continue;  // not under the strip
      ++under;
      if (cache_map.map.state[t] == TexelState::filled) {
        ++found;
        continue;
      }
      EXPECT_GT(cache_map.map.value[t], 0.1f) << x << "," << y << ": baked from inside the strip";
    }
  std::printf(
      "[lightmap] under the strip: %zu texels, %zu found inside by the cache; inside in all: cache %zu, "
      "Monte Carlo %zu\n",
      under, found, cache.lightmap.texels.inside_texels, mc.lightmap.texels.inside_texels);
  EXPECT_GT(under, 150u);
  EXPECT_GT(found, 0u);
}

// The same seed gives the same lightmap, inside texels and ray count at any
// thread count, through both bakers (the cellar's per-triangle charts). The
// inside test traces fixed groups of 32 texels together because which rays
// share an Embree packet moves a nearest hit in its last bits. Groups that
// followed the threads' chunks flipped a texel at a rim now and then: 1 ray
// in 1.7 M on the CAD engine at 1024^2, in one run of three. That is too
// rare for this scene to catch; it pins the contract.
TEST(Lightmap, SameLightmapAndInsideTexelsAtAnyThreadCount) {
  std::string dir = test::temp_dir("lm-threads");
  BakeJob job;
  job.input = std::string(AOBOX_MESHES) + "/cellar.obj";
  job.distance = {0.1, true};
  job.lightmap.texels = 256;
  job.lightmap.coverage = true;
  job.monte_carlo.rays = 32;
  job.cache = cache_preset("default");
  for (BakeMethod method : {BakeMethod::monte_carlo, BakeMethod::cache}) {
    job.method = method;
    std::vector<float> first;
    uint64_t first_rays = 0;
    size_t first_inside = 0;
    for (int threads : {1, 2, 3}) {
      SCOPED_TRACE(std::to_string(int(method)) + " at " + std::to_string(threads) + " threads");
      job.threads = threads;
      job.output = dir + "/out" + std::to_string(threads) + ".exr";
      const BakeSummary summary = run_bake(job);
      const LightmapFile map = read_lightmap(job.output);
      if (threads == 1) {
        first = map.map.value;
        first_rays = summary.rays_traced;
        first_inside = summary.lightmap.texels.inside_texels;
        EXPECT_GT(first_inside, 0u);
        continue;
      }
      EXPECT_EQ(map.map.value, first);
      EXPECT_EQ(summary.rays_traced, first_rays);
      EXPECT_EQ(summary.lightmap.texels.inside_texels, first_inside);
    }
  }
}

TEST(Lightmap, PaddingReachesNAndInfFillsAll) {
  const int W = 40, H = 30, N = 5;
  Lightmap map(W, H);
  for (int y = 10; y < 15; ++y)
    for (int x = 12; x < 20; ++x)
      map.state[size_t(y * W + x)] = TexelState::baked, map.value[size_t(y * W + x)] = 0.75f;
  Lightmap inf = map;
  pad_lightmap(map, N);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      int dx = std::max({12 - x, x - 19, 0}), dy = std::max({10 - y, y - 14, 0});
      int chebyshev = std::max(dx, dy);
      TexelState s = map.state[size_t(y * W + x)];
      if (chebyshev == 0) continue;
      if (chebyshev <= N) {
        EXPECT_EQ(s, TexelState::padded) << x << "," << y;
        EXPECT_FLOAT_EQ(map.value[size_t(y * W + x)], 0.75f);
      } else {
        EXPECT_EQ(s, TexelState::empty) << x << "," << y;
      }
    }
  EXPECT_EQ(pad_lightmap(inf, kPaddingAll), size_t(W * H - 40));
  EXPECT_EQ(inf.count(TexelState::empty), 0u);
  EXPECT_EQ(parse_padding("inf"), kPaddingAll);
  EXPECT_EQ(parse_padding("16"), 16);
  EXPECT_THROW(parse_padding("-1"), Error);
  EXPECT_THROW(parse_padding("abc"), Error);

  // A bake: no empty texel within N of a chart of the box, and every padded
  // texel continues its chart (within the chart's value range).
  const int R = 96;
  ExrLightmap r =
      bake_lightmap(test::uv_box({0, 0, 0}, {1, 1, 1}, true, R), R, BakeMethod::monte_carlo, 0.2, 64, "lm-pad", 2);
  for (int y = 0; y < R; ++y)
    for (int x = 0; x < R; ++x) {
      bool near_chart = false;
      for (int dy = -2; dy <= 2; ++dy)
        for (int dx = -2; dx <= 2; ++dx) {
          int xx = x + dx, yy = y + dy;
          if (xx >= 0 && yy >= 0 && xx < R && yy < R && r.map.state[size_t(yy * R + xx)] == TexelState::baked)
            near_chart = true;
        }
      if (near_chart) EXPECT_GT(r.map.value[size_t(y * R + x)], 0.1f) << x << "," << y;
    }
}

Lightmap random_map(int w, int h, unsigned seed) {
  Lightmap m(w, h);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (size_t i = 0; i < m.value.size(); ++i) {
    m.value[i] = u(rng);
    m.state[i] = (i % 7) ? TexelState::baked : TexelState::empty;
  }
  return m;
}

TEST(Lightmap, ExrRoundTripFloatAndHalf) {
  std::string dir = test::temp_dir("lm-exr");
  Lightmap m = random_map(37, 23, 1);
  for (bool half_y : {false, true}) {
    std::string path = dir + (half_y ? "/h.exr" : "/f.exr");
    LightmapWriteOptions o;
    o.half = half_y;
    o.coverage = true;
    o.attributes = {{"aoboxVersion", AOBOX_VERSION}, {"aoboxMethod", "mc"}};
    write_lightmap(path, m, o);
    // Read back with OpenEXR itself.
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    EXPECT_EQ(header.compression(), Imf::ZIP_COMPRESSION);
    ASSERT_NE(header.channels().findChannel("Y"), nullptr);
    EXPECT_EQ(header.channels().findChannel("Y")->type, half_y ? Imf::HALF : Imf::FLOAT);
    ASSERT_NE(header.channels().findChannel("A"), nullptr);
    const auto* version = header.findTypedAttribute<Imf::StringAttribute>("aoboxVersion");
    ASSERT_NE(version, nullptr);
    EXPECT_EQ(version->value(), AOBOX_VERSION);
    std::vector<float> y(m.value.size()), a(m.value.size());
    Imf::FrameBuffer fb;
    fb.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(y.data()), sizeof(float), sizeof(float) * 37));
    fb.insert("A", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(a.data()), sizeof(float), sizeof(float) * 37));
    file.setFrameBuffer(fb);
    file.readPixels(0, 22);
    for (size_t i = 0; i < y.size(); ++i) {
      float expect = half_y ? float(half(m.value[i])) : m.value[i];
      ASSERT_EQ(y[i], expect) << i;
      ASSERT_EQ(a[i], m.covered(i) ? 1.0f : 0.0f) << i;
    }
    ExrLightmap back = read_lightmap_exr(path);
    EXPECT_TRUE(back.has_coverage);
    EXPECT_EQ(back.half, half_y);
    for (size_t i = 0; i < y.size(); ++i) ASSERT_EQ(back.map.covered(i), m.covered(i));
  }
  EXPECT_FALSE(exists(dir + "/missing.exr"));
  EXPECT_THROW(read_lightmap_exr(dir + "/missing.exr"), Error);
}

TEST(Lightmap, PngRoundTrip8And16BitLinearAndSrgb) {
  std::string dir = test::temp_dir("lm-png");
  Lightmap m = random_map(29, 17, 2);
  for (int bits : {8, 16})
    for (bool srgb : {false, true}) {
      std::string path = dir + "/m" + std::to_string(bits) + (srgb ? "s" : "l") + ".png";
      LightmapWriteOptions o;
      o.png_bits = bits;
      o.srgb = srgb;
      o.coverage = true;
      write_lightmap(path, m, o);
      int w = 0, h = 0, ch = 0;
      const double top = bits == 16 ? 65535.0 : 255.0;
      ASSERT_EQ(stbi_is_16_bit(path.c_str()), bits == 16 ? 1 : 0);
      std::vector<double> stored;
      if (bits == 16) {
        stbi_us* p = stbi_load_16(path.c_str(), &w, &h, &ch, 2);
        ASSERT_NE(p, nullptr);
        for (int i = 0; i < w * h * 2; ++i) stored.push_back(p[i]);
        stbi_image_free(p);
      } else {
        stbi_uc* p = stbi_load(path.c_str(), &w, &h, &ch, 2);
        ASSERT_NE(p, nullptr);
        for (int i = 0; i < w * h * 2; ++i) stored.push_back(p[i]);
        stbi_image_free(p);
      }
      ASSERT_EQ(w, 29);
      ASSERT_EQ(h, 17);
      EXPECT_EQ(ch, 2);
      for (size_t i = 0; i < m.value.size(); ++i) {
        double v = m.value[i];
        if (srgb) v = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1 / 2.4) - 0.055;
        ASSERT_EQ(stored[2 * i], std::round(v * top)) << i;
        ASSERT_EQ(stored[2 * i + 1], m.covered(i) ? top : 0.0) << i;
      }
      LightmapFile back = read_lightmap(path);
      for (size_t i = 0; i < m.value.size(); ++i) {
        // Quantisation: half a step (linear); sRGB steps are at most 13/255 wide near 1... near 0 1/(12.92*255).
        double step = srgb ? 0.5 * 13.0 / top : 0.5 / top;
        ASSERT_NEAR(back.map.value[i], m.value[i], step + 1e-6) << i;
        ASSERT_EQ(back.map.covered(i), m.covered(i));
      }
    }
}

TEST(Lightmap, UnwrapMakesNonOverlappingChartsInTheSquare) {
  Mesh m = test::box({0, 0, 0}, {1, 2, 3});
  UnwrapStats stats;
  UnwrapOptions uo;
  uo.resolution = 128;
  Mesh u = unwrap_mesh(m, uo, &stats);
  EXPECT_EQ(stats.charts, 6u);
  ASSERT_TRUE(u.has_texcoords());
  for (const Vec2f& t : u.texcoords) {
    EXPECT_GE(t.u, 0.0f);
    EXPECT_LE(t.u, 1.0f);
    EXPECT_GE(t.v, 0.0f);
    EXPECT_LE(t.v, 1.0f);
  }
  std::unique_ptr<TracedScene> scene = TracedScene::build(u, triangulate(u));
  TexelOptions to;
  to.width = to.height = 128;
  TexelPoints tp = texel_points(u, triangulate(u), vertex_normals(u), scene->frame(), to);
  EXPECT_EQ(tp.stats.overlapping_texels, 0u);
  EXPECT_EQ(tp.stats.charts, 6u);
  EXPECT_GT(double(tp.stats.covered_texels), 0.3 * 128 * 128);  // a reasonable fill
}

// Many separate parts, as a building exported from IFC is: a grid of small
// boxes of different sizes, each with a flap folded back under its top at
// 30 degrees, wound as the top is (so both face up, as the house's slab edges
// do). Joining the flap to the top folds the chart onto itself.
Mesh boxes_with_folded_flaps(int per_side) {
  Mesh m;
  for (int i = 0; i < per_side; ++i)
    for (int j = 0; j < per_side; ++j) {
      const double size = 0.5 + 0.1 * ((i * 7 + j * 3) % 5);  // five sizes, so the shelves differ
      const Vec3d lo{2.0 * i, 2.0 * j, 0}, hi{lo.x + size, lo.y + size, size};
      test::append(m, test::box(lo, hi));
      const double reach = 0.5 * size;  // the flap runs back under the top, down 30 degrees
      const Vec3d a{hi.x, lo.y, hi.z}, b{hi.x, hi.y, hi.z};
      const Vec3d c{hi.x - reach, hi.y, hi.z - reach * std::tan(M_PI / 6)}, d{c.x, lo.y, c.z};
      test::add_quad(m, a, b, c, d);
      if (face_area_normal(m, m.face_count() - 1).z < 0) std::reverse(m.face_vertices.end() - 4, m.face_vertices.end());
    }
  return m;
}

// The texels whose centre lies strictly inside triangles of two different
// faces (a chart folded onto itself, or two charts overlapping).
size_t texels_under_two_faces(const Mesh& u, int resolution) {
  std::vector<uint32_t> owner(size_t(resolution) * resolution, UINT32_MAX);
  size_t shared = 0;
  Triangulation tri = triangulate(u);
  for (size_t t = 0; t < tri.triangles.size(); ++t) {
    std::array<Vec2f, 3> p;
    for (int i = 0; i < 3; ++i) p[i] = u.texcoords[size_t(u.corner_texcoord[tri.source_corners[t][i]])];
    auto edge = [&](const Vec2f& a, const Vec2f& b, double x, double y) {
      return (double(b.u) - a.u) * (y - a.v) - (x - a.u) * (double(b.v) - a.v);
    };
    const double area = edge(p[0], p[1], p[2].u, p[2].v);
    if (area <= 0) continue;  // the unwrap never mirrors; zero area covers nothing
    const uint32_t face = tri.source_face[t];
    auto texel_range = [resolution](float a, float b, float c) {
      const double lo = std::min({a, b, c}) * resolution, hi = std::max({a, b, c}) * resolution;
      return std::pair<int, int>{std::max(0, int(lo)), std::min(resolution - 1, int(hi))};
    };
    const auto [x0, x1] = texel_range(p[0].u, p[1].u, p[2].u);
    const auto [y0, y1] = texel_range(p[0].v, p[1].v, p[2].v);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const double cx = (x + 0.5) / resolution, cy = (y + 0.5) / resolution;
        if (edge(p[0], p[1], cx, cy) <= 0 || edge(p[1], p[2], cx, cy) <= 0 || edge(p[2], p[0], cx, cy) <= 0) continue;
        uint32_t& o = owner[size_t(y) * resolution + x];
        if (o != UINT32_MAX && o != face) ++shared;
        o = face;
      }
  }
  return shared;
}

TEST(Lightmap, UnwrapOfManyFoldedPartsHasNoTexelInTwoCharts) {
  Mesh m = boxes_with_folded_flaps(15);  // 225 parts, 1575 faces
  for (int resolution : {256, 600, 1024}) {
    UnwrapOptions uo;
    uo.resolution = resolution;
    UnwrapStats stats;
    Mesh u = unwrap_mesh(m, uo, &stats);
    EXPECT_EQ(stats.charts, 225u * 7u) << resolution;  // a flap is a chart of its own, not joined to its top
    EXPECT_EQ(texels_under_two_faces(u, resolution), 0u) << resolution;
    // The bake's own measure (the warning) agrees.
    Triangulation tri = triangulate(u);
    std::unique_ptr<TracedScene> scene = TracedScene::build(u, tri);
    TexelOptions to;
    to.width = to.height = resolution;
    TexelPoints tp = texel_points(u, tri, vertex_normals(u), scene->frame(), to);
    EXPECT_EQ(tp.stats.overlapping_texels, 0u) << resolution;
    EXPECT_GT(double(tp.stats.covered_texels), 0.2 * resolution * resolution) << resolution;
  }
}

// The overlap warning sends the user to --unwrap only when --unwrap was not
// used (it told an --unwrap bake to "use --unwrap").
TEST(Lightmap, OverlapWarningNamesUnwrapOnlyWithoutIt) {
  LightmapStats s;
  s.texels.covered_texels = 100;
  s.texels.overlapping_texels = 5;
  EXPECT_NE(lightmap_warning_summary(s).find("use --unwrap"), std::string::npos);
  s.unwrap.charts = 3;
  const std::string unwrapped = lightmap_warning_summary(s);
  EXPECT_EQ(unwrapped.find("--unwrap"), std::string::npos) << unwrapped;
  EXPECT_NE(unwrapped.find("5 of 100 covered texels"), std::string::npos) << unwrapped;
}

// --- The real binary -----------------------------------------------------------

struct CliRun {
  int exit_code = -1;
  std::string err;
};

CliRun run(const std::string& dir, const std::string& args) {
  std::string err_file = dir + "/stderr.txt";
  std::string cmd = std::string(AOBOX_BIN) + " " + args + " > /dev/null 2> " + err_file + " < /dev/null";
  int status = std::system(cmd.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream in(err_file);
  std::stringstream ss;
  ss << in.rdbuf();
  r.err = ss.str();
  return r;
}

TEST(LightmapCli, BakesExrAndPngThroughBothBakers) {
  std::string dir = test::temp_dir("lm-cli");
  std::string mesh = write_uv_mesh(dir, "box.obj", test::uv_box({0, 0, 0}, {1, 1, 1}, true, 48));
  CliRun mc = run(dir, "bake " + mesh + " --texels 48 -o " + dir + "/mc.exr --distance 0.2 --rays 64 --coverage");
  ASSERT_EQ(mc.exit_code, 0) << mc.err;
  CliRun cache =
      run(dir, "bake " + mesh + " --texels 48 -o " + dir + "/cache.exr --method cache --distance 0.2 --half");
  ASSERT_EQ(cache.exit_code, 0) << cache.err;
  CliRun png = run(dir, "bake " + mesh + " --texels 48 -o " + dir + "/mc.png --distance 0.2 --rays 64 --bits 16");
  ASSERT_EQ(png.exit_code, 0) << png.err;
  ExrLightmap e = read_lightmap_exr(dir + "/mc.exr");
  ExrLightmap c = read_lightmap_exr(dir + "/cache.exr");
  LightmapFile p = read_lightmap(dir + "/mc.png");
  EXPECT_TRUE(c.half);
  ASSERT_EQ(e.map.width, 48);
  ASSERT_EQ(p.map.width, 48);
  bool found = false;
  for (const auto& [k, v] : e.attributes) found |= k == "aoboxMethod" && v == "mc";
  EXPECT_TRUE(found);
  // Same seed, same Monte Carlo values: the PNG holds them to 16 bits.
  for (size_t i = 0; i < e.map.value.size(); ++i) ASSERT_NEAR(p.map.value[i], e.map.value[i], 0.5 / 65535 + 1e-7);
  // Compare: lightmaps, metrics over covered texels, heatmap PNG.
  CliRun cmp = run(dir, "compare " + dir + "/mc.exr " + dir + "/cache.exr --heatmap " + dir + "/heat.png");
  EXPECT_EQ(cmp.exit_code, 0) << cmp.err;
  EXPECT_TRUE(exists(dir + "/heat.png"));
}

TEST(LightmapCli, MeshWithoutUvsNamesUnwrapAndUnwrapWorks) {
  std::string dir = test::temp_dir("lm-cli-unwrap");
  std::string mesh = dir + "/box.obj";
  test::write_obj(mesh, test::box({0, 0, 0}, {1, 1, 1}));
  CliRun r = run(dir, "bake " + mesh + " --texels 32 -o " + dir + "/out.exr");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("--unwrap"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.exr"));

  CliRun u = run(dir, "bake " + mesh + " --texels 32 -o " + dir + "/out.png --unwrap --rays 16");
  ASSERT_EQ(u.exit_code, 0) << u.err;
  EXPECT_TRUE(exists(dir + "/out.png"));
  ASSERT_TRUE(exists(dir + "/out_unwrapped.obj"));
  Mesh back = read_mesh(dir + "/out_unwrapped.obj");
  EXPECT_TRUE(back.has_texcoords());
  EXPECT_EQ(back.vertex_count(), 8u);
  // Rebaking the unwrapped mesh needs no --unwrap and gives the same lightmap.
  CliRun again = run(dir, "bake " + dir + "/out_unwrapped.obj --texels 32 -o " + dir + "/again.png --rays 16");
  ASSERT_EQ(again.exit_code, 0) << again.err;
  LightmapFile p1 = read_lightmap(dir + "/out.png"), p2 = read_lightmap(dir + "/again.png");
  size_t differ = 0;
  for (size_t i = 0; i < p1.map.value.size(); ++i) differ += std::fabs(p1.map.value[i] - p2.map.value[i]) > 1.5 / 255;
  EXPECT_EQ(differ, 0u);

  CliRun no_texels = run(dir, "bake " + mesh + " -o " + dir + "/x.exr");
  EXPECT_EQ(no_texels.exit_code, 1) << no_texels.err;
  EXPECT_NE(no_texels.err.find("--texels"), std::string::npos) << no_texels.err;
}

// A mesh whose UVs cover no texel (here all at one point) used to give an
// empty lightmap and exit 0: now refused, naming why, and nothing written.
TEST(LightmapCli, LayoutCoveringNoTexelIsRefused) {
  std::string dir = test::temp_dir("lm-cli-empty");
  std::string mesh = dir + "/collapsed.obj";
  test::write_text(mesh, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.5 0.5\nf 1/1 2/1 3/1\n");
  CliRun r = run(dir, "bake " + mesh + " --texels 32 --rays 4 -o " + dir + "/out.exr");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find(mesh + ": covers no texel of the lightmap (1 triangles of zero UV area"), std::string::npos)
      << r.err;
  EXPECT_FALSE(exists(dir + "/out.exr"));
}

// A layout whose margins alone do not fit used to give an empty lightmap and
// exit 0 (a CAD engine's 22 714 charts at 512^2): now a usage error that
// names the file and the resolution that holds them, and writes nothing.
TEST(LightmapCli, UnwrapOfMoreChartsThanTheTexelsHoldIsAUsageError) {
  std::string dir = test::temp_dir("lm-cli-unwrap-full");
  Mesh boxes;
  for (int i = 0; i < 60; ++i) test::append(boxes, test::box({3.0 * i, 0, 0}, {3.0 * i + 1, 1, 1}));
  std::string mesh = dir + "/boxes.obj";
  test::write_obj(mesh, boxes);  // 360 charts: 7 x 7 fit in 32^2 with 4-texel margins, 31 x 31 in 128^2
  CliRun r = run(dir, "bake " + mesh + " --texels 32 --unwrap --rays 4 -o " + dir + "/out.exr");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find(mesh + ": --unwrap makes 360 charts"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("use --texels 128 or more"), std::string::npos) << r.err;
  EXPECT_FALSE(exists(dir + "/out.exr"));
  EXPECT_FALSE(exists(dir + "/out_unwrapped.obj"));
  CliRun enough = run(dir, "bake " + mesh + " --texels 128 --unwrap --rays 4 -o " + dir + "/out.exr");
  EXPECT_EQ(enough.exit_code, 0) << enough.err;
  EXPECT_TRUE(exists(dir + "/out.exr"));
}

}  // namespace
}  // namespace aobox
