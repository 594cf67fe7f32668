// The cache's hot paths (issue 3): box visibility tests per second, buffer
// cells per second, near-field rays per second and evaluation (gather and
// blend) per point, on armadillo. Speed claims are ratios against the Monte
// Carlo baker measured by `aobox sweep` in the same run; these numbers say
// where the cache's time goes.
#include <benchmark/benchmark.h>

#include <cmath>

#include "cache/ambient_cache.h"
#include "cache/triangle_bvh.h"
#include "core/parallel.h"
#include "core/sampling.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"

using namespace aobox;

namespace {

struct CacheFixture {
  std::unique_ptr<TracedScene> scene;
  SamplePoints points;
  std::unique_ptr<TriangleBvh> bvh;

  static const CacheFixture& get() {
    static CacheFixture f;
    return f;
  }

 private:
  CacheFixture() {
    Mesh mesh = read_mesh(AOBOX_BENCH_MESH);
    scene = TracedScene::build(mesh, triangulate(mesh));
    points = vertex_points(mesh, vertex_normals(mesh), scene->frame());
    bvh = std::make_unique<TriangleBvh>(scene->local_positions(), scene->triangles());
  }
};

// The box visibility test at vertices: the box around a vertex, `size` local
// spacings wide, clipped by its tangent plane (5% tolerance, as the octree's
// multi-surface test uses it).
void BM_BoxVisibilityTest(benchmark::State& state) {
  const CacheFixture& f = CacheFixture::get();
  const float size = float(state.range(0));
  size_t i = 0, hits = 0;
  for (auto _ : state) {
    size_t p = (i++ * 7919) % f.points.size();
    float half = 0.5f * size * f.points.spacing[p];
    Box3f box{f.points.position[p] - Vec3f(half, half, half), f.points.position[p] + Vec3f(half, half, half)};
    hits += f.bvh->any_in_box_front(box, f.points.position[p], f.points.normal[p], 0.05f * 2 * half);
  }
  state.SetItemsProcessed(int64_t(state.iterations()));
  state.counters["hit_fraction"] = double(hits) / double(std::max<size_t>(1, i));
}
BENCHMARK(BM_BoxVisibilityTest)->Arg(8)->Arg(32)->Unit(benchmark::kMicrosecond);

// A whole default-preset cache bake, with its phases as rates.
void BM_CacheBake(benchmark::State& state) {
  const CacheFixture& f = CacheFixture::get();
  ThreadLimit limit(int(state.range(0)));
  CacheStats stats;
  for (auto _ : state) {
    std::vector<float> a = bake_cache(*f.scene, f.points, cache_preset("default"), {}, &stats);
    benchmark::DoNotOptimize(a.data());
  }
  state.SetItemsProcessed(int64_t(state.iterations() * f.points.size()));
  auto rate = [](double n, double s) { return s > 0 ? n / s : 0.0; };
  state.counters["buffer_cells_per_s"] = rate(double(stats.cells_traced), stats.seconds_buffers);
  state.counters["near_rays_per_s"] = rate(double(stats.rays_near + stats.rays_segment), stats.seconds_near);
  state.counters["evaluate_us_per_point"] = 1e6 * stats.seconds_evaluate / double(f.points.size());
  state.counters["octree_us_per_point"] = 1e6 * stats.seconds_octree / double(f.points.size());
  state.counters["rays_per_point"] = double(stats.rays_total()) / double(f.points.size());
}
BENCHMARK(BM_CacheBake)->Arg(1)->Arg(0)->ArgName("threads")->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace
