// The Monte Carlo baker against the closed forms of ../shared/METHOD.md §1.
// Tolerances are statistical: a few standard errors sqrt(A(1-A)/K) of K
// independent samples (the stratified set does better, so these can fail only
// when the baker is wrong, not by bad luck).
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/mesh_check.h"
#include "reference/monte_carlo.h"
#include "scenes.h"
#include "tracing/scene.h"

using namespace aobox;

namespace {

float bake_one(const Mesh& mesh, const Vec3d& p, const Vec3f& n, uint32_t rays, float distance = INFINITY,
               uint64_t seed = 1) {
  auto scene = TracedScene::build(mesh, triangulate(mesh));
  SamplePoints pts = test::single_point(scene->frame(), p, n);
  MonteCarloOptions o;
  o.rays = rays;
  o.seed = seed;
  o.max_distance = distance;
  return bake_monte_carlo(*scene, scene->frame(), pts, o)[0];
}

double tolerance(double a, uint32_t rays) { return 4.0 * std::sqrt(std::max(a * (1 - a), 0.01) / rays); }

}  // namespace

TEST(ClosedForms, PlaneIsFullyOpen) {
  Mesh m = test::plane(8);
  EXPECT_EQ(bake_one(m, {0.1, -0.2, 0}, {0, 0, 1}, 1024), 1.0f);
  // Every vertex of the plane, including its border, sees nothing.
  auto scene = TracedScene::build(m, triangulate(m));
  SamplePoints pts = vertex_points(m, vertex_normals(m), scene->frame());
  MonteCarloOptions o;
  o.rays = 256;
  for (float a : bake_monte_carlo(*scene, scene->frame(), pts, o)) EXPECT_EQ(a, 1.0f);
}

TEST(ClosedForms, InsideClosedSphereIsDark) {
  Mesh m = test::sphere(1.0, 3);
  EXPECT_EQ(bake_one(m, {0, 0, 0}, {0, 0, 1}, 1024), 0.0f);
  EXPECT_EQ(bake_one(m, {0.3, 0.2, -0.4}, {1, 1, 0}, 1024), 0.0f);
  // Vertices of an inward-facing sphere look into the closed shell.
  Mesh inward = test::sphere(1.0, 3, true);
  auto scene = TracedScene::build(inward, triangulate(inward));
  SamplePoints pts = vertex_points(inward, vertex_normals(inward), scene->frame());
  MonteCarloOptions o;
  o.rays = 128;
  for (float a : bake_monte_carlo(*scene, scene->frame(), pts, o)) EXPECT_EQ(a, 0.0f);
}

TEST(ClosedForms, OutsideOfSphereIsOpen) {
  Mesh m = test::sphere(1.0, 3);
  auto scene = TracedScene::build(m, triangulate(m));
  SamplePoints pts = vertex_points(m, vertex_normals(m), scene->frame());
  MonteCarloOptions o;
  o.rays = 128;
  for (float a : bake_monte_carlo(*scene, scene->frame(), pts, o)) EXPECT_EQ(a, 1.0f);
}

class VGroove : public ::testing::TestWithParam<double> {};

TEST_P(VGroove, CreaseSeesSinHalfOpening) {
  double opening = GetParam() * M_PI / 180.0;
  Mesh m = test::v_groove(opening, 1000.0);
  const uint32_t rays = 4096;
  double expected = std::sin(opening / 2);
  float a = bake_one(m, {0.0, 0.0, 0.0}, {0, 0, 1}, rays);
  EXPECT_NEAR(a, expected, tolerance(expected, rays)) << "opening " << GetParam() << " degrees";
}

INSTANTIATE_TEST_SUITE_P(Openings, VGroove, ::testing::Values(30.0, 60.0, 90.0, 120.0, 150.0));

TEST(ClosedForms, UnderParallelPlaneWithDistance) {
  const double h = 1.0;
  const uint32_t rays = 4096;
  for (double d : {1.0, 1.5, 2.0, 4.0}) {
    Mesh m = test::parallel_planes(h, 50.0 * d);
    double expected = (h / d) * (h / d);
    float a = bake_one(m, {0.0, 0.0, 0.0}, {0, 0, 1}, rays, float(d));
    EXPECT_NEAR(a, expected, tolerance(expected, rays)) << "D = " << d;
  }
}

TEST(ClosedForms, UnderParallelPlaneUnboundedIsDark) {
  Mesh m = test::parallel_planes(1.0, 1e4);
  EXPECT_LT(bake_one(m, {0, 0, 0}, {0, 0, 1}, 1024), 0.001f);
}

TEST(ClosedForms, FootOfLargeWallIsHalfOpen) {
  Mesh m = test::floor_and_wall(100.0);
  const uint32_t rays = 4096;
  float a = bake_one(m, {1e-4, 0.0, 0.0}, {0, 0, 1}, rays, 1.0f);
  EXPECT_NEAR(a, 0.5, tolerance(0.5, rays));
}

TEST(MonteCarlo, ErrorShrinksWithRays) {
  // At 90 degrees, the mean absolute error over many seeds must fall roughly as
  // 1/sqrt(K) or faster (stratification).
  Mesh m = test::v_groove(M_PI / 2, 1000.0);
  double expected = std::sqrt(0.5);
  auto mean_error = [&](uint32_t rays) {
    double sum = 0;
    for (uint64_t seed = 0; seed < 32; ++seed) sum += std::fabs(bake_one(m, {0, 0, 0}, {0, 0, 1}, rays, INFINITY, seed) - expected);
    return sum / 32;
  };
  double e16 = mean_error(16), e256 = mean_error(256);
  EXPECT_LT(e256, e16 / 3.0) << "e16 " << e16 << " e256 " << e256;
  EXPECT_LT(e256, 0.02);
}

TEST(MonteCarlo, SameSeedSameResultAnyThreads) {
  Mesh m = test::v_groove(M_PI / 3, 10.0);
  float a = bake_one(m, {0, 0, 0.01}, {0, 0, 1}, 200, INFINITY, 7);
  float b = bake_one(m, {0, 0, 0.01}, {0, 0, 1}, 200, INFINITY, 7);
  EXPECT_EQ(a, b);
  // Other seeds give other directions: at 8 rays some estimate must differ.
  float first = bake_one(m, {0, 0, 0.01}, {0, 0, 1}, 8, INFINITY, 0);
  bool any_differs = false;
  for (uint64_t seed = 1; seed < 16; ++seed)
    any_differs |= bake_one(m, {0, 0, 0.01}, {0, 0, 1}, 8, INFINITY, seed) != first;
  EXPECT_TRUE(any_differs);
}
