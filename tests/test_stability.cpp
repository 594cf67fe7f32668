// Numerical stability on stiff and extreme cases (issue 6, docs/stability.md).
//
// Every case is a generated scene baked by both bakers, the Monte Carlo baker
// (bake_monte_carlo) and the ambient-box cache (bake_cache, preset
// "default"), and each bake is checked for
//   - finite output in [0, 1],
//   - determinism: the same result twice, and at 1 and 2 threads, bit for bit,
//   - a bounded octree (CacheStats::max_depth <= 20),
//   - a stated error against a closed form or a high-ray Monte Carlo
//     reference (4096 rays, another seed).
// Monte Carlo tolerances are statistical, four standard errors of K
// independent samples, 4 sqrt(max(A(1-A), 0.01) / K) (the stratified set does
// better); cache bounds sit above the error measured when the test was
// written, so that they catch a regression rather than noise
// (docs/stability.md has the numbers, printed here as "[stability]" lines).
// No timing asserts; the scenes are small (the whole file runs in well under a
// minute in Release on 2 cores).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "cache/ambient_cache.h"
#include "core/parallel.h"
#include "mesh/mesh_check.h"
#include "reference/monte_carlo.h"
#include "scenes.h"
#include "tracing/ray_offset.h"
#include "tracing/scene.h"

using namespace aobox;

namespace {

constexpr uint32_t kRays = 256;            // Monte Carlo rays of the baker under test
constexpr uint32_t kReferenceRays = 4096;  // the high-ray reference (error 4x smaller)
constexpr uint32_t kMaxOctreeDepth = 20;   // AmbientOctree::kMaxDepth, the depth bound the issue asks for

double mc_tolerance(double a, uint32_t rays = kRays) { return 4.0 * std::sqrt(std::max(a * (1 - a), 0.01) / rays); }

bool bitwise_equal(const std::vector<float>& a, const std::vector<float>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0);
}

struct BakeSetup {
  float max_distance = INFINITY;  // world units (= scene units)
  uint64_t seed = 3;
  const std::vector<Vec3f>* normals = nullptr;       // default: vertex_normals(mesh)
  const std::vector<uint32_t>* mc_subset = nullptr;  // Monte Carlo on these points only (large scenes)
  bool repeat_at_two_threads = true;                 // the "same result twice" run (skipped on the largest scene)
  bool boxes = false;  // the cache's boxes under test: no direct decision (direct_threshold 0)
};

struct Bakes {
  std::unique_ptr<TracedScene> scene;
  SamplePoints points;
  std::vector<float> mc;     // per point, or per mc_subset entry
  std::vector<float> cache;  // per point
  CacheStats stats;
};

void expect_valid(const std::vector<float>& values, const char* baker) {
  size_t bad = 0;
  for (float a : values) bad += !(std::isfinite(a) && a >= 0.0f && a <= 1.0f);
  EXPECT_EQ(bad, 0u) << baker << ": values not finite or outside [0, 1]";
}

// Both bakers at 2 threads, again at 2 and at 1; checks validity, determinism
// and the octree depth bound.
Bakes bake_both(const Mesh& mesh, const BakeSetup& setup = {}) {
  Bakes b;
  b.scene = TracedScene::build(mesh, triangulate(mesh));
  std::vector<Vec3f> normals = setup.normals ? *setup.normals : vertex_normals(mesh);
  b.points = vertex_points(mesh, normals, b.scene->frame());
  MonteCarloOptions mc;
  mc.rays = kRays;
  mc.seed = setup.seed;
  mc.max_distance = setup.max_distance;
  CacheOptions cache = cache_preset("default");
  cache.seed = setup.seed;
  cache.max_distance = setup.max_distance;
  if (setup.boxes) cache.direct_threshold = 0;
  auto run = [&](int threads, std::vector<float>& m, std::vector<float>& c, CacheStats& stats) {
    ThreadLimit limit(threads);
    m = bake_monte_carlo(*b.scene, b.scene->frame(), b.points, mc, {}, nullptr, setup.mc_subset);
    c = bake_cache(*b.scene, b.points, cache, {}, &stats);
  };
  run(2, b.mc, b.cache, b.stats);
  expect_valid(b.mc, "mc");
  expect_valid(b.cache, "cache");
  EXPECT_LE(b.stats.max_depth, kMaxOctreeDepth);
  std::vector<float> mc_again, cache_again;
  CacheStats stats_again;
  if (setup.repeat_at_two_threads) {
    run(2, mc_again, cache_again, stats_again);
    EXPECT_TRUE(bitwise_equal(b.mc, mc_again)) << "mc: two runs differ";
    EXPECT_TRUE(bitwise_equal(b.cache, cache_again)) << "cache: two runs differ";
  }
  run(1, mc_again, cache_again, stats_again);
  EXPECT_TRUE(bitwise_equal(b.mc, mc_again)) << "mc: 1 and 2 threads differ";
  EXPECT_TRUE(bitwise_equal(b.cache, cache_again)) << "cache: 1 and 2 threads differ";
  return b;
}

// The 4096-ray Monte Carlo reference on `subset` (all points when empty).
std::vector<float> reference(const Bakes& b, const std::vector<uint32_t>& subset, float max_distance = INFINITY) {
  MonteCarloOptions o;
  o.rays = kReferenceRays;
  o.seed = 1009;
  o.max_distance = max_distance;
  return bake_monte_carlo(*b.scene, b.scene->frame(), b.points, o, {}, nullptr, subset.empty() ? nullptr : &subset);
}

std::vector<uint32_t> all_points(size_t n) {
  std::vector<uint32_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = uint32_t(i);
  return v;
}

struct Errors {
  size_t n = 0;
  double mean = 0, rmse = 0, p95 = 0, max = 0, bias = 0;
  size_t worst = 0;  // point index of the largest error
};

// Errors of values[i] (for point subset[i], or i) against expected[i]; NaN
// entries of `expected` are skipped.
Errors errors(const std::vector<float>& values, const std::vector<double>& expected,
              const std::vector<uint32_t>* points = nullptr) {
  Errors e;
  std::vector<double> abs_err;
  for (size_t i = 0; i < values.size() && i < expected.size(); ++i) {
    if (std::isnan(expected[i])) continue;
    double d = double(values[i]) - expected[i];
    abs_err.push_back(std::fabs(d));
    e.bias += d;
    e.rmse += d * d;
    if (std::fabs(d) >= e.max) {
      e.max = std::fabs(d);
      e.worst = points ? (*points)[i] : i;
    }
  }
  e.n = abs_err.size();
  if (e.n == 0) return e;
  for (double a : abs_err) e.mean += a;
  e.mean /= double(e.n);
  e.bias /= double(e.n);
  e.rmse = std::sqrt(e.rmse / double(e.n));
  std::sort(abs_err.begin(), abs_err.end());
  e.p95 = abs_err[std::min(e.n - 1, size_t(0.95 * double(e.n)))];
  return e;
}

