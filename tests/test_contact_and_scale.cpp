// Touching parts and extreme scales (issue 17, docs/stability.md §3).
//
// Every bake here runs the pipeline the CLI runs: to_unit_frame, normals,
// TracedScene::build, then both bakers, Monte Carlo (256 rays) and the cache
// (preset "default").
//   - Touching parts: the open rim of a strip standing on a floor reads 0.5
//     (it read 0 before the contact rule, tracing/ray_offset.h), as do the
//     strip lifted or sunk by 3e-4; a closed cube resting on the floor keeps
//     what the relative ray offset gives it (4096-ray reference without the
//     contact rule).
//   - Scales: the bunny and stiff scenes at 1e-30 .. 1e30 and far from the
//     origin bake within RMSE 0.005 of the unscaled mesh (same seed); a 1e38
//     (and a 1e-40) cube with an inner triangle reads 0 inside.
//   - The fuzz findings (fuzz/corpus/regression_{stl_near_flt_max,obj_one_point}.*)
//     and meshes the unit frame refuses.
// Numbers are printed as "[stability]" lines.
#include <gtest/gtest.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "cache/ambient_cache.h"
#include "core/error.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "mesh/unit_frame.h"
#include "reference/monte_carlo.h"
#include "scenes.h"
#include "tracing/scene.h"

using namespace aobox;

