// libFuzzer target: arbitrary bytes through load -> check -> normals ->
// scene -> Monte Carlo bake (4 rays) and cache bake (small buffers), as each
// of the six mesh formats; glTF inputs are also written back baked.
//
// Every input is written to a temporary file once per suffix (.obj, .ply,
// .off, .stl, .gltf, .glb) and read with read_mesh, the function the CLI uses. An
// aobox::Error is the expected way to refuse bad input; anything else that
// escapes (another exception, a crash, a sanitizer report, a hang past
// -timeout) is a finding. A mesh that loads is checked, baked, and its
// accessibility must be finite and in [0, 1].
//
//   build-asan/fuzz/fuzz_load_bake -runs=100000 build-asan/fuzz/corpus-work fuzz/corpus
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <vector>

#include "cache/ambient_cache.h"
#include "core/error.h"
#include "core/parallel.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_check.h"
#include "mesh/mesh_io.h"
#include "mesh/unit_frame.h"
#include "points/sample_points.h"
#include "reference/monte_carlo.h"
#include "tracing/scene.h"

namespace {

// Meshes above this many triangles are loaded and checked but not traced:
// the input limit (-max_len) keeps them rare, and the bake adds no new code
// paths for size, only time.
constexpr size_t kMaxTracedTriangles = 20000;

std::string scratch_folder() {
  char pattern[] = "/tmp/aobox-fuzz-XXXXXX";
  if (!::mkdtemp(pattern)) std::abort();
  return pattern;
}

void load_and_bake(const std::string& path) {
  aobox::Mesh mesh;
  try {
    mesh = aobox::read_mesh(path);
    aobox::to_unit_frame(mesh, path);  // as the CLI: refuses what cannot be represented
  } catch (const aobox::Error&) {
    return;  // refused with a message: the expected outcome for most inputs
  }
  aobox::MeshCheck check = aobox::check_mesh(mesh);
  std::vector<aobox::Vec3f> normals = aobox::vertex_normals(mesh);
  if (normals.size() != mesh.vertex_count()) std::abort();
  aobox::Triangulation triangles = aobox::triangulate(mesh);
  if (triangles.triangles.size() != check.triangles) std::abort();
  if (triangles.triangles.size() > kMaxTracedTriangles) return;
  std::unique_ptr<aobox::TracedScene> scene = aobox::TracedScene::build(mesh, triangles);
  aobox::SamplePoints points = aobox::vertex_points(mesh, normals, scene->frame());
  aobox::MonteCarloOptions options;
  options.rays = 4;
  std::vector<float> a = aobox::bake_monte_carlo(*scene, scene->frame(), points, options);
  for (float value : a)
    if (!(std::isfinite(value) && value >= 0.0f && value <= 1.0f)) std::abort();
  if (aobox::is_gltf_path(path)) {
    try {
      aobox::write_gltf_vertex_bake(path, path + ".out.glb", a);
    } catch (const aobox::Error&) {
    }
    std::remove((path + ".out.glb").c_str());
  }
  // The cache's octree, box tests, buffers and sharing see the same input;
  // small buffers and few fallback rays keep each run cheap.
  aobox::CacheOptions cache;
  cache.buffer_resolution = 4;
  cache.fallback_rays = 4;
  std::vector<float> c = aobox::bake_cache(*scene, points, cache);
  if (c.size() != points.size()) std::abort();
  for (float value : c)
    if (!(std::isfinite(value) && value >= 0.0f && value <= 1.0f)) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string folder = scratch_folder();
  static aobox::ThreadLimit one_thread(1);  // cheaper per input; the output does not depend on it
  for (const char* suffix : {"obj", "ply", "off", "stl", "gltf", "glb"}) {
    std::string path = folder + "/input." + suffix;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    load_and_bake(path);
    std::remove(path.c_str());
  }
  return 0;
}
