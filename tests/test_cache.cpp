// The ambient-box cache: its geometry (cube cells, box visibility test), its
// laziness, closed forms, agreement with the Monte Carlo baker, continuity
// across boxes of different sizes, and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "cache/ambient_cache.h"
#include "cache/cube_cells.h"
#include "cache/triangle_bvh.h"
#include "core/parallel.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "reference/monte_carlo.h"
#include "scenes.h"
#include "subdivision/subdivision.h"

using namespace aobox;

namespace {

struct Baked {
  std::unique_ptr<TracedScene> scene;
  SamplePoints points;
  std::vector<float> cache, reference;
  CacheStats stats;
  CacheInspection inspection;
};

Baked bake(const Mesh& mesh, CacheOptions options = {}, uint32_t reference_rays = 0) {
  Baked b;
  b.scene = TracedScene::build(mesh, triangulate(mesh));
  b.points = vertex_points(mesh, vertex_normals(mesh), b.scene->frame());
  b.cache = bake_cache(*b.scene, b.points, options, {}, &b.stats, &b.inspection);
  if (reference_rays) {
    MonteCarloOptions mc;
    mc.rays = reference_rays;
    mc.seed = 99;
    mc.max_distance = options.max_distance;
    b.reference = bake_monte_carlo(*b.scene, b.scene->frame(), b.points, mc);
  }
  return b;
}

double rmse(const std::vector<float>& a, const std::vector<float>& b) {
  double s = 0;
  for (size_t i = 0; i < a.size(); ++i) s += (double(a[i]) - b[i]) * (double(a[i]) - b[i]);
  return std::sqrt(s / double(a.size()));
}

}  // namespace

TEST(CubeCells, SolidAnglesAndFormFactorsAreExact) {
  for (int res : {1, 4, 8, 12}) {
    CubeCells cells(res);
    double omega = 0;
    Vec3d sum;
    for (int c = 0; c < cells.count(); ++c) {
      omega += cells.solid_angle(c);
      sum += Vec3d(cells.form_factor(c));
      // |integral of w| <= integral of |w| = solid angle; it points into the cell.
      EXPECT_LE(length(cells.form_factor(c)), cells.solid_angle(c) * (1 + 1e-5f));
      EXPECT_GT(dot(cells.form_factor(c), cells.centre(c)), 0.0f);
    }
    EXPECT_NEAR(omega, 4 * M_PI, 1e-4) << res;
    EXPECT_NEAR(length(sum), 0.0, 1e-4) << res;
    // The projected solid angle of the hemisphere is pi: for an axis normal the
    // cells split exactly at the horizon, so the sum is exact.
    double projected = 0;
    for (int c = 0; c < cells.count(); ++c) projected += std::fmax(0.0f, dot(Vec3f(0, 0, 1), cells.form_factor(c)));
    if (res % 2 == 0) EXPECT_NEAR(projected, M_PI, 1e-4) << res;  // odd R: side cells straddle
  }
  // For any normal the clamped sum is within a few percent of pi (cells that
  // straddle the horizon); the cache divides by it, so open reads exactly 1.
  CubeCells cells(8);
  Vec3f n = normalize_or_zero(Vec3f(0.3f, -0.5f, 0.8f));
  double projected = 0;
  for (int c = 0; c < cells.count(); ++c) projected += std::fmax(0.0f, dot(n, cells.form_factor(c)));
  EXPECT_NEAR(projected, M_PI, 0.05 * M_PI);
}

TEST(CubeCells, JitteredDirectionsStayInTheirCell) {
  CubeCells cells(8);
  for (int c = 0; c < cells.count(); c += 7) {
    Vec3f d = cells.direction(c, 0.9f, 0.1f);
    EXPECT_NEAR(length(d), 1.0f, 1e-5f);
    // Closer to its own cell centre than to the centre of a far cell.
    EXPECT_GT(dot(d, cells.centre(c)), std::cos(0.3f));
  }
  uint64_t mask[6];
  cells.hemisphere_mask(Vec3f(0, 0, 1), mask);
  int set = 0;
  for (int c = 0; c < cells.count(); ++c) set += test_bit(mask, c);
  EXPECT_EQ(set, 3 * 64);  // the +z face and the upper halves of the four side faces
}