// values (per point) picked at `subset`.
std::vector<float> pick(const std::vector<float>& values, const std::vector<uint32_t>& subset) {
  std::vector<float> v;
  for (uint32_t i : subset) v.push_back(values[i]);
  return v;
}
std::vector<double> as_double(const std::vector<float>& v) { return std::vector<double>(v.begin(), v.end()); }

void report(const std::string& name, const char* baker, const Errors& e) {
  std::printf("[stability] %-34s %-6s n=%-6zu mean=%.4f rmse=%.4f p95=%.4f max=%.4f bias=%+.4f (worst point %zu)\n",
              name.c_str(), baker, e.n, e.mean, e.rmse, e.p95, e.max, e.bias, e.worst);
}
void report_stats(const std::string& name, const CacheStats& s) {
  std::printf("[stability] %-34s cache  depth=%u boxes=%llu buffers=%llu fallback=%llu no-normal=%llu rays/pt=%.1f\n",
              name.c_str(), s.max_depth, (unsigned long long)s.boxes, (unsigned long long)s.buffers,
              (unsigned long long)s.points_fallback, (unsigned long long)s.points_without_normal,
              double(s.rays_total()) / double(std::max<uint64_t>(1, s.points)));
}

// Monte Carlo at a single point (world position, normal), for closed forms
// at places that are not vertices (inside a solid, on a spine).
float mc_at(const Bakes& b, const Vec3d& p, const Vec3f& n, uint32_t rays = 1024, float max_distance = INFINITY) {
  SamplePoints pts = test::single_point(b.scene->frame(), p, n);
  if (n == Vec3f()) pts.normal[0] = Vec3f();
  MonteCarloOptions o;
  o.rays = rays;
  o.seed = 7;
  o.max_distance = max_distance;
  return bake_monte_carlo(*b.scene, b.scene->frame(), pts, o)[0];
}

// Rays from `inside` (world) towards every target (world): how many are not
// occluded. From inside a closed shell every one must be.
size_t leaks(const Bakes& b, const Vec3d& inside, const std::vector<Vec3d>& targets) {
  std::vector<Ray> rays;
  Vec3f o = b.scene->frame().to_local(inside);
  for (const Vec3d& t : targets) rays.push_back({o, 0.0f, b.scene->frame().to_local(t) - o, INFINITY});
  std::vector<uint8_t> hit(rays.size());
  b.scene->occluded(rays.data(), rays.size(), hit.data());
  return size_t(std::count(hit.begin(), hit.end(), uint8_t(0)));
}

// `count` points spread along the segment a-b, ends excluded.
std::vector<Vec3d> along(const Vec3d& a, const Vec3d& b, int count) {
  std::vector<Vec3d> v;
  for (int i = 1; i <= count; ++i) v.push_back(a + (b - a) * (double(i) / (count + 1)));
  return v;
}

size_t count_not_one(const std::vector<float>& v, const std::vector<uint32_t>& subset) {
  size_t c = 0;
  for (uint32_t i : subset) c += v[i] != 1.0f;
  return c;
}

// The scene the scale and translation cases transform: a floor, a back wall
// and a sphere floating above the floor (every accessibility from 0.3 to 1).
Mesh corner_scene() {
  Mesh m = test::graded_grid(test::graded_coordinates(0.125, 1.0, 1.0), test::graded_coordinates(0.125, 1.0, 1.0), 0);
  Mesh wall = test::rotated(test::plane(8), {1, 0, 0}, M_PI / 2);  // z=0 plane -> y=0 plane facing -y
  for (Vec3d& p : wall.positions) p = Vec3d{p.x, 1.0, 0.5 * (p.z + 1.0)};
  test::append(m, wall);
  test::append(m, test::transformed(test::sphere(0.3, 2), 1.0, {0.1, 0.2, 0.45}));
  return m;
}

}  // namespace

// --- Scale and position -------------------------------------------------------

TEST(Stability, ScaleAndTranslationLeaveAccessibilityUnchanged) {
  const Mesh base = corner_scene();
  for (float distance : {INFINITY, 0.5f}) {
    BakeSetup setup;
    setup.max_distance = distance;
    Bakes unit = bake_both(base, setup);
    std::vector<float> ref = reference(unit, {}, distance);
    std::string tag = std::isfinite(distance) ? "scale D=0.5" : "scale D=inf";
    Errors mc_ref = errors(unit.mc, as_double(ref)), cache_ref = errors(unit.cache, as_double(ref));
    report(tag + " x1 vs 4096", "mc", mc_ref);
    report(tag + " x1 vs 4096", "cache", cache_ref);
    EXPECT_LT(mc_ref.mean, 0.02);
    EXPECT_LT(cache_ref.mean, 0.05);
    struct Transform {
      double scale;
      Vec3d offset;
      const char* name;
    };
    for (const Transform& t :
         {Transform{1e-6, {0, 0, 0}, "x1e-6"}, Transform{1e6, {0, 0, 0}, "x1e6"},
          Transform{1, {1e6, -1e6, 1e6}, "+1e6"}, Transform{1e-3, {1e6, 1e6, 1e6}, "x1e-3 +1e6"}}) {
      SCOPED_TRACE(t.name);
      BakeSetup moved = setup;
      moved.max_distance = float(double(distance) * t.scale);
      Bakes b = bake_both(test::transformed(base, t.scale, t.offset), moved);
      Errors mc = errors(b.mc, as_double(unit.mc)), cache = errors(b.cache, as_double(unit.cache));
      report(tag + " " + t.name + " vs x1", "mc", mc);
      report(tag + " " + t.name + " vs x1", "cache", cache);
      report_stats(tag + " " + t.name, b.stats);
      // Same directions (same seeds and point indices), same geometry up to
      // rounding: only rays grazing an edge may flip.
      EXPECT_LT(mc.mean, 1e-3);
      EXPECT_LE(mc.max, 8.0 / kRays);
      EXPECT_LT(cache.mean, 5e-3);
      EXPECT_LT(cache.max, 0.1);
    }
  }
}

// --- Bad triangles ---------------------------------------------------------------

TEST(Stability, SliversOfAspectOneMillion) {
  const double sliver = 1e-6;
  Mesh m = test::sliver_cube(1.0, sliver);
  // The slivers really are 1e6 : 1 (longest edge over height).
  Vec3d a = m.positions[m.face_vertices[0]], b2 = m.positions[m.face_vertices[1]], e = m.positions[m.face_vertices[2]];
  double height = length(cross(b2 - a, e - a)) / length(b2 - a);
  EXPECT_NEAR(length(b2 - a) / height, 1.0 / sliver, 1.0);
  Bakes b = bake_both(m);
  std::vector<uint32_t> all = all_points(m.vertex_count());
  // Convex: every vertex sees the whole hemisphere.
  EXPECT_EQ(count_not_one(b.mc, all), 0u);
  std::vector<double> one(m.vertex_count(), 1.0);
  Errors cache = errors(b.cache, one);
  report("sliver cube vs 1", "cache", cache);
  EXPECT_LT(cache.max, 0.02);
  // Inside is dark, also right next to the slivers, and no ray aimed along a
  // sliver's long edges gets out.
  EXPECT_EQ(mc_at(b, {0, 0, 0}, {0, 0, 1}), 0.0f);
  EXPECT_EQ(mc_at(b, {0.3, -0.999, 0.999}, {0, -1, 1}), 0.0f);
  size_t leaked = 0;
  for (size_t f = 0; f < m.face_count(); f += 4) {
    const uint32_t* t = &m.face_vertices[m.face_offsets[f]];
    for (int k = 0; k < 3; ++k) {
      auto targets = along(m.positions[t[k]], m.positions[t[(k + 1) % 3]], 200);
      leaked += leaks(b, {0.01, 0.02, -0.03}, targets) + leaks(b, {0.9, -0.9, 0.9}, targets);
    }
  }
  EXPECT_EQ(leaked, 0u);
}

