// Rays per second of the Monte Carlo baker, per TraceMode, against plain
// rtcOccluded1 (one call per ray, no batching, written against Embree's own
// API). Every case traces the same rays: K cosine-distributed directions per
// vertex of meshes/armadillo.ply, as `aobox bake --method mc` does, D
// unbounded. items_per_second = rays traced per second of wall time.
//
//   build/bench/aobox_bench --benchmark_repetitions=3 --benchmark_report_aggregates_only=true
//
// Results and the machine they came from: docs/performance.md.
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "core/sampling.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "points/sample_points.h"
#include "reference/monte_carlo.h"
#include "tracing/ray_offset.h"
#include "tracing/scene.h"

using namespace aobox;

namespace {

// The CLI's default rays per point (MonteCarloOptions::rays).
constexpr uint32_t kRaysPerPoint = 256;
// Small enough for a smoke run well under a second, large enough to keep
// both threads of a small machine busy.
constexpr uint32_t kSmokePoints = 1024;
constexpr uint32_t kSmokeRays = 64;
// Points per parallel task, as bake_monte_carlo uses.
constexpr size_t kGrain = 64;

// The plain baseline's own Embree scene: the same local-frame triangles and
// the same flags as scene_embree.cpp (robust, medium build quality), so only
// the way rays are handed over differs.
class PlainEmbreeScene {
 public:
  PlainEmbreeScene(const std::vector<Vec3f>& positions, const std::vector<std::array<uint32_t, 3>>& triangles)
      : triangles_(triangles) {
    // Embree reads the last vertex with a 16-byte load: pad by one float.
    vertices_.resize(3 * positions.size() + 1, 0.0f);
    std::memcpy(vertices_.data(), positions.data(), sizeof(float) * 3 * positions.size());
    device_ = rtcNewDevice(nullptr);
    scene_ = rtcNewScene(device_);
    rtcSetSceneFlags(scene_, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(scene_, RTC_BUILD_QUALITY_MEDIUM);
    RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_TRIANGLE);
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, vertices_.data(), 0,
                               3 * sizeof(float), positions.size());
    rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, triangles_.data(), 0,
                               3 * sizeof(uint32_t), triangles_.size());
    rtcCommitGeometry(geom);
    rtcAttachGeometry(scene_, geom);
    rtcReleaseGeometry(geom);
    rtcCommitScene(scene_);
  }
  ~PlainEmbreeScene() {
    rtcReleaseScene(scene_);
    rtcReleaseDevice(device_);
  }
  PlainEmbreeScene(const PlainEmbreeScene&) = delete;
  PlainEmbreeScene& operator=(const PlainEmbreeScene&) = delete;
  RTCScene scene() const { return scene_; }

 private:
  std::vector<float> vertices_;
  std::vector<std::array<uint32_t, 3>> triangles_;
  RTCDevice device_ = nullptr;
  RTCScene scene_ = nullptr;
};

// Loaded once: armadillo, its traced scene, its vertex points.
struct Fixture {
  std::unique_ptr<TracedScene> scene;
  std::unique_ptr<PlainEmbreeScene> plain;
  SamplePoints points;
  std::vector<uint32_t> all;    // every vertex
  std::vector<uint32_t> smoke;  // kSmokePoints vertices spread evenly over the index range

  static const Fixture& get() {
    static Fixture f;
    return f;
  }

 private:
  Fixture() {
    Mesh mesh = read_mesh(AOBOX_BENCH_MESH);
    std::vector<Vec3f> normals = vertex_normals(mesh);
    scene = TracedScene::build(mesh, triangulate(mesh));
    plain = std::make_unique<PlainEmbreeScene>(scene->local_positions(), scene->triangles());
    points = vertex_points(mesh, normals, scene->frame());
    all.resize(points.size());
    for (uint32_t i = 0; i < all.size(); ++i) all[i] = i;
    for (uint32_t i = 0; i < kSmokePoints; ++i) smoke.push_back(uint32_t(uint64_t(i) * points.size() / kSmokePoints));
  }
};

// Plain rtcOccluded1: the baker's directions (same seed, same Hammersley
// rotation, same offset rule), each ray traced the moment it is made.
float plain_occluded1_point(RTCScene scene, const Vec3f& position, const Vec3f& normal, float scene_radius,
                            uint64_t index, uint32_t rays, uint64_t seed) {
  HashStream rng(hash_combine(seed, index));
  float shift_u = rng.next(), shift_v = rng.next();
  bool has_normal = normal != Vec3f();
  Vec3f t, b;
  if (has_normal) orthonormal_basis(normal, t, b);
  Vec3f origin = has_normal ? offset_ray_origin(position, normal, scene_radius) : position;
  float t_near = has_normal ? 0.0f : ray_offset_distance(position, scene_radius);
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  uint32_t open = 0;
  for (uint32_t i = 0; i < rays; ++i) {
    float u, v;
    rotated_hammersley(i, rays, shift_u, shift_v, u, v);
    Vec3f d;
    if (has_normal) {
      Vec3f l = cosine_hemisphere(u, v);
      d = t * l.x + b * l.y + normal * l.z;
    } else {
      d = uniform_sphere(u, v);
    }
    RTCRay r;
    r.org_x = origin.x;
    r.org_y = origin.y;
    r.org_z = origin.z;
    r.tnear = t_near;
    r.dir_x = d.x;
    r.dir_y = d.y;
    r.dir_z = d.z;
    r.time = 0.0f;
    r.tfar = INFINITY;
    r.mask = 0xffffffffu;
    r.id = 0;
    r.flags = 0;
    rtcOccluded1(scene, &context, &r);
    open += r.tfar < 0.0f ? 0u : 1u;  // Embree sets tfar = -inf on a hit
  }
  return float(open) / float(rays);
}