TEST(CubeCells, CellOfADirectionIsTheCellItWasDrawnIn) {
  for (int resolution : {1, 8, 10}) {
    CubeCells cells(resolution);
    for (int c = 0; c < cells.count(); ++c)
      for (float a : {0.01f, 0.5f, 0.99f})
        for (float b : {0.02f, 0.6f, 0.98f}) {
          Vec3f d = cells.direction(c, a, b);
          EXPECT_EQ(cells.cell_of(d), c) << "resolution " << resolution << " a " << a << " b " << b;
          EXPECT_EQ(cells.cell_of(d * 3.5f), c);  // any length
        }
  }
  CubeCells cells(10);
  // Cube corners and edges land in the edge cells of the face their first
  // largest component picks: (1, 1, 1) on +x at i = j = 9, (-1, 1, -1) on -x
  // at i = 9, j = 0, (1, -1, 0) on +x at i = 0, j = 5 (u = y, v = z).
  EXPECT_EQ(cells.cell_of(Vec3f(1, 1, 1)), 99);
  EXPECT_EQ(cells.cell_of(Vec3f(-1, 1, -1)), 109);
  EXPECT_EQ(cells.cell_of(Vec3f(1, -1, 0)), 50);
  // Non-finite and zero directions still give a cell.
  for (Vec3f d : {Vec3f(NAN, 0, 1), Vec3f(INFINITY, 1, 0), Vec3f(0, 0, 0)}) {
    int c = cells.cell_of(d);
    EXPECT_GE(c, 0);
    EXPECT_LT(c, cells.count());
  }
  // A block's jittered direction lies in the cell cell_in_block names (away
  // from a = 0.5 or b = 0.5 exactly, where it lies on the edge both share).
  for (int cell0 : {0, 2, 24, 186, 508})
    for (float a : {0.1f, 0.49f, 0.51f, 0.99f})
      for (float b : {0.05f, 0.45f, 0.55f, 0.97f})
        EXPECT_EQ(cells.cell_of(cells.block_direction(cell0, 2, a, b)), cells.cell_in_block(cell0, 2, a, b));
}