TEST(Stability, ZeroAreaAndCollinearTriangles) {
  Mesh m = test::grid_cube(1.0, 4);
  const size_t cube_vertices = m.vertex_count();
  MeshCheck clean = check_mesh(m);
  // Repeated index (a, a, b) and a collinear triangle on a cube edge (a, b, mid).
  uint32_t top_corner = 0;  // (-1, -1, 1), first vertex of the +z face grid
  m.add_face({top_corner, top_corner, 1});
  m.positions.push_back({-0.25, -1, 1});  // on the cube edge y=-1, z=1, between vertices 1 and 2
  uint32_t mid = uint32_t(m.vertex_count() - 1);
  m.add_face({1, 2, mid});
  // Three distinct vertices at one point on the top face (zero area, no normal).
  for (int k = 0; k < 3; ++k) m.positions.push_back({0.1, 0.2, 1});
  m.add_face({uint32_t(cube_vertices + 1), uint32_t(cube_vertices + 2), uint32_t(cube_vertices + 3)});
  // A needle: two real vertices and a copy of one of them (inside the top face).
  m.positions.push_back(m.positions[6]);
  m.add_face({5, 6, uint32_t(m.vertex_count() - 1)});
  MeshCheck c = check_mesh(m);
  EXPECT_EQ(c.degenerate_faces - clean.degenerate_faces, 4u);
  EXPECT_EQ(c.vertices_without_normal, 5u);

  Bakes b = bake_both(m);
  std::vector<uint32_t> cube = all_points(cube_vertices);
  EXPECT_EQ(count_not_one(b.mc, cube), 0u) << "a degenerate face made a cube vertex occluded";
  Errors cache = errors(pick(b.cache, cube), std::vector<double>(cube.size(), 1.0), &cube);
  report("degenerate faces vs 1", "cache", cache);
  EXPECT_LT(cache.max, 0.02);
  // Vertices without a normal are baked over the whole sphere: on a cube
  // edge a quarter of it is inside the cube, on a face a half.
  std::vector<std::pair<size_t, double>> no_normal = {{mid, 0.75},
                                                      {cube_vertices + 1, 0.5},
                                                      {cube_vertices + 2, 0.5},
                                                      {cube_vertices + 3, 0.5},
                                                      {m.vertex_count() - 1, 0.5}};
  for (auto [v, expected] : no_normal) {
    EXPECT_NEAR(b.mc[v], expected, mc_tolerance(expected)) << "vertex " << v;
    EXPECT_EQ(b.cache[v], b.mc[v]) << "the cache bakes points without a normal by the same Monte Carlo";
  }
  EXPECT_EQ(b.stats.points_without_normal, 5u);
  EXPECT_EQ(mc_at(b, {0, 0, 0}, {0, 0, 1}), 0.0f);
}

TEST(Stability, DuplicateAndCoincidentFaces) {
  const Mesh cube = test::grid_cube(1.0, 4);
  const size_t nv = cube.vertex_count();
  struct Variant {
    const char* name;
    Mesh mesh;
    double copy_expected;  // accessibility of the copy's vertices
  };
  std::vector<Variant> variants;
  {
    Mesh m = cube;  // every face twice, same vertices
    for (size_t f = 0; f < cube.face_count(); ++f)
      m.add_face(std::vector<uint32_t>(cube.face_vertices.begin() + cube.face_offsets[f],
                                       cube.face_vertices.begin() + cube.face_offsets[f + 1]));
    variants.push_back({"duplicate faces", m, NAN});
  }
  {
    Mesh m = cube;  // a z-fighting copy with its own vertices
    test::append(m, cube);
    variants.push_back({"coincident copy", m, 1.0});
  }
  {
    Mesh m = cube;  // a copy 1e-7 of the size outside: below the ray offset (7.6e-6)
    test::append(m, test::transformed(cube, 1.0 + 1e-7, {0, 0, 0}));
    variants.push_back({"copy 1e-7 outside", m, 1.0});
  }
  {
    Mesh m = cube;  // a coincident copy facing inwards: its vertices look into the solid
    Mesh flipped = cube;
    for (size_t f = 0; f < flipped.face_count(); ++f)
      std::reverse(flipped.face_vertices.begin() + flipped.face_offsets[f],
                   flipped.face_vertices.begin() + flipped.face_offsets[f + 1]);
    test::append(m, flipped);
    variants.push_back({"inward coincident copy", m, 0.0});
  }
  for (const Variant& v : variants) {
    SCOPED_TRACE(v.name);
    Bakes b = bake_both(v.mesh);
    std::vector<uint32_t> original = all_points(nv);
    EXPECT_EQ(count_not_one(b.mc, original), 0u);
    Errors cache = errors(pick(b.cache, original), std::vector<double>(nv, 1.0), &original);
    report(std::string(v.name) + " vs 1", "cache", cache);
    EXPECT_LT(cache.max, 0.02);
    if (!std::isnan(v.copy_expected)) {
      std::vector<uint32_t> copy;
      for (size_t i = nv; i < v.mesh.vertex_count(); ++i) copy.push_back(uint32_t(i));
      for (uint32_t i : copy) EXPECT_EQ(b.mc[i], float(v.copy_expected)) << "copy vertex " << i;
      Errors cc = errors(pick(b.cache, copy), std::vector<double>(copy.size(), v.copy_expected), &copy);
      report(std::string(v.name) + " copy", "cache", cc);
      EXPECT_LT(cc.max, 0.02);
    }
    EXPECT_EQ(mc_at(b, {0.2, 0.1, 0}, {1, 0, 0}), 0.0f);
  }
  // Double-sided faces (the same vertices in both windings): the normals
  // cancel, so every vertex is baked over the whole sphere.
  Mesh two_sided = cube;
  for (size_t f = 0; f < cube.face_count(); ++f) {
    std::vector<uint32_t> face(cube.face_vertices.begin() + cube.face_offsets[f],
                               cube.face_vertices.begin() + cube.face_offsets[f + 1]);
    std::reverse(face.begin(), face.end());
    two_sided.add_face(face);
  }
  Bakes b = bake_both(two_sided);
  EXPECT_EQ(b.stats.points_without_normal, nv);
  for (size_t v = 0; v < nv; ++v) {
    const Vec3d& p = two_sided.positions[v];
    int on_boundary = (std::fabs(p.x) == 1) + (std::fabs(p.y) == 1) + (std::fabs(p.z) == 1);
    double expected = on_boundary == 1 ? 0.5 : on_boundary == 2 ? 0.75 : 0.875;  // face, edge, corner
    EXPECT_NEAR(b.mc[v], expected, mc_tolerance(expected)) << v;
    EXPECT_EQ(b.cache[v], b.mc[v]);
  }
}