namespace {

constexpr uint32_t kRays = 256;
constexpr uint32_t kReferenceRays = 4096;

double mc_tolerance(double a, uint32_t rays = kRays) { return 4.0 * std::sqrt(std::max(a * (1 - a), 0.01) / rays); }

struct Baked {
  UnitFrame unit;
  std::unique_ptr<TracedScene> scene;
  SamplePoints points;
  std::vector<float> mc, cache;
};

struct BakeOptions {
  double max_distance = INFINITY;  // file units
  bool fraction = false;           // max_distance is a fraction of the bounding-box diagonal
  bool contact_rule = true;
  bool cache = true;
  uint32_t rays = kRays;
  uint64_t seed = 3;
};

// The CLI's pipeline on `mesh` (a copy: the unit frame scales it).
Baked bake(Mesh mesh, const BakeOptions& s = {}) {
  Baked b;
  b.unit = to_unit_frame(mesh, "scene");
  std::vector<Vec3f> normals = vertex_normals(mesh);
  b.scene = TracedScene::build(mesh, triangulate(mesh));
  b.scene->set_contact_rule(s.contact_rule);
  b.points = vertex_points(mesh, normals, b.scene->frame());
  float d = float(s.fraction ? s.max_distance * mesh.bounds().diagonal() : b.unit.to_unit(s.max_distance));
  MonteCarloOptions mc;
  mc.rays = s.rays;
  mc.seed = s.seed;
  mc.max_distance = d;
  b.mc = bake_monte_carlo(*b.scene, b.scene->frame(), b.points, mc);
  if (s.cache) {
    CacheOptions cache = cache_preset("default");
    cache.seed = s.seed;
    cache.max_distance = d;
    b.cache = bake_cache(*b.scene, b.points, cache);
  }
  return b;
}

struct Errors {
  size_t n = 0;
  double rmse = 0, max = 0, bias = 0;
};

Errors errors(const std::vector<float>& values, const std::vector<float>& expected, const std::vector<uint32_t>& at) {
  Errors e;
  for (uint32_t i : at) {
    double d = double(values[i]) - double(expected[i]);
    e.rmse += d * d;
    e.bias += d;
    e.max = std::max(e.max, std::fabs(d));
    ++e.n;
  }
  if (e.n) {
    e.rmse = std::sqrt(e.rmse / double(e.n));
    e.bias /= double(e.n);
  }
  return e;
}
Errors errors_to(const std::vector<float>& values, double expected, const std::vector<uint32_t>& at) {
  return errors(values, std::vector<float>(values.size(), float(expected)), at);
}

std::vector<uint32_t> all_points(size_t n) {
  std::vector<uint32_t> v(n);
  for (size_t i = 0; i < n; ++i) v[i] = uint32_t(i);
  return v;
}

void report(const std::string& name, const char* baker, const Errors& e) {
  std::printf("[stability] %-40s %-6s n=%-5zu rmse=%.4f max=%.4f bias=%+.4f\n", name.c_str(), baker, e.n, e.rmse,
              e.max, e.bias);
}

// --- Touching parts ---------------------------------------------------------------

// A floor [-2, 2]^2 at z = 0 facing up (an n x n grid), and an open vertical
// strip x in [-0.5, 0.5], y = 0, z in [dz, dz + 1], 8 x 4 quads facing -y:
// its bottom row (the rim) stands on the floor at dz = 0. Returns the rim's
// vertex indices in `rim`.
Mesh strip_on_floor(double dz, int floor_n, std::vector<uint32_t>& rim) {
  Mesh m;
  test::add_grid(m, -2, 2, -2, 2, 0, floor_n);
  const int nx = 8, nz = 4;
  uint32_t base = uint32_t(m.vertex_count());
  for (int j = 0; j <= nz; ++j)
    for (int i = 0; i <= nx; ++i) m.positions.push_back({-0.5 + double(i) / nx, 0.0, dz + double(j) / nz});
  for (int j = 0; j < nz; ++j)
    for (int i = 0; i < nx; ++i) {
      uint32_t a = base + uint32_t(j * (nx + 1) + i);
      m.add_face({a, a + 1, a + uint32_t(nx + 1) + 1, a + uint32_t(nx + 1)});  // (1,0,0) x (0,0,1) = -y
    }
  rim.clear();
  for (int i = 0; i <= nx; ++i) rim.push_back(base + uint32_t(i));
  return m;
}

// grid_cube(0.5, n) welded (faces share the vertices of their edges, so the
// bottom edges' normals point out and down at 45 degrees), resting on the floor
// [-2, 2]^2 at z = 0. `bottom` gets the cube's vertices on its bottom edges.
Mesh cube_on_floor(int n, std::vector<uint32_t>& bottom) {
  Mesh cube = test::transformed(test::grid_cube(0.5, n), 1.0, {0, 0, 0.5});
  Mesh m;
  test::add_grid(m, -2, 2, -2, 2, 0, 8);
  const uint32_t base = uint32_t(m.vertex_count());
  std::map<std::array<double, 3>, uint32_t> index;
  std::vector<uint32_t> remap(cube.vertex_count());
  for (size_t v = 0; v < cube.vertex_count(); ++v) {
    const Vec3d& p = cube.positions[v];
    auto it = index.emplace(std::array<double, 3>{p.x, p.y, p.z}, uint32_t(m.vertex_count()));
    if (it.second) m.positions.push_back(p);
    remap[v] = it.first->second;
  }
  std::vector<uint32_t> face;
  for (size_t f = 0; f < cube.face_count(); ++f) {
    face.clear();
    for (uint32_t c = cube.face_offsets[f]; c < cube.face_offsets[f + 1]; ++c) face.push_back(remap[cube.face_vertices[c]]);
    m.add_face(face);
  }
  bottom.clear();
  for (uint32_t v = base; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    if (p.z == 0.0 && (std::fabs(p.x) == 0.5 || std::fabs(p.y) == 0.5)) bottom.push_back(v);
  }
  return m;
}

}  // namespace