TEST(BoxVisibility, HandMadeCases) {
  std::vector<Vec3f> v = {
      {0.2f, 0.2f, 0.5f},  {0.8f, 0.2f, 0.5f}, {0.5f, 0.8f, 0.5f},  // 0-2: inside the unit box, z = 0.5
      {-1.0f, 0.5f, 0.7f}, {2.0f, 0.4f, 0.7f}, {0.5f, 3.0f, 0.7f},  // 3-5: crosses the box's faces, z = 0.7
      {0.2f, 0.2f, 0.1f},  {0.8f, 0.2f, 0.1f}, {0.5f, 0.8f, 0.1f},  // 6-8: inside, z = 0.1 (behind a plane at 0.3)
      {1.0f, 0.0f, 0.9f},  {2.0f, 0.0f, 0.9f}, {2.0f, 1.0f, 0.9f},  // 9-11: touches the box's edge x = 1
      {0.1f, 0.1f, 0.9f},  {0.5f, 0.5f, 0.9f}, {0.9f, 0.9f, 0.9f},  // 12-14: degenerate (collinear)
      {3.0f, 3.0f, 3.0f},  {4.0f, 3.0f, 3.0f}, {3.0f, 4.0f, 3.0f},  // 15-17: outside the box
  };
  Box3f box{{0, 0, 0}, {1, 1, 1}};
  Vec3f p{0.5f, 0.5f, 0.3f}, up{0, 0, 1};
  auto test = [&](uint32_t a, float tolerance = 0.0f) {
    const std::vector<std::array<uint32_t, 3>> t = {{a, a + 1, a + 2}};
    TriangleBvh bvh(v, t);
    return bvh.any_in_box_front(box, p, up, tolerance);
  };
  EXPECT_TRUE(test(0));          // fully inside, in front
  EXPECT_FALSE(test(0, 0.25f));  // ... but within the tolerance above the plane
  EXPECT_TRUE(test(3));          // crosses the box's faces
  EXPECT_FALSE(test(6));         // only behind the plane
  EXPECT_TRUE(test(9));          // touches the box along an edge
  EXPECT_FALSE(test(12));        // zero area: occludes nothing
  EXPECT_FALSE(test(15));        // outside the box
  // A triangle crossing the plane counts by its part in front.
  std::vector<Vec3f> w = {{0.2f, 0.2f, 0.0f}, {0.8f, 0.2f, 0.0f}, {0.5f, 0.8f, 0.9f}};
  const std::vector<std::array<uint32_t, 3>> one_triangle = {{0, 1, 2}};
  TriangleBvh crossing(w, one_triangle);
  EXPECT_TRUE(crossing.any_in_box_front(box, p, up, 0.0f));
  EXPECT_FALSE(crossing.any_in_box_front(box, p, up, 0.61f));
  // Facing filter: a surface turned against the point's counts, its own does not.
  EXPECT_FALSE(crossing.any_in_box_front(box, p, up, 0.0f, 0.0f) &&
               dot(normalize_or_zero(cross(w[1] - w[0], w[2] - w[0])), up) >= 0.0f);
}

TEST(BoxVisibility, ManyTrianglesMatchBruteForce) {
  // A bumpy grid: the BVH answer equals testing every triangle alone.
  Mesh m = test::plane(24);
  for (auto& p : m.positions) p.z = 0.1 * std::sin(7 * p.x) * std::cos(5 * p.y);
  Triangulation t = triangulate(m);
  std::vector<Vec3f> pos;
  for (auto& p : m.positions) pos.push_back(Vec3f(p));
  TriangleBvh bvh(pos, t.triangles);
  int found[2] = {0, 0}, empty[2] = {0, 0};
  for (int q = 0; q < 200; ++q) {
    Vec3f c{float(std::sin(q * 1.3)), float(std::cos(q * 0.7)), 0.0f};
    Box3f box{c - Vec3f(0.2f, 0.2f, 0.2f), c + Vec3f(0.2f, 0.2f, 0.2f)};
    Vec3f n = normalize_or_zero(Vec3f(float(std::sin(q)), 0.3f, 1.0f));
    float tolerance = q % 2 ? 0.01f : 0.1f;
    // Also with only surfaces facing away from n by some margin counted,
    // which lets the BVH skip whole nodes by their normal bounds.
    for (float max_facing : {2.0f, 0.97f, 0.9f}) {
      bool brute = false;
      for (auto& tri : t.triangles) {
        const std::vector<std::array<uint32_t, 3>> single = {tri};
        TriangleBvh one(pos, single);
        brute |= one.any_in_box_front(box, c, n, tolerance, max_facing);
      }
      EXPECT_EQ(bvh.any_in_box_front(box, c, n, tolerance, max_facing), brute) << q << " " << max_facing;
      ++(brute ? found[max_facing < 1.0f] : empty[max_facing < 1.0f]);
    }
  }
  // Both answers occur, with and without the facing rule.
  EXPECT_GT(found[0], 10);
  EXPECT_GT(empty[0], 10);
  EXPECT_GT(found[1], 10);
  EXPECT_GT(empty[1], 10);
}