TEST(Stability, TJunctionsDoNotLeak) {
  const Vec3d axis = normalize_or_zero(Vec3d{1, 2, 3});
  Mesh m = test::rotated(test::t_junction_cube(1.0), axis,
                         0.7);  // irrational coordinates: T vertices a rounding off the edges
  Bakes b = bake_both(m);
  // Convex: open everywhere, except that a T vertex on a cube edge may lose
  // a grazing ray or two to the neighbouring face it pokes through by an ulp.
  float lowest = *std::min_element(b.mc.begin(), b.mc.end());
  std::printf("[stability] t-junction cube: %zu of %zu vertices below 1, lowest %.4f\n",
              count_not_one(b.mc, all_points(m.vertex_count())), m.vertex_count(), lowest);
  EXPECT_GE(lowest, 1.0f - 4.0f / kRays);
  Errors cache = errors(b.cache, std::vector<double>(m.vertex_count(), 1.0));
  report("t-junction cube vs 1", "cache", cache);
  EXPECT_LT(cache.max, 0.02);
  // From inside: random directions, and rays aimed at points of every edge,
  // split into conforming edges (another face has the same edge, end to end)
  // and T-junction edges (no face has it: the neighbour's edge is longer).
  auto key = [&](uint32_t va, uint32_t vb) {
    const Vec3d &a = m.positions[va], &b = m.positions[vb];
    return std::array<double, 6>{a.x, a.y, a.z, b.x, b.y, b.z};
  };
  std::vector<std::array<double, 6>> edges;
  for (size_t f = 0; f < m.face_count(); ++f)
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
      uint32_t next = c + 1 < m.face_offsets[f + 1] ? c + 1 : m.face_offsets[f];
      edges.push_back(key(m.face_vertices[c], m.face_vertices[next]));
    }
  std::sort(edges.begin(), edges.end());
  auto conforming = [&](uint32_t va, uint32_t vb) {
    return std::binary_search(edges.begin(), edges.end(), key(vb, va));
  };
  size_t random_leaks = 0, random_rays = 0, face_leaks = 0, face_rays = 0, edge_leaks = 0, edge_rays = 0;
  for (const Vec3d& inside : {Vec3d{0, 0, 0}, Vec3d{0.5, -0.7, 0.3}, Vec3d{-0.95, 0.9, -0.9}}) {
    Mesh probe;  // the inside point, rotated with the cube
    probe.positions = {inside};
    Vec3d p = test::rotated(probe, axis, 0.7).positions[0];
    std::vector<Vec3d> targets;
    const int kRandom = 100000;
    for (int i = 0; i < kRandom; ++i) {  // uniform on the sphere (Fibonacci spiral)
      double z = 1 - 2 * (i + 0.5) / kRandom, r = std::sqrt(1 - z * z), phi = i * 2.399963229728653;
      targets.push_back(p + Vec3d{r * std::cos(phi), r * std::sin(phi), z});
    }
    random_leaks += leaks(b, p, targets);
    random_rays += targets.size();
    for (size_t f = 0; f < m.face_count(); ++f)
      for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c) {
        uint32_t next = c + 1 < m.face_offsets[f + 1] ? c + 1 : m.face_offsets[f];
        uint32_t va = m.face_vertices[c], vb = m.face_vertices[next];
        bool t_junction = !conforming(va, vb);
        auto aimed = along(m.positions[va], m.positions[vb], 64);
        (t_junction ? edge_leaks : face_leaks) += leaks(b, p, aimed);
        (t_junction ? edge_rays : face_rays) += aimed.size();
      }
  }
  std::printf(
      "[stability] t-junction cube leaks: random %zu/%zu, aimed at conforming edges %zu/%zu, at T-junction edges "
      "%zu/%zu\n",
      random_leaks, random_rays, face_leaks, face_rays, edge_leaks, edge_rays);
  EXPECT_EQ(random_leaks, 0u);
  EXPECT_EQ(face_leaks, 0u);
  // Rays aimed exactly at a crack about one float ulp wide get through now
  // and then (2.7% when written); no random direction does.
  EXPECT_LT(double(edge_leaks), 0.05 * double(edge_rays));
}

TEST(Stability, NonManifoldEdges) {
  Mesh m = test::book(3, 1.0, 8);
  EXPECT_GT(check_mesh(m).non_manifold_edges, 0u);
  Bakes b = bake_both(m);
  std::vector<uint32_t> all = all_points(m.vertex_count());
  std::vector<float> ref = reference(b, all);
  Errors mc = errors(b.mc, as_double(ref)), cache = errors(b.cache, as_double(ref));
  report("book of 3 pages vs 4096", "mc", mc);
  report("book of 3 pages vs 4096", "cache", cache);
  report_stats("book of 3 pages", b.stats);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.02);
  EXPECT_LT(cache.mean, 0.04);
  EXPECT_LT(cache.max, 0.3);
  // Closed forms: a page point near the spine sees a 120-degree wedge,
  // sin^2(60) = 0.75; a spine point with its normal between two pages sees sin(60).
  std::vector<double> expected(m.vertex_count(), NAN);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    double r = std::hypot(p.y, p.z);
    if (r > 0 && r <= 1.0 / 32 && std::fabs(p.x) <= 0.5) expected[v] = 0.75;
  }
  Errors mc_cf = errors(b.mc, expected), cache_cf = errors(b.cache, expected);
  report("book pages near spine vs 0.75", "mc", mc_cf);
  report("book pages near spine vs 0.75", "cache", cache_cf);
  EXPECT_GT(mc_cf.n, 0u);
  EXPECT_LT(mc_cf.max, mc_tolerance(0.75) + 0.01);
  EXPECT_LT(cache_cf.max, 0.1);
  float spine = mc_at(b, {0.1, 0, 0}, {0, float(std::cos(M_PI / 3)), float(std::sin(M_PI / 3))}, 4096);
  EXPECT_NEAR(spine, std::sin(M_PI / 3), mc_tolerance(0.866, 4096) + 0.01);
}