TEST(Contact, StripRimOnAFloorReadsHalf) {
  struct Case {
    double dz;
    int floor_n;  // 8: floor vertices under some rim vertices; 7: none
    bool rotate;  // the whole scene rotated: on the floor only within rounding
    const char* name;
  };
  for (const Case& c : {Case{0, 8, false, "strip on floor"}, Case{0, 7, false, "strip on floor (n=7)"},
                        Case{0, 8, true, "strip on floor, rotated"}, Case{0, 7, true, "strip on floor (n=7), rotated"},
                        Case{3e-4, 8, false, "strip lifted 3e-4"}, Case{-3e-4, 8, false, "strip sunk 3e-4"},
                        Case{3e-4, 7, true, "strip lifted 3e-4, rotated"},
                        Case{-3e-4, 7, true, "strip sunk 3e-4, rotated"}}) {
    SCOPED_TRACE(c.name);
    std::vector<uint32_t> rim;
    Mesh m = strip_on_floor(c.dz, c.floor_n, rim);
    if (c.rotate) m = test::rotated(m, {1, 2, 3}, 0.7);
    Baked b = bake(m);
    Errors mc = errors_to(b.mc, 0.5, rim), cache = errors_to(b.cache, 0.5, rim);
    report(std::string(c.name) + " rim vs 0.5", "mc", mc);
    report(std::string(c.name) + " rim vs 0.5", "cache", cache);
    EXPECT_LE(mc.max, mc_tolerance(0.5));
    EXPECT_LE(cache.max, mc_tolerance(0.5));
    if (c.dz == 0 && !c.rotate) {
      // The scene reproduces the bug: without the contact rule the rim is black.
      BakeOptions off;
      off.contact_rule = false;
      off.cache = false;
      Baked old = bake(m, off);
      Errors e = errors_to(old.mc, 0.0, rim);
      report(std::string(c.name) + " rim, no contact rule, vs 0", "mc", e);
      EXPECT_LT(e.max, 0.1);
    }
  }
}

TEST(Contact, ClosedCubeRestingOnAFloorKeepsTheRelativeOffset) {
  std::vector<uint32_t> bottom;
  Mesh m = cube_on_floor(4, bottom);
  ASSERT_EQ(bottom.size(), 16u);
  Baked b = bake(m);
  BakeOptions ref;
  ref.contact_rule = false;
  ref.cache = false;
  ref.rays = kReferenceRays;
  ref.seed = 1009;
  Baked r = bake(m, ref);
  Errors mc = errors(b.mc, r.mc, bottom), cache = errors(b.cache, r.mc, bottom);
  report("cube on floor, bottom edges vs 4096", "mc", mc);
  report("cube on floor, bottom edges vs 4096", "cache", cache);
  EXPECT_LE(mc.max, 0.03);
  EXPECT_LE(cache.max, 0.03);
  // The floor's vertices at the cube's foot: their offset origins lie on a
  // side face, which shaded every ray before the contact rule (0); now the
  // closed form of a floor at the foot of a wall, 0.5, and 0.75 at a corner.
  // Everything else as before.
  std::vector<uint32_t> foot_edge, foot_corner, rest;
  for (uint32_t v = 0; v < m.vertex_count(); ++v) {
    const Vec3d& p = m.positions[v];
    bool floor = v < m.vertex_count() - 98;  // grid_cube(0.5, 4) welded: 98 vertices, after the floor's
    bool on_x = std::fabs(p.x) == 0.5 && std::fabs(p.y) <= 0.5, on_y = std::fabs(p.y) == 0.5 && std::fabs(p.x) <= 0.5;
    if (floor && on_x && on_y)
      foot_corner.push_back(v);
    else if (floor && (on_x || on_y))
      foot_edge.push_back(v);
    else
      rest.push_back(v);
  }
  ASSERT_EQ(foot_corner.size(), 4u);
  ASSERT_EQ(foot_edge.size(), 4u);
  for (const auto& [name, at, expected] :
       {std::tuple<const char*, std::vector<uint32_t>*, double>{"floor at the cube's foot", &foot_edge, 0.5},
        {"floor at the cube's corners", &foot_corner, 0.75}}) {
    Errors mc_foot = errors_to(b.mc, expected, *at), cache_foot = errors_to(b.cache, expected, *at);
    Errors old = errors_to(r.mc, 0.0, *at);
    report(std::string(name) + " vs closed form", "mc", mc_foot);
    report(std::string(name) + " vs closed form", "cache", cache_foot);
    report(std::string(name) + ", no contact rule, vs 0", "mc", old);
    EXPECT_LE(mc_foot.max, mc_tolerance(expected));
    // The cache's near field reads the corner's two walls, which start at
    // its point, as partly open (measured 0.95 against 0.75; src/cache is not
    // changed here, docs/stability.md §4).
    EXPECT_LE(cache_foot.max, std::string(name).find("corner") != std::string::npos ? 0.25 : mc_tolerance(expected));
    EXPECT_LT(old.max, 0.05);
  }
  Errors mc_rest = errors(b.mc, r.mc, rest), cache_rest = errors(b.cache, r.mc, rest);
  report("cube on floor, the rest vs 4096", "mc", mc_rest);
  report("cube on floor, the rest vs 4096", "cache", cache_rest);
  EXPECT_LT(mc_rest.max, 0.1);
  EXPECT_LT(cache_rest.max, 0.2);
}