TEST(Cache, PlaneIsOpenAndBelowHorizonStaysUntraced) {
  Mesh m = test::plane(32);
  Baked b = bake(m);
  for (float a : b.cache) EXPECT_EQ(a, 1.0f);
  const int res = CacheOptions().buffer_resolution;
  ASSERT_GT(b.stats.buffers, 0u);
  // Every point has normal +z, so exactly the 3 R^2 cells of its hemisphere are
  // ever needed: the cells below the horizon are never traced.
  EXPECT_EQ(b.stats.cells_traced, b.stats.buffers * uint64_t(3 * res * res));
  EXPECT_EQ(b.stats.cells_possible, b.stats.buffers * uint64_t(6 * res * res));
  EXPECT_EQ(b.stats.points_fallback, 0u);
  // Every traced cell takes buffer_cell_rays rays, whatever their number;
  // the open plane still reads exactly 1 (the fractions of full cells are 1).
  for (int cell_rays : {1, 3}) {
    CacheOptions options;
    options.buffer_cell_rays = cell_rays;
    Baked c = bake(m, options);
    for (float a : c.cache) EXPECT_EQ(a, 1.0f);
    EXPECT_EQ(c.stats.cells_traced, b.stats.cells_traced);
    EXPECT_EQ(c.stats.rays_buffer, c.stats.cells_traced * uint64_t(cell_rays)) << cell_rays;
  }
}

TEST(Cache, NoBoxOrBufferWhereNoPointIs) {
  // A small dense patch in a huge coarse plane: boxes and buffers only near points.
  Mesh m;
  test::add_grid(m, -0.1, 0.1, -0.1, 0.1, 0.0, 20);
  test::add_grid(m, -100, 100, -100, 100, -0.5, 1);
  Baked b = bake(m);
  for (const Box3f& box : b.inspection.boxes) {
    bool has_point = false;
    for (const Vec3f& p : b.points.position)
      has_point |= p.x >= box.lo.x && p.x <= box.hi.x && p.y >= box.lo.y && p.y <= box.hi.y && p.z >= box.lo.z &&
                   p.z <= box.hi.z;
    EXPECT_TRUE(has_point);
  }
  for (const Vec3f& c : b.inspection.buffer_positions) {
    float nearest = INFINITY;
    for (const Vec3f& p : b.points.position) nearest = std::fmin(nearest, max_component(abs(p - c)));
    // A buffer sits at a corner of a box holding a point: within two box sizes of it.
    float largest_box = 0;
    for (const Box3f& box : b.inspection.boxes) largest_box = std::fmax(largest_box, box.extent().x);
    EXPECT_LE(nearest, 2 * largest_box);
  }
  EXPECT_LE(b.stats.buffers, 8 * b.stats.boxes);
}

TEST(Cache, InsideClosedSphereIsDark) {
  // Closed form 0. The cache can leak here by parallax: a buffer whose
  // corner lies within rho box sizes of the shell skips that part of it, and
  // its rays escape where the point's own near rays fall short of the far
  // wall. With rho = 2 the worst vertex read 0.021; with rho = 12 the near
  // field reaches the far wall and the leak is 0 (docs/cache.md).
  Mesh m = test::sphere(1.0, 3, true);
  Baked b = bake(m);
  double sum = 0, worst = 0;
  for (size_t i = 0; i < b.cache.size(); ++i) {
    EXPECT_LT(b.cache[i], 0.01f) << "vertex " << i << " source " << int(b.inspection.point_source[i]);
    sum += b.cache[i];
    worst = std::max(worst, double(b.cache[i]));
  }
  std::printf("[cache] inside closed sphere: mean %.4f max %.4f (closed form 0)\n", sum / double(b.cache.size()),
              worst);
  EXPECT_LT(sum / double(b.cache.size()), 0.005);
}

TEST(Cache, OutsideOfSphereIsOpen) {
  Mesh m = test::sphere(1.0, 3);
  Baked b = bake(m);
  for (float a : b.cache) EXPECT_GT(a, 0.98f);
}