TEST(Stability, FlippedFaces) {
  Mesh m = test::grid_cube(1.0, 4);
  // The whole +x face flipped, and a checkerboard of flipped quads on +z.
  std::vector<uint8_t> flip(m.face_count(), 0);
  for (size_t f = 0; f < m.face_count(); ++f) {
    Vec3d centre;
    for (uint32_t c = m.face_offsets[f]; c < m.face_offsets[f + 1]; ++c)
      centre += m.positions[m.face_vertices[c]] / 4.0;
    if (centre.x > 0.999) flip[f] = 1;
    if (centre.z > 0.999 && (int(std::floor(centre.x * 2 + 2)) + int(std::floor(centre.y * 2 + 2))) % 2 == 0)
      flip[f] = 1;
  }
  for (size_t f = 0; f < m.face_count(); ++f)
    if (flip[f])
      std::reverse(m.face_vertices.begin() + m.face_offsets[f], m.face_vertices.begin() + m.face_offsets[f + 1]);
  Bakes b = bake_both(m);
  std::vector<uint32_t> all = all_points(m.vertex_count());
  std::vector<float> ref = reference(b, all);
  Errors mc = errors(b.mc, as_double(ref)), cache = errors(b.cache, as_double(ref));
  report("flipped faces vs 4096", "mc", mc);
  report("flipped faces vs 4096", "cache", cache);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.02);
  EXPECT_LT(cache.mean, 0.03);
  EXPECT_LT(cache.max, 0.1);
  // Closed forms: interior vertices of the flipped +x face look into the cube
  // (0); interior checkerboard vertices have cancelling normals (whole sphere, 0.5).
  std::vector<Vec3f> normals = vertex_normals(m);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    bool interior_x = p.x == 1 && std::fabs(p.y) < 1 && std::fabs(p.z) < 1;
    bool interior_z = p.z == 1 && std::fabs(p.x) < 1 && std::fabs(p.y) < 1;
    if (interior_x) EXPECT_EQ(b.mc[v], 0.0f) << v;
    if (interior_z) {
      EXPECT_EQ(normals[v], Vec3f()) << v;
      EXPECT_NEAR(b.mc[v], 0.5, mc_tolerance(0.5)) << v;
    }
  }
  EXPECT_EQ(mc_at(b, {0.2, 0.1, 0}, {1, 0, 0}), 0.0f);
}

TEST(Stability, IsolatedVertices) {
  Mesh m = test::sphere(1.0, 3);
  const size_t nv = m.vertex_count();
  // Unreferenced vertices: at the centre, just outside, and one far away
  // (a stray point in a scan), which must not cost the rest their precision.
  m.positions.push_back({0, 0, 0});
  m.positions.push_back({0, 0, 1.5});
  m.positions.push_back({1e6, 2e6, -1e6});
  EXPECT_EQ(check_mesh(m).unreferenced_vertices, 3u);
  Bakes b = bake_both(m);
  std::vector<uint32_t> sphere = all_points(nv);
  EXPECT_EQ(count_not_one(b.mc, sphere), 0u);
  Errors cache = errors(pick(b.cache, sphere), std::vector<double>(nv, 1.0), &sphere);
  report("sphere + isolated vertices vs 1", "cache", cache);
  EXPECT_LT(cache.max, 0.02);
  // Baked over the whole sphere: inside 0; at 1.5 radii the sphere hides
  // (1 - cos b) / 2 of the directions, sin b = 1 / 1.5; far away nothing.
  EXPECT_EQ(b.mc[nv], 0.0f);
  double outside = 1 - (1 - std::sqrt(1 - 1 / 2.25)) / 2;
  EXPECT_NEAR(b.mc[nv + 1], outside, mc_tolerance(outside));
  EXPECT_EQ(b.mc[nv + 2], 1.0f);
  for (size_t v = nv; v < nv + 3; ++v) EXPECT_EQ(b.cache[v], b.mc[v]);
  // The stray point costs the sphere nothing: its inside stays dark and the
  // ray offset stays that of a unit scene.
  EXPECT_EQ(mc_at(b, {0.3, 0.2, -0.4}, {1, 1, 0}), 0.0f);
  EXPECT_LT(b.scene->frame().radius, 2.0f);
  Mesh inward = test::sphere(1.0, 3, true);
  inward.positions.push_back({1e6, 2e6, -1e6});
  Bakes in = bake_both(inward);
  std::vector<uint32_t> inner = all_points(nv);
  EXPECT_EQ(count_not_one(in.mc, inner), nv) << "inward sphere vertices must all read 0";
  for (size_t v = 0; v < nv; ++v) EXPECT_EQ(in.mc[v], 0.0f) << v;
  Errors in_cache = errors(pick(in.cache, inner), std::vector<double>(nv, 0.0), &inner);
  report("inward sphere + far vertex vs 0", "cache", in_cache);
  EXPECT_LT(in_cache.max, 0.02);

  // The same stray vertex with a file normal enters the cache's octree, whose
  // root then spans 2e6 sphere radii: the depth must stay bounded.
  Mesh with_normals = m;
  with_normals.file_normals.resize(m.vertex_count());
  for (size_t v = 0; v < m.vertex_count(); ++v) with_normals.file_normals[v] = Vec3f(normalize_or_zero(m.positions[v]));
  with_normals.file_normals[nv] = {0, 0, 1};
  Bakes far = bake_both(with_normals);
  report_stats("isolated vertex with a normal", far.stats);
  EXPECT_EQ(count_not_one(far.mc, sphere), 0u);
  Errors far_cache = errors(pick(far.cache, sphere), std::vector<double>(nv, 1.0), &sphere);
  report("sphere + far vertex with normal vs 1", "cache", far_cache);
  EXPECT_LT(far_cache.max, 0.05);
}

TEST(Stability, ZeroAndInconsistentNormals) {
  Mesh m = test::sphere(1.0, 3);
  const size_t nv = m.vertex_count();
  m.file_normals.resize(nv);
  std::vector<double> expected(nv, 1.0);
  size_t replaced = 0;
  for (size_t v = 0; v < nv; ++v) {
    Vec3f radial = Vec3f(normalize_or_zero(m.positions[v]));
    Vec3f& n = m.file_normals[v];
    switch (v % 6) {
      case 0:
        n = radial;
        break;
      case 1:
        n = Vec3f();
        ++replaced;
        break;  // zero: replaced by the computed normal
      case 2:
        n = Vec3f(NAN, 0, 0);
        ++replaced;
        break;  // NaN: replaced too
      case 3:
        n = radial * -1.0f;
        expected[v] = 0.0;
        break;  // inconsistent: looks into the solid
      case 4:
        n = radial * 1e-3f;
        break;   // not unit length: normalised
      case 5: {  // tangent: half the hemisphere is inside
        Vec3f t, bt;
        orthonormal_basis(radial, t, bt);
        n = t;
        expected[v] = 0.5;
        break;
      }
    }
  }
  MeshCheck c = check_mesh(m);
  EXPECT_EQ(c.file_normals_replaced, replaced);
  EXPECT_EQ(c.vertices_without_normal, 0u);
  Bakes b = bake_both(m);
  Errors mc = errors(b.mc, expected), cache = errors(b.cache, expected);
  report("sphere with bad normals vs closed", "mc", mc);
  report("sphere with bad normals vs closed", "cache", cache);
  // The tangent case is exact only for a true sphere: the polyhedron adds ~0.02.
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.03);
  EXPECT_LT(cache.mean, 0.02);
  EXPECT_LT(cache.max, 0.15);
  for (size_t v = 0; v < nv; ++v)
    if (v % 6 == 3) EXPECT_EQ(b.mc[v], 0.0f) << v;
}