std::vector<float> bake_plain(const Fixture& f, const std::vector<uint32_t>& subset, uint32_t rays, uint64_t seed) {
  std::vector<float> result(subset.size());
  const float radius = f.scene->frame().radius;
  parallel_for(subset.size(), kGrain, [&](size_t begin, size_t end) {
    enable_fast_float_mode();
    for (size_t i = begin; i < end; ++i) {
      uint32_t p = subset[i];
      result[i] =
          plain_occluded1_point(f.plain->scene(), f.points.position[p], f.points.normal[p], radius, p, rays, seed);
    }
  });
  return result;
}

std::vector<float> bake_mode(const Fixture& f, TraceMode mode, const std::vector<uint32_t>& subset, uint32_t rays,
                             uint64_t seed) {
  f.scene->set_trace_mode(mode);
  MonteCarloOptions options;
  options.rays = rays;
  options.seed = seed;
  return bake_monte_carlo(*f.scene, f.scene->frame(), f.points, options, {}, nullptr, &subset);
}

const char* mode_name(TraceMode mode) {
  switch (mode) {
    case TraceMode::single:
      return "single";
    case TraceMode::packet16:
      return "packet16";
    case TraceMode::stream:
      return "stream";
  }
  return "?";
}

// CPU seconds used so far by all threads of this process.
double process_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

// One bake per iteration; the seed changes per iteration so no two
// iterations trace identical rays (no cache-warm repeats).
//
// items_per_second is rays per second of wall time: what a user waits for.
// rays_per_cpu_s is rays per CPU second summed over all threads: on a machine
// shared with other work it is far less disturbed by preemption than wall
// time (a preempted thread uses no CPU while it waits), so comparing it with
// items_per_second / threads shows whether a run was disturbed.
template <typename Bake>
void run(benchmark::State& state, int threads, size_t point_count, uint32_t rays, Bake bake) {
  ThreadLimit limit(threads);
  uint64_t seed = 0;
  double cpu_start = process_cpu_seconds();
  for (auto _ : state) {
    std::vector<float> a = bake(seed++);
    benchmark::DoNotOptimize(a.data());
    benchmark::ClobberMemory();
  }
  double cpu_seconds = process_cpu_seconds() - cpu_start;
  double total_rays = double(state.iterations()) * double(point_count) * rays;
  state.SetItemsProcessed(int64_t(total_rays));
  state.counters["threads"] = double(limit.threads());
  state.counters["rays_per_iter"] = double(point_count) * rays;
  state.counters["rays_per_cpu_s"] = cpu_seconds > 0 ? total_rays / cpu_seconds : 0.0;
}

// Every mode must trace the same rays as the plain baseline: same answer per
// point, bit for bit. Checked once per case, outside the timing loop.
bool agrees_with_plain(const Fixture& f, TraceMode mode, const std::vector<uint32_t>& subset, uint32_t rays) {
  std::vector<uint32_t> head(subset.begin(), subset.begin() + std::min<size_t>(subset.size(), 256));
  return bake_mode(f, mode, head, rays, 12345) == bake_plain(f, head, rays, 12345);
}

void register_all() {
  const int all_threads = hardware_threads();
  std::vector<int> thread_counts{1};
  if (all_threads > 1) thread_counts.push_back(all_threads);
  struct Size {
    const char* name;
    bool smoke;
    uint32_t rays;
  };
  for (Size size : {Size{"all", false, kRaysPerPoint}, Size{"1024", true, kSmokeRays}}) {
    for (int threads : thread_counts) {
      std::string suffix = std::string("/points:") + size.name + "/rays:" + std::to_string(size.rays) +
                           "/threads:" + std::to_string(threads);
      benchmark::RegisterBenchmark(("BM_PlainOccluded1" + suffix).c_str(),
                                   [=](benchmark::State& state) {
                                     const Fixture& f = Fixture::get();
                                     const auto& subset = size.smoke ? f.smoke : f.all;
                                     if (!agrees_with_plain(f, TraceMode::single, subset, size.rays)) {
                                       state.SkipWithError("TraceMode::single disagrees with plain rtcOccluded1");
                                       return;
                                     }
                                     run(state, threads, subset.size(), size.rays,
                                         [&](uint64_t seed) { return bake_plain(f, subset, size.rays, seed); });
                                   })
          ->UseRealTime()
          ->Unit(benchmark::kMillisecond);
      for (TraceMode mode : {TraceMode::single, TraceMode::packet16, TraceMode::stream}) {
        benchmark::RegisterBenchmark(
            (std::string("BM_MonteCarlo/mode:") + mode_name(mode) + suffix).c_str(),
            [=](benchmark::State& state) {
              const Fixture& f = Fixture::get();
              const auto& subset = size.smoke ? f.smoke : f.all;
              if (!agrees_with_plain(f, mode, subset, size.rays)) {
                state.SkipWithError("the baker disagrees with plain rtcOccluded1 on the same rays");
                return;
              }
              run(state, threads, subset.size(), size.rays,
                  [&](uint64_t seed) { return bake_mode(f, mode, subset, size.rays, seed); });
            })
            ->UseRealTime()
            ->Unit(benchmark::kMillisecond);
      }
    }
  }
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  register_all();
  size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return ran > 0 ? 0 : 1;  // a filter that matches nothing is a failure, not a pass
}