TEST(Cache, VGrooveCreaseMatchesClosedForm) {
  // Walls as fine grids so the crease has many vertices; compare crease
  // vertices far from the walls' ends.
  for (double degrees : {60.0, 90.0, 120.0}) {
    double half = degrees * M_PI / 360.0;
    Mesh m;
    const int n = 24;
    const double size = 4.0;
    // Row j of wall `side` (j = 0 is the crease, shared by both walls).
    auto vertex = [&](int side, int i, int j) -> uint32_t {
      if (j == 0) return uint32_t(i);
      return uint32_t((n + 1) + (side > 0 ? 0 : n * (n + 1)) + (j - 1) * (n + 1) + i);
    };
    for (int i = 0; i <= n; ++i) m.positions.push_back({-size + 2 * size * i / n, 0.0, 0.0});
    for (int side : {1, -1})
      for (int j = 1; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          double x = -size + 2 * size * i / n, r = size * j / n;
          m.positions.push_back({x, side * std::sin(half) * r, std::cos(half) * r});
        }
    for (int side : {1, -1})
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          uint32_t a = vertex(side, i, j), b = vertex(side, i + 1, j), c = vertex(side, i + 1, j + 1),
                   d = vertex(side, i, j + 1);
          if (side > 0)
            m.add_face({a, b, c, d});
          else
            m.add_face({a, d, c, b});
        }
    CacheOptions o;
    o.max_distance = 1.0f;  // walls much larger than D: the closed form holds
    Baked b = bake(m, o);
    double expected = std::sin(half), worst = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      if (std::fabs(p.y) > 1e-9 || p.z > 1e-9 || std::fabs(p.x) > 2.0) continue;
      worst = std::max(worst, std::fabs(b.cache[v] - expected));
      // Measured worst 0.020 (60 degrees; 0.052 with rho = 2 and R = 8): the
      // near field's cells decide the crease's sharp occlusion edge.
      EXPECT_NEAR(b.cache[v], expected, 0.03) << degrees << " degrees, x = " << p.x;
    }
    std::printf("[cache] %.0f-degree groove: worst crease error %.4f\n", degrees, worst);
  }
}

TEST(Cache, UnderParallelPlaneWithDistance) {
  const double h = 1.0, d = 2.0;
  Mesh m;
  test::add_grid(m, -8, 8, -8, 8, 0.0, 32, true);
  test::add_grid(m, -8, 8, -8, 8, h, 8, false);
  CacheOptions o;
  o.max_distance = float(d);
  Baked b = bake(m, o);
  double expected = (h / d) * (h / d);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    if (p.z != 0.0 || std::fabs(p.x) > 4 || std::fabs(p.y) > 4) continue;
    EXPECT_NEAR(b.cache[v], expected, 0.05) << p.x << " " << p.y;
  }
}

// With a maximum distance D, a buffer whose rays start beyond D plus a box
// diagonal cannot see anything within D of a point that reads it: it is
// open everywhere and is neither traced nor given hit storage. With the
// default rho = 12 every buffer of this scene is such; with rho = 1 they
// are traced. Both read the closed form.
// A coarse mesh, where the buffers would trace more rays per point than the
// preset's Monte Carlo rays, is baked by Monte Carlo itself, exactly as
// `--method mc --rays direct_rays` bakes it, tracing no more rays.
TEST(Cache, WhereSharingCannotPayThePointsAreBakedByMonteCarlo) {
  Mesh m = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  std::unique_ptr<TracedScene> scene = TracedScene::build(m, triangulate(m));
  SamplePoints points = vertex_points(m, vertex_normals(m), scene->frame());
  CacheOptions o;
  CacheStats stats;
  std::vector<float> cache = bake_cache(*scene, points, o, {}, &stats);
  EXPECT_GT(stats.predicted_buffer_rays, double(o.direct_threshold) * o.direct_rays);
  EXPECT_EQ(stats.points_direct, points.size());
  EXPECT_EQ(stats.buffers, 0u);
  MonteCarloOptions mc;
  mc.rays = o.direct_rays;
  MonteCarloStats mc_stats;
  std::vector<float> direct = bake_monte_carlo(*scene, scene->frame(), points, mc, {}, &mc_stats);
  EXPECT_EQ(cache, direct);
  EXPECT_LE(double(stats.rays_total()), 1.1 * double(mc_stats.rays_traced));
  // With the decision off, the boxes run and trace more than that here.
  o.direct_threshold = 0;
  CacheStats boxes;
  bake_cache(*scene, points, o, {}, &boxes);
  EXPECT_EQ(boxes.points_direct, 0u);
  EXPECT_GT(boxes.rays_total(), mc_stats.rays_traced);
}