// --- Thin gaps, cracks, contacts and creases --------------------------------------

TEST(Stability, ThinGapBetweenParallelPlates) {
  const double half = 1.0, gap = 1e-4 * 2 * half;  // 1e-4 of the plates' size
  Mesh m;
  std::vector<double> xs;
  for (int i = 0; i <= 16; ++i) xs.push_back(-half + 2 * half * i / 16);
  m = test::graded_grid(xs, xs, 0, true);
  test::append(m, test::graded_grid(xs, xs, gap, false));
  for (float distance : {INFINITY, float(4 * gap)}) {
    SCOPED_TRACE(distance);
    BakeSetup setup;
    setup.max_distance = distance;
    Bakes b = bake_both(m, setup);
    report_stats(std::isfinite(distance) ? "plates gap 1e-4 D=4h" : "plates gap 1e-4 D=inf", b.stats);
    // Inside (away from the rims) it is dark, unbounded; with D = 4h it is
    // (h/D)^2 = 1/16 (the parallel-plane closed form).
    double inside = std::isfinite(distance) ? 1.0 / 16 : 0.0;
    std::vector<double> expected(m.vertex_count(), NAN);
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      double rim = std::fmax(std::fabs(p.x), std::fabs(p.y));
      if (rim < half - 1e-9)
        expected[v] = inside;
      else if (!std::isfinite(distance))
        expected[v] = std::fabs(std::fabs(p.x) - std::fabs(p.y)) < 1e-9 ? 0.75 : 0.5;  // rim edge, corner
    }
    Errors mc = errors(b.mc, expected), cache = errors(b.cache, expected);
    std::string tag = std::isfinite(distance) ? "plates D=4h vs closed" : "plates D=inf vs closed";
    report(tag, "mc", mc);
    report(tag, "cache", cache);
    EXPECT_LT(mc.max, mc_tolerance(0.5));
    EXPECT_LT(cache.max, 0.1);
    EXPECT_LT(cache.mean, 0.02);
    size_t dark_inside = 0, inside_points = 0;
    for (size_t v = 0; v < m.vertex_count(); ++v)
      if (expected[v] == 0.0) {
        ++inside_points;
        dark_inside += b.mc[v] == 0.0f;
      }
    if (!std::isfinite(distance)) EXPECT_EQ(dark_inside, inside_points) << "light leaked between the plates";
  }
}

TEST(Stability, NarrowCrack) {
  const double w = 1e-3, d = 1.0, half_length = 4.0;
  Mesh m = test::slot(w, d, half_length, 2.0, 16);
  Bakes b = bake_both(m);
  // Closed forms for an infinitely long slot (2D projected angles, as the
  // V-groove): floor point at y: (sin a1 + sin a2) / 2 with tan a1,2 =
  // (w/2 +- y) / d; wall point at height z: (1 - (d-z) / hypot(d-z, w)) / 2.
  std::vector<double> expected(m.vertex_count(), NAN);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    const Vec3f& n = b.points.normal[v];
    if (std::fabs(p.x) > 1.0) continue;  // near the slot's open ends
    if (p.z == 0 && n.z > 0.9f) {
      double a1 = std::atan((w / 2 + p.y) / d), a2 = std::atan((w / 2 - p.y) / d);
      expected[v] = (std::sin(a1) + std::sin(a2)) / 2;
    } else if (std::fabs(n.y) > 0.9f && std::fabs(std::fabs(p.y) - w / 2) < 1e-12 && p.z > 0 && p.z < d) {
      expected[v] = (1 - (d - p.z) / std::hypot(d - p.z, w)) / 2;
    } else if (p.z == d && n.z > 0.9f && std::fabs(p.y) > w / 2 + 1e-12) {
      expected[v] = 1.0;
    }
  }
  Errors mc = errors(b.mc, expected), cache = errors(b.cache, expected);
  report("slot w/d=1e-3 vs closed", "mc", mc);
  report("slot w/d=1e-3 vs closed", "cache", cache);
  report_stats("slot w/d=1e-3", b.stats);
  EXPECT_GT(mc.n, 100u);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.01);
  EXPECT_LT(cache.mean, 0.02);
  EXPECT_LT(cache.max, 0.2);
  // The bottom of the crack: A = 5e-4.
  float bottom = mc_at(b, {0.05, 0, 0}, {0, 0, 1}, 4096);
  EXPECT_LT(bottom, 0.003);
}

TEST(Stability, SphereRestingOnPlane) {
  // An icosphere has vertices at its poles: the south pole touches the plane,
  // which has a vertex there too.
  Mesh m =
      test::graded_grid(test::graded_coordinates(0.05, 1.5, 1000.0), test::graded_coordinates(0.05, 1.5, 1000.0), 0);
  const size_t plane_vertices = m.vertex_count();
  Mesh ball = test::transformed(test::sphere(1.0, 3), 1.0, {0, 0, 1});
  test::append(m, ball);
  Bakes b = bake_both(m);
  // Plane point at distance r from the contact: 1 - (R^2 / (r^2 + R^2))^1.5
  // (the form factor of a whole sphere above the horizon). Sphere point with
  // normal n over an infinite plane: (1 + n_z) / 2.
  std::vector<double> expected(m.vertex_count(), NAN);
  size_t contact_plane = SIZE_MAX, contact_ball = SIZE_MAX;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    if (v < plane_vertices) {
      double r2 = p.x * p.x + p.y * p.y;
      if (r2 > 100) continue;  // far out the grid is too coarse to matter
      expected[v] = 1 - std::pow(1 / (r2 + 1), 1.5);
      if (r2 == 0) contact_plane = v;
    } else {
      expected[v] = (1 + b.points.normal[v].z) / 2;
      if (std::fabs(p.z) < 1e-12) contact_ball = v;
    }
  }
  ASSERT_NE(contact_plane, SIZE_MAX);
  ASSERT_NE(contact_ball, SIZE_MAX);
  std::printf("[stability] contact vertices: plane mc=%.4f cache=%.4f, sphere pole mc=%.4f cache=%.4f (exact 0)\n",
              b.mc[contact_plane], b.cache[contact_plane], b.mc[contact_ball], b.cache[contact_ball]);
  expected[contact_ball] = NAN;  // see docs/stability.md: the one vertex whose offset crosses the plane
  Errors mc = errors(b.mc, expected), cache = errors(b.cache, expected);
  report("sphere on plane vs closed", "mc", mc);
  report("sphere on plane vs closed", "cache", cache);
  report_stats("sphere on plane", b.stats);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.02);  // + faceting of the sphere
  EXPECT_LT(cache.mean, 0.03);
  EXPECT_LT(cache.max, 0.25);
  EXPECT_EQ(b.mc[contact_plane], 0.0f);
}

