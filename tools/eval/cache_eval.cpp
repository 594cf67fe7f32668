// Developer tool: the cache against a high-ray Monte Carlo reference on a
// seeded random subset of vertices, with time and rays per phase.
//   aobox_cache_eval MESH [--k K] [--res R] [--rho RHO] [--ref-rays N] [--subset N] [--mc-rays a,b,c]
#include <CLI/CLI.hpp>
#include <algorithm>
#include <fmt/core.h>
#include <numeric>

#include "cache/ambient_cache.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "core/timer.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "reference/monte_carlo.h"
#include "subdivision/subdivision.h"

using namespace aobox;

struct Metrics {
  double rmse = 0, mean = 0, p99 = 0, max = 0;
};

Metrics score(const std::vector<float>& ref, const std::vector<float>& test, const std::vector<uint32_t>& subset) {
  std::vector<double> err;
  Metrics m;
  for (size_t i = 0; i < subset.size(); ++i) {
    double e = double(test[subset[i]]) - ref[i];
    m.rmse += e * e;
    m.mean += e;
    err.push_back(std::fabs(e));
  }
  m.rmse = std::sqrt(m.rmse / double(subset.size()));
  m.mean /= double(subset.size());
  std::sort(err.begin(), err.end());
  m.p99 = err[size_t(0.99 * double(err.size() - 1))];
  m.max = err.back();
  return m;
}

int main(int argc, char** argv) {
  CLI::App app{"cache vs Monte Carlo"};
  std::string path;
  CacheOptions o;
  uint32_t ref_rays = 2048, subset_size = 2000;
  std::vector<uint32_t> mc_rays{64, 128, 256};
  int subdivide_levels = 0, threads = 0;
  std::string distance;
  app.add_option("mesh", path)->required();
  app.add_option("--k", o.box_size);
  app.add_option("--res", o.buffer_resolution);
  app.add_option("--rho", o.near_factor);
  app.add_option("--tol", o.refine_tolerance);
  app.add_option("--facing", o.refine_facing);
  app.add_option("--horizon", o.horizon_degrees);
  app.add_option("--rings", o.near_share_rings);
  app.add_option("--spread", o.near_share_spread);
  app.add_option("--ref-rays", ref_rays);
  app.add_option("--subset", subset_size);
  app.add_option("--mc-rays", mc_rays)->delimiter(',');
  app.add_option("--subdivide", subdivide_levels);
  app.add_option("--threads", threads);
  app.add_option("--distance", o.max_distance);
  CLI11_PARSE(app, argc, argv);
  ThreadLimit limit(threads);

  Stopwatch clock;
  Mesh mesh = read_mesh(path);
  if (subdivide_levels > 0) {
    SubdivisionOptions so;
    so.levels = subdivide_levels;
    mesh = aobox::subdivide(mesh, so, nullptr);
  }
  std::vector<Vec3f> normals = vertex_normals(mesh);
  double t_load = clock.seconds();
  clock.restart();
  auto scene = TracedScene::build(mesh, triangulate(mesh));
  SamplePoints pts = vertex_points(mesh, normals, scene->frame());
  double t_build = clock.seconds();
  fmt::print("{}: {} vertices, {} triangles; load {:.2f}s, scene {:.2f}s\n", path, mesh.vertex_count(),
             scene->triangles().size(), t_load, t_build);

  std::vector<uint32_t> subset(pts.size());
  std::iota(subset.begin(), subset.end(), 0u);
  for (size_t i = subset.size(); i > 1; --i) std::swap(subset[i - 1], subset[mix64(i) % i]);
  subset.resize(std::min<size_t>(subset_size, subset.size()));
  std::sort(subset.begin(), subset.end());

  MonteCarloOptions ref;
  ref.rays = ref_rays;
  ref.seed = 12345;
  ref.max_distance = o.max_distance;
  clock.restart();
  std::vector<float> reference = bake_monte_carlo(*scene, scene->frame(), pts, ref, {}, nullptr, &subset);
  fmt::print("reference {} rays on {} points: {:.2f}s\n", ref_rays, subset.size(), clock.seconds());

  for (uint32_t k : mc_rays) {
    MonteCarloOptions mc;
    mc.rays = k;
    mc.max_distance = o.max_distance;
    clock.restart();
    std::vector<float> v = bake_monte_carlo(*scene, scene->frame(), pts, mc);
    double t = clock.seconds();
    Metrics m = score(reference, v, subset);
    fmt::print("mc    K={:4d}  time {:7.3f}s  rays/pt {:6.1f}  RMSE {:.4f} bias {:+.4f} p99 {:.4f} max {:.3f}\n", k, t,
               double(k), m.rmse, m.mean, m.p99, m.max);
  }
  clock.restart();
  CacheStats s;
  std::vector<float> v = bake_cache(*scene, pts, o, {}, &s);
  double t = clock.seconds();
  Metrics m = score(reference, v, subset);
  fmt::print("cache k={} R={} rho={}  time {:7.3f}s  rays/pt {:6.1f}  RMSE {:.4f} bias {:+.4f} p99 {:.4f} max {:.3f}\n",
             o.box_size, o.buffer_resolution, o.near_factor, t, double(s.rays_total()) / pts.size(), m.rmse, m.mean,
             m.p99, m.max);
  fmt::print("  boxes {} (max depth {}), buffers {} (inside {}), cells {}/{} ({:.1f}%), box tests {}\n", s.boxes,
             s.max_depth, s.buffers, s.buffers_inside, s.cells_traced, s.cells_possible,
             100.0 * s.cells_traced / std::max<uint64_t>(1, s.cells_possible), s.box_tests);
  fmt::print("  rays/pt: buffer {:.1f} near {:.1f} segment {:.1f} fallback {:.1f}; near-empty {:.1f}%, shared {:.1f}%, fallback pts {}\n",
             double(s.rays_buffer) / pts.size(), double(s.rays_near) / pts.size(), double(s.rays_segment) / pts.size(),
             double(s.rays_fallback) / pts.size(), 100.0 * s.points_near_empty / pts.size(), 100.0 * s.points_near_shared / pts.size(), s.points_fallback);
  fmt::print("  seconds: octree {:.3f} gather {:.3f} near {:.3f} buffers {:.3f} evaluate {:.3f} fallback {:.3f}\n",
             s.seconds_octree, s.seconds_gather, s.seconds_near, s.seconds_buffers, s.seconds_evaluate,
             s.seconds_fallback);
  return 0;
}