// A scene built to make sharing useless: a dense field of random spikes
// (every vertex of a fine grid lifted by up to 3 grid steps), where every
// point's occluders are its own neighbours and nothing a box corner sees is
// valid a point away. The cache must find that out and bake it as Monte
// Carlo: the same RMSE against a reference, no more than 1.1x the rays.
TEST(Cache, DenseRandomDetailCostsNoMoreThanMonteCarlo) {
  const int n = 120;
  std::vector<double> xs(n + 1);
  for (int i = 0; i <= n; ++i) xs[size_t(i)] = -1.0 + 2.0 * i / n;
  Mesh m = test::graded_grid(xs, xs, 0.0);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> lift(0.0, 3.0 * 2.0 / n);
  for (Vec3d& p : m.positions) p.z = lift(random);
  CacheOptions o;
  Baked b = bake(m, o, 1024);
  MonteCarloOptions mc;
  mc.rays = o.direct_rays;
  MonteCarloStats mc_stats;
  std::vector<float> direct = bake_monte_carlo(*b.scene, b.scene->frame(), b.points, mc, {}, &mc_stats);
  const double cache_error = rmse(b.cache, b.reference), mc_error = rmse(direct, b.reference);
  std::printf("[cache] random spikes: RMSE cache %.4f, Monte Carlo %.4f; rays %llu against %llu\n", cache_error,
              mc_error, (unsigned long long)b.stats.rays_total(), (unsigned long long)mc_stats.rays_traced);
  EXPECT_LE(cache_error, 1.02 * mc_error);
  EXPECT_LE(double(b.stats.rays_total()), 1.1 * double(mc_stats.rays_traced));
}

TEST(Cache, BuffersThatCannotReachWithinTheDistanceAreNotTraced) {
  const double h = 1.0, d = 2.0;
  Mesh m;
  test::add_grid(m, -8, 8, -8, 8, 0.0, 32, true);
  test::add_grid(m, -8, 8, -8, 8, h, 8, false);
  double expected = (h / d) * (h / d);
  for (float rho : {12.0f, 1.0f}) {
    CacheOptions o;
    o.direct_threshold = 0;  // the buffers themselves are under test
    o.max_distance = float(d);
    o.near_factor = rho;
    Baked b = bake(m, o);
    std::printf("[cache] parallel planes, D = 2, rho = %.0f: %llu buffers, %llu cells traced, %llu buffer rays\n", rho,
                (unsigned long long)b.stats.buffers, (unsigned long long)b.stats.cells_traced,
                (unsigned long long)b.stats.rays_buffer);
    EXPECT_GT(b.stats.buffers, 0u);
    if (rho > 1) {
      EXPECT_EQ(b.stats.rays_buffer, 0u);
      EXPECT_EQ(b.stats.cells_traced, 0u);
    } else {
      EXPECT_GT(b.stats.rays_buffer, 0u);
    }
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      if (p.z != 0.0 || std::fabs(p.x) > 4 || std::fabs(p.y) > 4) continue;
      EXPECT_NEAR(b.cache[v], expected, 0.05) << "rho " << rho << " at " << p.x << " " << p.y;
    }
  }
}