TEST(Stability, KnifeEdgeAndFoldBack) {
  {  // A closed knife with a 1-degree edge: convex, open everywhere.
    Mesh m = test::knife(M_PI / 180, 1.0, 1.0);
    Bakes b = bake_both(m);
    std::vector<uint32_t> all = all_points(m.vertex_count());
    EXPECT_EQ(count_not_one(b.mc, all), 0u);
    Errors cache = errors(b.cache, std::vector<double>(m.vertex_count(), 1.0));
    report("knife 1 deg vs 1", "cache", cache);
    EXPECT_LT(cache.max, 0.02);
    EXPECT_EQ(mc_at(b, {0, 0, 0.5}, {0, 1, 0}), 0.0f);  // inside the blade
  }
  std::vector<double> rows = {0, 1e-3, 2e-3, 3e-3, 5e-3, 1e-2, 2e-2, 5e-2, 0.1, 0.5, 1, 4};
  for (double degrees : {0.5, 0.0}) {
    double a = degrees * M_PI / 180;
    // Inside a fold of opening a: crease sin(a/2), wall near it sin^2(a/2).
    Mesh inside = test::fold(a, rows, 4.0, 8, true);
    Bakes b = bake_both(inside);
    // Where the other wall is closer than a few ray offsets, the offset
    // carries the Monte Carlo origin through it (below 1 offset), and the
    // cache's near-field test, whose tolerance is 4 offsets, ignores it:
    // below the resolution of the offset rule (docs/stability.md). Those
    // vertices are counted, not checked: Monte Carlo from 2 offsets on, the
    // cache from 6.
    std::vector<double> expected_mc(inside.vertex_count(), NAN), expected_cache = expected_mc;
    const SceneFrame& frame = b.scene->frame();
    size_t below_mc = 0, below_mc_open = 0, below_cache = 0, below_cache_open = 0;
    for (size_t v = 0; v < inside.vertex_count(); ++v) {
      const Vec3d& p = inside.positions[v];
      double r = std::hypot(p.y, p.z);
      if (std::fabs(p.x) > 1.0 || r > 0.05) continue;  // near the crease of walls 4 long
      double expected = degrees == 0 ? 1.0             // an exact fold-back: coincident sheets, each open to its side
                        : r == 0     ? std::sin(a / 2)
                                     : std::pow(std::sin(a / 2), 2);
      double gap_in_offsets = r * std::sin(a) / ray_offset_distance(frame.to_local(p), frame.radius);
      if (degrees > 0 && r > 0 && gap_in_offsets < 2) {
        ++below_mc;
        below_mc_open += b.mc[v] > 0.5f;
      } else {
        expected_mc[v] = expected;
      }
      if (degrees > 0 && r > 0 && gap_in_offsets < 6) {
        ++below_cache;
        below_cache_open += b.cache[v] > 0.5f;
      } else {
        expected_cache[v] = expected;
      }
    }
    Errors mc = errors(b.mc, expected_mc), cache = errors(b.cache, expected_cache);
    std::string tag = "fold " + std::to_string(degrees).substr(0, 3) + " deg inside vs closed";
    report(tag, "mc", mc);
    report(tag, "cache", cache);
    report_stats(tag, b.stats);
    if (degrees > 0)
      std::printf(
          "[stability] %s: wall vertices within 2 offsets of the other wall: %zu (mc reads %zu open); "
          "within 6: %zu (cache reads %zu open)\n",
          tag.c_str(), below_mc, below_mc_open, below_cache, below_cache_open);
    EXPECT_GT(mc.n, 10u);
    EXPECT_GT(cache.n, 5u);
    EXPECT_LT(mc.max, 0.02);
    EXPECT_LT(cache.max, 0.05);
    // The outside of the same fold is open everywhere.
    Mesh outside = test::fold(a, rows, 4.0, 8, false);
    Bakes o = bake_both(outside);
    std::vector<uint32_t> all = all_points(outside.vertex_count());
    EXPECT_EQ(count_not_one(o.mc, all), 0u);
    Errors oc = errors(o.cache, std::vector<double>(outside.vertex_count(), 1.0));
    report("fold " + std::to_string(degrees).substr(0, 3) + " deg outside vs 1", "cache", oc);
    EXPECT_LT(oc.max, 0.02);
  }
}

// --- Maximum distance ------------------------------------------------------------

TEST(Stability, MaxDistanceFarBelowAnEdgeAndFarAboveTheScene) {
  const double a = M_PI / 2;
  std::vector<double> rows = {0, 1e-5, 1e-4, 1e-3, 1e-2, 0.1, 1};
  Mesh m = test::fold(a, rows, 1.0, 4, true);  // a 90-degree groove, edges up to 1 long
  for (double distance : {1e-3, 1e-4}) {
    SCOPED_TRACE(distance);
    BakeSetup setup;
    setup.max_distance = float(distance);
    Bakes b = bake_both(m, setup);
    // The groove looks the same at every scale: the crease sees sin(45) at
    // any D; a wall point farther than D from the other wall sees nothing.
    std::vector<double> expected(m.vertex_count(), NAN);
    for (size_t v = 0; v < m.vertex_count(); ++v) {
      const Vec3d& p = m.positions[v];
      double r = std::hypot(p.y, p.z);
      if (std::fabs(p.x) >= 1.0) continue;
      if (r == 0) expected[v] = std::sin(a / 2);
      if (r * std::sin(a) > distance * 1.01) expected[v] = 1.0;
    }
    Errors mc = errors(b.mc, expected), cache = errors(b.cache, expected);
    std::string tag = "groove D=" + std::string(distance == 1e-3 ? "1e-3" : "1e-4") + " vs closed";
    report(tag, "mc", mc);
    report(tag, "cache", cache);
    report_stats(tag, b.stats);
    EXPECT_LT(mc.max, mc_tolerance(0.707) + 0.01);
    EXPECT_LT(cache.max, 0.15);
  }
  // D a million times the scene: the same as unbounded.
  Bakes unbounded = bake_both(m);
  BakeSetup huge;
  huge.max_distance = 1e6f * unbounded.scene->frame().radius * 2;
  Bakes b = bake_both(m, huge);
  EXPECT_TRUE(bitwise_equal(b.mc, unbounded.mc));
  Errors cache = errors(b.cache, as_double(unbounded.cache));
  report("groove D=1e6 diag vs unbounded", "cache", cache);
  EXPECT_LT(cache.max, 1e-5);
  std::vector<double> expected(m.vertex_count(), NAN);
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    double r = std::hypot(p.y, p.z);
    if (std::fabs(p.x) < 1.0 && r <= 0.01) expected[v] = r == 0 ? std::sin(a / 2) : 0.5;
  }
  Errors mc = errors(unbounded.mc, expected), cc = errors(unbounded.cache, expected);
  report("groove D=inf vs closed", "mc", mc);
  report("groove D=inf vs closed", "cache", cc);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.01);
  EXPECT_LT(cc.max, 0.1);
}

// --- Density and parts --------------------------------------------------------------