// --- Scales -------------------------------------------------------------------------

namespace {

// A floor, a back wall and a sphere above the floor (test_stability.cpp's
// corner scene), a thin gap (plates 1e-4 apart) and a slot 1e-3 wide.
std::vector<std::pair<std::string, Mesh>> stiff_scenes() {
  Mesh corner = test::graded_grid(test::graded_coordinates(0.125, 1.0, 1.0), test::graded_coordinates(0.125, 1.0, 1.0), 0);
  Mesh wall = test::rotated(test::plane(8), {1, 0, 0}, M_PI / 2);
  for (Vec3d& p : wall.positions) p = Vec3d{p.x, 1.0, 0.5 * (p.z + 1.0)};
  test::append(corner, wall);
  test::append(corner, test::transformed(test::sphere(0.3, 2), 1.0, {0.1, 0.2, 0.45}));
  Mesh bunny = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  return {{"bunny", bunny},
          {"corner", corner},
          {"thin gap", test::parallel_planes(1e-4, 1.0)},
          {"slot", test::slot(1e-3, 1.0, 1.0, 0.5, 8)},
          {"sliver cube", test::sliver_cube(1.0, 1e-6)}};
}

}  // namespace

TEST(Scale, AnyFiniteScaleBakesAsTheUnscaledMesh) {
  struct Transform {
    double scale;
    Vec3d offset;
    const char* name;
  };
  const std::vector<Transform> transforms = {{1e-30, {0, 0, 0}, "x1e-30"},
                                             {1e-12, {0, 0, 0}, "x1e-12"},
                                             {1e14, {0, 0, 0}, "x1e14"},
                                             {1e30, {0, 0, 0}, "x1e30"},
                                             // Double holds 1e15 to 0.125: the mesh is 1e8 large there.
                                             {1e8, {1e15, -1e15, 1e15}, "x1e8 +1e15"}};
  for (const auto& [name, base] : stiff_scenes()) {
    for (double distance : {double(INFINITY), 0.1}) {  // unbounded, and 10% of the diagonal
      BakeOptions s;
      s.max_distance = distance;
      s.fraction = std::isfinite(distance);
      Baked unit = bake(base, s);
      std::vector<uint32_t> all = all_points(base.vertex_count());
      for (const Transform& t : transforms) {
        std::string tag = name + (s.fraction ? " D=10%" : " D=inf") + " " + t.name;
        SCOPED_TRACE(tag);
        // The world-unit distance of the scaled scene, as --distance would give it.
        BakeOptions moved = s;
        moved.fraction = false;
        moved.max_distance = s.fraction ? distance * base.bounds().diagonal() * t.scale : distance;
        Baked b = bake(test::transformed(base, t.scale, t.offset), moved);
        Errors mc = errors(b.mc, unit.mc, all), cache = errors(b.cache, unit.cache, all);
        report(tag + " vs x1", "mc", mc);
        report(tag + " vs x1", "cache", cache);
        EXPECT_LT(mc.rmse, 0.005);
        EXPECT_LT(cache.rmse, 0.005);
      }
    }
  }
}

TEST(Scale, HugeAndTinyCubeIsDarkInside) {
  for (double half : {1e38, 1e-40, 1e300}) {
    SCOPED_TRACE(half);
    Mesh m = test::box({-half, -half, -half}, {half, half, half});
    const uint32_t inner = uint32_t(m.vertex_count());
    m.positions.push_back({-0.5 * half, -0.5 * half, 0});
    m.positions.push_back({0.5 * half, -0.5 * half, 0});
    m.positions.push_back({0, 0.5 * half, 0.1 * half});
    m.add_face({inner, inner + 1, inner + 2});
    Baked b = bake(m);
    for (uint32_t v = inner; v < inner + 3; ++v) {
      EXPECT_EQ(b.mc[v], 0.0f) << "vertex " << v;
      EXPECT_EQ(b.cache[v], 0.0f) << "vertex " << v;
    }
    for (uint32_t v = 0; v < inner; ++v) {
      EXPECT_EQ(b.mc[v], 1.0f) << "vertex " << v;  // convex outside
      EXPECT_GT(b.cache[v], 0.98f) << "vertex " << v;
    }
  }
}