TEST(Cache, AgreesWithMonteCarloOnBunny) {
  Mesh m = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  Baked b = bake(m, CacheOptions(), 1024);
  double e = rmse(b.cache, b.reference);
  // Measured 0.009-0.010 (docs/cache.md); the bound leaves room for seeds, not for a regression.
  EXPECT_LT(e, 0.02);
  std::vector<double> abs_err;
  for (size_t i = 0; i < b.cache.size(); ++i) abs_err.push_back(std::fabs(double(b.cache[i]) - b.reference[i]));
  std::sort(abs_err.begin(), abs_err.end());
  EXPECT_LT(abs_err[size_t(0.99 * double(abs_err.size() - 1))], 0.08);
}

namespace {
// Bunny, Loop-subdivided twice (29 k vertices): a smooth surface where the
// records' sharing settles most points.
Mesh bunny_subdivided_twice() {
  SubdivisionOptions so;
  so.levels = 2;
  return subdivide(read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj"), so);
}
}  // namespace

// The second level of records (chosen among the points that could not
// interpolate the first) lets more points interpolate, for fewer rays, at
// about the same error; and sharing spreads over a subdivided surface.
TEST(Cache, SecondLevelOfRecordsSharesMoreForFewerRays) {
  Mesh m = bunny_subdivided_twice();
  CacheOptions one_level, two_levels;
  one_level.near_record_levels = 1;
  one_level.direct_threshold = two_levels.direct_threshold = 0;  // the records themselves are under test
  Baked one = bake(m, one_level, 512), two = bake(m, two_levels);
  double e1 = rmse(one.cache, one.reference), e2 = rmse(two.cache, one.reference);
  std::printf("[cache] subdivided bunny: 1 level RMSE %.4f, %.1f rays/pt, %.1f%% shared; 2 levels %.4f, %.1f, %.1f%%\n",
              e1, double(one.stats.rays_total()) / double(m.vertex_count()),
              100.0 * double(one.stats.points_near_shared) / double(m.vertex_count()), e2,
              double(two.stats.rays_total()) / double(m.vertex_count()),
              100.0 * double(two.stats.points_near_shared) / double(m.vertex_count()));
  EXPECT_GT(two.stats.points_near_shared, one.stats.points_near_shared);
  EXPECT_LT(two.stats.rays_total(), one.stats.rays_total());
  EXPECT_LT(e2, e1 + 0.002);
  EXPECT_LT(e2, 0.02);
  // Most of a smooth subdivided surface interpolates.
  EXPECT_GT(two.stats.points_near_shared, m.vertex_count() / 2);
  // Every point with a box is a record, interpolates or is computed alone.
  EXPECT_EQ(one.stats.points_records_later, 0u);
  EXPECT_GT(two.stats.points_records_later, 0u);
  EXPECT_LT(two.stats.points_records_later, two.stats.points_records);
  for (const CacheStats* s : {&one.stats, &two.stats}) {
    uint64_t sum = s->points_records + s->points_near_shared + s->points_computed_alone;
    EXPECT_LE(sum, s->points);
    EXPECT_GE(sum + s->points_fallback + s->points_without_normal, s->points);
  }
}

// Records are read when they agree within near_share_spread: 0.2 since the
// second session of 2026-12-18, 0.1 before. On the smooth subdivided bunny
// the wider spread lets more points interpolate, for 6% fewer rays, at
// about the same error (armadillo Loop x3: 3.4% fewer rays, the same RMSE;
// docs/cache.md, "The dense mesh's plateau").
TEST(Cache, RecordsAgreeingWithinTheSpreadShareForFewerRays) {
  Mesh m = bunny_subdivided_twice();
  CacheOptions narrow, wide;
  narrow.near_share_spread = 0.1f;
  narrow.direct_threshold = wide.direct_threshold = 0;  // the sharing itself is under test
  ASSERT_EQ(wide.near_share_spread, 0.2f);
  Baked a = bake(m, narrow, 512), b = bake(m, wide);
  const double e_narrow = rmse(a.cache, a.reference), e_wide = rmse(b.cache, a.reference);
  std::printf("[cache] subdivided bunny: spread 0.1 RMSE %.5f, %.1f rays/pt; 0.2 RMSE %.5f, %.1f rays/pt\n", e_narrow,
              double(a.stats.rays_total()) / double(m.vertex_count()), e_wide,
              double(b.stats.rays_total()) / double(m.vertex_count()));
  EXPECT_GT(b.stats.points_near_shared, a.stats.points_near_shared);
  EXPECT_LT(double(b.stats.rays_total()), 0.97 * double(a.stats.rays_total()));
  EXPECT_LT(e_wide, e_narrow + 0.0005);
}

TEST(Cache, NoSeamAcrossBoxesOfDifferentSizes) {
  // A floor whose spacing changes tenfold across x = 0 (boxes of different
  // sizes meet there) under a tilted roof, so accessibility varies smoothly.
  Mesh m;
  std::vector<double> xs;
  for (double x = -2.0; x < 0.0; x += 0.02) xs.push_back(x);
  for (double x = 0.0; x <= 2.0001; x += 0.2) xs.push_back(x);
  const int ny = 8;
  for (int j = 0; j <= ny; ++j)
    for (double x : xs) m.positions.push_back({x, -0.4 + 0.8 * j / ny, 0.0});
  uint32_t nx = uint32_t(xs.size());
  for (int j = 0; j < ny; ++j)
    for (uint32_t i = 0; i + 1 < nx; ++i) {
      uint32_t a = uint32_t(j) * nx + i;
      m.add_face({a, a + 1, a + 1 + nx, a + nx});
    }
  test::add_quad(m, {-3, -3, 0.6}, {-3, 3, 0.6}, {3, 3, 1.2}, {3, -3, 1.2});  // faces down
  // Along the middle row, how much the cache's step between neighbours
  // exceeds the reference's: within two coarse spacings of x = 0, where the
  // boxes change size, at most 0.03 (a seam was 0.09); anywhere on the row at
  // most 0.05, the sampling noise of boxes 1.6 wide under a roof 0.6 - 1.2
  // high (over 12 seeds the largest was 0.044, at x = 1.6). Several seeds,
  // so that no bound rests on one lucky draw.
  size_t row = size_t(ny / 2) * nx;
  for (uint64_t seed = 0; seed < 4; ++seed) {
    CacheOptions options;
    options.seed = seed;
    Baked b = bake(m, options, 2048);
    double worst_at_junction = 0, worst = 0;
    for (uint32_t i = 0; i + 1 < nx; ++i) {
      double step = std::fabs(double(b.cache[row + i + 1]) - b.cache[row + i]);
      double ref_step = std::fabs(double(b.reference[row + i + 1]) - b.reference[row + i]);
      worst = std::max(worst, step - ref_step);
      if (std::fabs(xs[i]) < 0.45) worst_at_junction = std::max(worst_at_junction, step - ref_step);
    }
    EXPECT_LT(worst_at_junction, 0.03) << "seed " << seed;
    EXPECT_LT(worst, 0.05) << "seed " << seed;
    EXPECT_GT(b.stats.boxes_per_depth.size(), 1u);
  }
}

TEST(Cache, SameOutputAtAnyThreadCount) {
  Mesh m = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  std::vector<float> one, two;
  {
    ThreadLimit limit(1);
    one = bake(m).cache;
  }
  {
    ThreadLimit limit(2);
    two = bake(m).cache;
  }
  ASSERT_EQ(one.size(), two.size());
  for (size_t i = 0; i < one.size(); ++i) ASSERT_EQ(one[i], two[i]) << i;
}

TEST(Cache, TinyDistanceIsOpen) {
  Mesh m = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  CacheOptions o;
  o.max_distance = 1e-6f;
  Baked b = bake(m, o);
  for (float a : b.cache) EXPECT_GT(a, 0.99f);
}