TEST(Stability, DensePatchBesideCoarseTriangle) {
  // A floor of one big triangle and, beside it, a dense patch of n x n x 2
  // triangles (n = 224: 1e5 faces; AOBOX_STABILITY_DENSE_N=708 gives the 1e6
  // faces of the issue, run by hand), in front of a long wall of height H.
  int n = 224;
  if (const char* env = std::getenv("AOBOX_STABILITY_DENSE_N")) n = std::max(4, std::atoi(env));
  const double wall_x = 1.25, H = 0.5;
  Mesh m;
  m.positions = {{0, -1000, 0}, {0, 1000, 0}, {-1000, 0, 0}};
  m.add_face({0, 1, 2});  // the coarse triangle (its edge x = 0 borders the patch: T-junctions)
  uint32_t base = uint32_t(m.vertex_count());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) m.positions.push_back({double(i) / n, -0.5 + double(j) / n, 0});
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      uint32_t a = base + uint32_t(j * (n + 1) + i), b2 = a + 1, c = a + uint32_t(n + 1) + 1, d = a + uint32_t(n + 1);
      m.add_face({a, b2, c});
      m.add_face({a, c, d});
    }
  test::add_quad(m, {wall_x, -1000, 0}, {wall_x, 1000, 0}, {wall_x, 1000, H}, {wall_x, -1000, H});
  std::printf("[stability] dense patch: %zu faces, %zu vertices\n", m.face_count(), m.vertex_count());
  // Monte Carlo on every 7th vertex (and the coarse ones); the cache on all.
  std::vector<uint32_t> subset = {0, 1, 2};
  for (uint32_t v = base; v < base + uint32_t((n + 1) * (n + 1)); v += 7) subset.push_back(v);
  BakeSetup setup;
  setup.mc_subset = &subset;
  setup.repeat_at_two_threads = n <= 224;
  Bakes b = bake_both(m, setup);
  report_stats("dense patch", b.stats);
  // A floor point at distance s from an infinitely long wall of height H:
  // (1 + s / hypot(s, H)) / 2.
  auto closed = [&](size_t v) {
    double s = wall_x - m.positions[v].x;
    return (1 + s / std::hypot(s, H)) / 2;
  };
  std::vector<double> expected_all(m.vertex_count(), NAN), on_border(m.vertex_count(), NAN),
      interior(m.vertex_count(), NAN);
  for (size_t v = base; v < base + size_t((n + 1) * (n + 1)); ++v) {
    expected_all[v] = closed(v);
    const Vec3d& p = m.positions[v];
    bool border = p.x == 0 || std::fabs(std::fabs(p.y) - 0.5) < 1e-12;
    (border ? on_border : interior)[v] = closed(v);
  }
  std::vector<double> expected_subset;
  for (uint32_t v : subset) expected_subset.push_back(expected_all[v]);
  Errors mc = errors(b.mc, expected_subset, &subset);
  Errors cache = errors(b.cache, expected_all), border = errors(b.cache, on_border), inner = errors(b.cache, interior);
  report("dense patch vs closed", "mc", mc);
  report("dense patch vs closed", "cache", cache);
  report("dense patch border vs closed", "cache", border);
  report("dense patch interior vs closed", "cache", inner);
  EXPECT_LT(mc.max, mc_tolerance(0.5));
  EXPECT_LT(cache.mean, 0.02);
  EXPECT_LT(cache.max, 0.1);
  // No seam where the patch meets the coarse triangle: the border is no worse.
  EXPECT_LT(border.mean, inner.mean + 0.01);
  // The coarse triangle's far corner is 1000 away from the wall: open.
  EXPECT_GT(b.cache[2], 0.99f);
  EXPECT_GT(b.mc[2], 0.99f);
}

TEST(Stability, ThousandsOfSmallPartsAndOneBigPart) {
  // 2025 small cubes (0.02) floating 0.1 above one big floor.
  Mesh m = test::graded_grid(test::graded_coordinates(0.5, 1.0, 15.0), test::graded_coordinates(0.5, 1.0, 15.0), 0);
  const size_t floor_vertices = m.vertex_count();
  const Mesh cube = test::box({-0.01, -0.01, 0.1}, {0.01, 0.01, 0.12});
  for (int j = -22; j <= 22; ++j)
    for (int i = -22; i <= 22; ++i) test::append(m, test::transformed(cube, 1.0, {0.5 * i + 0.25, 0.5 * j + 0.25, 0}));
  EXPECT_EQ(check_mesh(m).components, 2026u);
  Bakes b = bake_both(m);
  report_stats("many parts", b.stats);
  std::vector<uint32_t> subset;
  for (uint32_t v = 0; v < m.vertex_count(); v += 5) subset.push_back(v);
  std::vector<float> ref = reference(b, subset);
  Errors mc = errors(pick(b.mc, subset), as_double(ref), &subset);
  Errors cache = errors(pick(b.cache, subset), as_double(ref), &subset);
  report("many parts vs 4096", "mc", mc);
  report("many parts vs 4096", "cache", cache);
  EXPECT_LT(mc.max, mc_tolerance(0.5) + 0.01);
  EXPECT_LT(cache.mean, 0.03);
  EXPECT_LT(cache.max, 0.3);
  // Closed form for the cube corners over an infinite floor, (1 + n_z) / 2,
  // less what the neighbouring cubes hide (a few per cent).
  std::vector<double> expected(m.vertex_count(), NAN);
  for (size_t v = floor_vertices; v < m.vertex_count(); ++v) expected[v] = (1 + b.points.normal[v].z) / 2;
  Errors mc_cf = errors(b.mc, expected), cache_cf = errors(b.cache, expected);
  report("many parts cubes vs (1+nz)/2", "mc", mc_cf);
  report("many parts cubes vs (1+nz)/2", "cache", cache_cf);
  EXPECT_LT(mc_cf.mean, 0.03);
  EXPECT_LT(cache_cf.mean, 0.05);
}

TEST(Stability, OctreeDepthStaysBoundedOnMicroscopicFeatures) {
  // A plane with a cluster of triangles 1e-9 of its size at one vertex: the
  // cluster's point spacing asks for boxes 2^28 times smaller than the root.
  Mesh m = test::plane(8);
  uint32_t centre = 40;  // the grid vertex at (0, 0)
  ASSERT_EQ(m.positions[centre], (Vec3d{0, 0, 0}));
  uint32_t first = uint32_t(m.vertex_count());
  for (int k = 0; k < 6; ++k) {
    double t = 2 * M_PI * k / 6;
    m.positions.push_back({1e-9 * std::cos(t), 1e-9 * std::sin(t), 0});
  }
  for (uint32_t k = 0; k < 6; ++k) m.add_face({centre, first + k, first + (k + 1) % 6});
  // The octree is under test: the decision would bake this plane of 87
  // points by Monte Carlo before the octree is finished.
  BakeSetup setup;
  setup.boxes = true;
  Bakes b = bake_both(m, setup);
  report_stats("micro cluster", b.stats);
  EXPECT_EQ(b.stats.max_depth, kMaxOctreeDepth) << "the cluster should have reached the depth bound";
  std::vector<uint32_t> all = all_points(m.vertex_count());
  EXPECT_EQ(count_not_one(b.mc, all), 0u);
  Errors cache = errors(b.cache, std::vector<double>(m.vertex_count(), 1.0));
  report("micro cluster vs 1", "cache", cache);
  EXPECT_LT(cache.max, 0.02);
}