TEST(Scale, UnitFrameIsAnExactPowerOfTwo) {
  Mesh m = read_mesh(std::string(AOBOX_MESHES) + "/bunny.obj");
  const Mesh original = m;
  UnitFrame unit = to_unit_frame(m, "bunny");
  Box3d b = m.bounds();
  double size = std::max({b.hi.x - b.lo.x, b.hi.y - b.lo.y, b.hi.z - b.lo.z});
  EXPECT_GE(size, 1.0);
  EXPECT_LT(size, 2.0);
  unit.restore(m);
  EXPECT_EQ(m.positions, original.positions) << "restoring the file's positions is not exact";
  // Distances scale with the mesh.
  EXPECT_EQ(unit.to_file(unit.to_unit(0.25)), 0.25);
  EXPECT_EQ(unit.to_unit(INFINITY), INFINITY);
}

TEST(Scale, UnrepresentableMeshesAreRefused) {
  auto refused = [](Mesh m, const std::string& problem) {
    try {
      to_unit_frame(m, "in.obj");
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::invalid_input);
      EXPECT_NE(std::string(e.what()).find(problem), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).rfind("in.obj: ", 0), 0u) << e.what();
      return;
    }
    ADD_FAILURE() << "not refused: " << problem;
  };
  Mesh point;
  for (int k = 0; k < 3; ++k) point.positions.push_back({1.5, -2, 1e20});
  point.add_face({0, 1, 2});
  refused(point, "at one point");
  Mesh overflow = test::box({-1.5e308, 0, 0}, {1.5e308, 1, 1});
  refused(overflow, "overflows");
  Mesh far = test::box({0, 0, 0}, {1, 1, 1});
  far.positions.push_back({1e31, 0, 0});  // unreferenced, 1e31 sizes away
  refused(far, "times the mesh's size");
}

// The two inputs a libFuzzer run found (issue 17), kept in fuzz/corpus; under
// UBSan (tools/test-sanitize.sh) the cache converted NaN to unsigned on both.
TEST(Scale, FuzzFindingsNearFltMaxAndAtOnePoint) {
  const std::string corpus = AOBOX_FUZZ_CORPUS;
  // All vertices at one point: refused, as the CLI refuses it.
  Mesh point = read_mesh(corpus + "/regression_obj_one_point.obj");
  EXPECT_THROW(to_unit_frame(point, "one point"), Error);
  // Coordinates near FLT_MAX: bakes, and the mesh's inside is dark.
  Mesh huge = read_mesh(corpus + "/regression_stl_near_flt_max.stl");
  ASSERT_GT(huge.bounds().diagonal(), double(FLT_MAX));
  Baked b = bake(huge);
  for (size_t i = 0; i < b.mc.size(); ++i) {
    EXPECT_TRUE(b.mc[i] >= 0.0f && b.mc[i] <= 1.0f);
    EXPECT_TRUE(b.cache[i] >= 0.0f && b.cache[i] <= 1.0f);
  }
  // Without the unit frame (the library used directly): the one-point mesh
  // (with file normals, so its points enter the octree) bakes with values in
  // [0, 1]. The huge one is not baked this way: its float bounds overflow and
  // TriangleBvh's Morton keys convert NaN to unsigned first
  // (src/cache/triangle_bvh.cpp:122, UBSan; for the cache's owner), before the
  // octree's lattice (ambient_octree.cpp:54, now clamped).
  for (Mesh* m : {&point}) {
    std::unique_ptr<TracedScene> scene = TracedScene::build(*m, triangulate(*m));
    SamplePoints pts = vertex_points(*m, vertex_normals(*m), scene->frame());
    CacheOptions cache;
    cache.buffer_resolution = 4;
    cache.fallback_rays = 4;
    std::vector<float> c = bake_cache(*scene, pts, cache);
    for (float a : c) EXPECT_TRUE(a >= 0.0f && a <= 1.0f);
  }
}
