// run_lightmap_bake: prepare_input (load -> (subdivide) -> (unwrap) -> check
// -> build -> texel points -> inside test) -> bake -> fill, pad -> write.
#include <fmt/core.h>

#include <cmath>

#include "bake/bake_job.h"
#include "bake/prepare_input.h"
#include "bake/shard_part.h"
#include "cache/texel_gather.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/path.h"
#include "core/timer.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"
#include "output/mesh_writer.h"
#include "tracing/scene.h"

namespace aobox {

std::string unwrapped_mesh_path(const std::string& lightmap_path) {
  PathParts parts = split_path(lightmap_path);
  return parts.folder + parts.stem + "_unwrapped.obj";
}

std::string lightmap_warning_summary(const LightmapStats& s) {
  std::string out;
  auto add = [&](const std::string& text) { out += (out.empty() ? "" : "; ") + text; };
  const TexelStats& t = s.texels;
  if (t.overlapping_texels)
    add(
        fmt::format("{} of {} covered texels ({:.1f}%) are covered by two or more UV charts, so the lightmap is "
                    "wrong there: {}",
                    t.overlapping_texels, t.covered_texels,
                    100.0 * double(t.overlapping_texels) / double(std::max<size_t>(1, t.covered_texels)),
                    // --unwrap's charts do not overlap; what still does is in the mesh itself.
                    s.unwrap.charts > 0 ? "its polygons overlap themselves (a concave polygon of over 256 corners "
                                          "keeps its fan, and so does one that crosses itself: split them)"
                                        : "re-unwrap the mesh or use --unwrap"));
  if (t.corners_outside_unit)
    add(fmt::format("{} UV corners outside [0, 1] (their texels outside the image are dropped)",
                    t.corners_outside_unit));
  if (t.triangles_without_uv)
    add(fmt::format("{} triangles without UVs (not in the lightmap)", t.triangles_without_uv));
  if (t.triangles_degenerate_uv)
    add(fmt::format("{} triangles of zero UV area (not in the lightmap)", t.triangles_degenerate_uv));
  return out;
}

void check_lightmap_options(const LightmapOptions& lo) {
  if (lo.texels > 16384)  // 16384^2 floats are 1 GiB already
    throw Error(ErrorCode::usage, "--texels must be at most 16384");
  if (lo.uv_set < -1 || lo.uv_set > 1)  // -1: kUvSetPreferSecond
    throw Error(ErrorCode::usage, "--uv-set " + std::to_string(lo.uv_set) + ": aobox reads UV set 0 or 1");
}

Mesh lightmap_layout(Mesh mesh, const std::string& input, const LightmapOptions& lo, LightmapStats& stats) {
  if (lo.unwrap) {
    Stopwatch unwrap_clock;
    UnwrapOptions uo;
    uo.resolution = lo.texels;
    try {
      mesh = unwrap_mesh(mesh, uo, &stats.unwrap);
    } catch (const Error& e) {
      throw file_error(e.code(), input, e.what());
    }
    stats.seconds_unwrap = unwrap_clock.seconds();
  } else if (!mesh.has_texcoords()) {
    throw file_error(ErrorCode::invalid_input, input,
                     "has no texture coordinates (UVs) for a lightmap: add --unwrap to make a lightmap layout "
                     "(written beside the lightmap as OUT_unwrapped.obj)");
  }
  return mesh;
}

LightmapSamples build_lightmap_samples(const Mesh& mesh, const std::vector<Vec3f>& normals, const LightmapOptions& lo,
                                       LightmapStats& stats, bool lazy_inside) {
  LightmapSamples s;
  s.triangulation = triangulate(mesh);
  s.scene = TracedScene::build(mesh, s.triangulation);
  Stopwatch texel_clock;
  TexelOptions to;
  to.width = to.height = lo.texels;
  to.supersample = lo.supersample;
  to.normals = lo.normals;
  s.texels = texel_points(mesh, s.triangulation, normals, s.scene->frame(), to);
  stats.seconds_texels = texel_clock.seconds();
  Stopwatch inside_clock;
  s.inside_tested = !lazy_inside || lo.inside_rays <= 0;
  s.inside_rays = lo.inside_rays;
  s.inside = lo.inside_rays > 0 && !lazy_inside ? mark_texels_inside(*s.scene, s.texels, lo.inside_rays)
                                                : std::vector<uint8_t>(s.texels.texels.size(), 0);
  stats.seconds_inside = inside_clock.seconds();
  const size_t K = s.texels.samples_per_texel();
  std::vector<uint32_t> keep;
  keep.reserve(s.texels.points.size());
  for (size_t g = 0; g < s.texels.texels.size(); ++g)
    if (!s.inside[g])
      for (size_t k = 0; k < K; ++k) keep.push_back(uint32_t(g * K + k));
  s.first_sample.assign(s.texels.texels.size(), UINT32_MAX);
  for (size_t g = 0, next = 0; g < s.texels.texels.size(); ++g)
    if (!s.inside[g]) {
      s.first_sample[g] = uint32_t(next);
      next += K;
    }
  s.points = keep.size() == s.texels.points.size() ? std::move(s.texels.points) : subset_points(s.texels.points, keep);
  s.texels.points = {};
  stats.samples = s.points.size();
  stats.texels = s.texels.stats;
  return s;
}

namespace {

// The inside test of the covered texels `texels` alone (indices g), as
// mark_texels_inside runs it on every texel: on each one's sample nearest
// its centre.
InsideTestResult inside_of_texels(const LightmapSamples& samples, const std::vector<uint32_t>& texels) {
  const size_t K = samples.texels.samples_per_texel();
  std::vector<uint32_t> centre(texels.size());
  for (size_t i = 0; i < texels.size(); ++i) centre[i] = samples.first_sample[texels[i]] + uint32_t(K / 2);
  InsideTestResult result;
  result.inside = samples_inside(*samples.scene, samples.points, samples.texels.triangle_normal, centre,
                                 samples.inside_rays, result.rays);
  return result;
}

// A shard of a cache lightmap holds the samples of its range of the covered
// texels (the range whose texels the gather's final pass computed there),
// and those of them found inside geometry.
void own_texel_share(const LightmapSamples& samples, const WorkShare& share, const TexelGatherStats& gather,
                     ShareStats& share_stats) {
  const auto [begin, end] = share.range(samples.texels.texels.size());
  const size_t K = samples.texels.samples_per_texel();
  for (size_t g = begin; g < end; ++g)
    for (size_t k = 0; k < K; ++k) share_stats.owned.push_back(samples.first_sample[g] + uint32_t(k));
  for (uint32_t g : gather.inside)
    if (g >= begin && g < end) share_stats.inside.push_back(g);
}

}  // namespace

std::vector<float> bake_lightmap_cache(LightmapSamples& samples, const CacheOptions& cache,
                                       const ProgressCallback& progress, CacheStats* stats, const WorkShare& share,
                                       ShareStats* share_stats) {
  Stopwatch clock;
  TexelGrid grid;
  if (!samples.inside_tested)
    grid.inside_test = [&samples](const std::vector<uint32_t>& texels) { return inside_of_texels(samples, texels); };
  grid.width = samples.texels.width;
  grid.height = samples.texels.height;
  grid.texels = &samples.texels.texels;
  grid.chart = &samples.texels.chart;
  grid.slot = &samples.texels.slot;
  grid.inside = &samples.inside;
  grid.samples_per_texel = samples.texels.samples_per_texel();
  TexelGatherOptions options;
  options.step = cache.texel_step;
  options.spread = cache.texel_spread;
  options.rays = cache.direct_rays;
  options.seed = cache.seed;
  options.max_distance = cache.max_distance;
  options.share = &share;
  TexelGatherStats gather;
  std::vector<float> values = bake_texels_adaptively(*samples.scene, grid, samples.points, options, progress, &gather);
  for (uint32_t g : gather.inside) samples.inside[g] = 1;
  samples.texels.stats.inside_texels += gather.inside.size();
  if (share.is_shard() && share_stats) own_texel_share(samples, share, gather, *share_stats);
  if (stats) {
    *stats = {};
    stats->points = samples.points.size();
    stats->texels_computed = gather.texels_computed;
    stats->texels_interpolated = gather.texels_interpolated;
    stats->texels_probed = gather.texels_probed;
    stats->texels_on_lines = gather.texels_on_lines;
    stats->rays_texels = gather.rays;
    stats->texels_inside = gather.inside.size();
    stats->seconds_texels = clock.seconds();
  }
  return values;
}

Lightmap lightmap_from_samples(const LightmapSamples& s, const std::vector<float>& accessibility, double* mean_baked) {
  const TexelPoints& tp = s.texels;
  const size_t K = tp.samples_per_texel();
  Lightmap map(tp.width, tp.height);
  double sum = 0;
  size_t baked = 0;
  for (size_t g = 0; g < tp.texels.size(); ++g) {
    uint32_t t = tp.texels[g];
    if (s.inside[g]) {
      map.state[t] = TexelState::filled;
      continue;
    }
    double texel_sum = 0;
    for (size_t k = 0; k < K; ++k) texel_sum += accessibility[s.first_sample[g] + k];
    map.value[t] = float(texel_sum / double(K));
    map.state[t] = TexelState::baked;
    sum += map.value[t];
    ++baked;
  }
  if (mean_baked) *mean_baked = baked ? sum / double(baked) : 0;
  return map;
}

BakeSummary run_lightmap_bake(const BakeJob& job) {
  const LightmapOptions& lo = job.lightmap;
  const bool shard = job.share.is_shard();
  if (!shard && !is_lightmap_path(job.output) && !is_gltf_path(job.output))
    throw file_error(ErrorCode::usage, job.output,
                     "--texels writes a lightmap: the output must end in .exr or .png, or .gltf / .glb (the input's "
                     "scene with the lightmap as occlusion texture)");
  check_lightmap_options(lo);
  ensure_not_same_file(job.input, job.output);
  ensure_writable_target(job.output);
  std::string unwrapped = lo.unwrap && !shard ? unwrapped_mesh_path(job.output) : "";
  if (!unwrapped.empty()) {
    ensure_not_same_file(job.input, unwrapped);
    ensure_writable_target(unwrapped);
  }
  if (!job.report_path.empty()) {
    ensure_not_same_file(job.input, job.report_path);
    ensure_writable_target(job.report_path);
  }

  ThreadLimit limit(job.threads);
  BakeSummary summary;
  summary.threads = limit.threads();
  LightmapStats& ls = summary.lightmap;

  PreparedInput in = prepare_input({job.input, job.subdivision, lo, job.method == BakeMethod::cache});
  Mesh& mesh = in.mesh;  // restored to the file's units before writing
  const std::vector<Vec3f>& normals = in.normals;
  LightmapSamples& samples = in.lightmap_samples;
  summary.unit = in.unit;
  summary.check = in.check;
  summary.subdivision = std::move(in.subdivision);
  ls = std::move(in.lightmap);
  summary.seconds.load = in.seconds.load;
  summary.seconds.subdivide = in.seconds.subdivide;
  summary.seconds.build = in.seconds.build;

  Stopwatch clock;
  std::vector<float> accessibility;
  if (job.merged) {
    resolve_max_distance(job, summary);
    accessibility = job.merged->values;
    for (uint32_t g : job.merged->inside) samples.inside[g] = 1;
    samples.texels.stats.inside_texels += job.merged->inside.size();
  } else if (job.method == BakeMethod::cache) {
    CacheOptions cache = job.cache;
    cache.seed = job.monte_carlo.seed;
    cache.max_distance = float(resolve_max_distance(job, summary));
    accessibility = bake_lightmap_cache(samples, cache, job.progress, &summary.cache_stats, job.share, &summary.share);
    summary.rays_traced = summary.cache_stats.rays_total();
    summary.method_stats = summary.cache_stats.as_map();
  } else {
    accessibility = bake_points(job, *samples.scene, samples.points, summary);
  }
  if (samples.inside_tested) summary.rays_traced += samples.texels.stats.inside_rays_traced;
  ls.texels.inside_texels = samples.texels.stats.inside_texels;
  summary.seconds.bake = clock.seconds();
  if (!finish_share(job, samples.points.size(), accessibility, summary)) {  // a shard, or an MPI rank but 0
    summary.check.bounds = summary.unit.to_file(summary.check.bounds);
    return summary;
  }

  clock.restart();
  Lightmap map = lightmap_from_samples(samples, accessibility, &summary.mean_accessibility);
  ls.filled_without_value = fill_marked_texels(map);
  ls.padded_texels = pad_lightmap(map, lo.padding);
  ls.seconds_assemble = clock.seconds();

  clock.restart();
  LightmapWriteOptions wo;
  wo.half = lo.half;
  wo.coverage = lo.coverage;
  wo.png_bits = lo.png_bits;
  wo.srgb = lo.srgb;
  std::string method_options = job.method == BakeMethod::cache
                                   ? fmt::format("box-size={:g} buffer-res={} cell-rays={}", job.cache.box_size,
                                                 job.cache.buffer_resolution, job.cache.buffer_cell_rays)
                                   : fmt::format("rays={}", job.monte_carlo.rays);
  wo.attributes = {
      {"aoboxVersion", AOBOX_VERSION},
      {"aoboxInput", job.input},
      {"aoboxMethod", to_string(job.method)},
      {"aoboxMethodOptions", method_options},
      {"aoboxSeed", std::to_string(job.monte_carlo.seed)},
      {"aoboxMaxDistance", std::isfinite(summary.max_distance) ? fmt::format("{:.9g}", summary.max_distance) : "inf"},
      {"aoboxTexels", std::to_string(lo.texels)},
      {"aoboxSupersample", std::to_string(lo.supersample)},
      {"aoboxNormals", to_string(lo.normals)},
      {"aoboxPadding", lo.padding == kPaddingAll ? "inf" : std::to_string(lo.padding)},
      {"aoboxUnwrap", lo.unwrap ? unwrapped : std::string("no")},
      {"aoboxValue", "accessibility, 1 = open, 0 = occluded; linear"}};
  summary.unit.restore(mesh);
  summary.check.bounds = summary.unit.to_file(summary.check.bounds);
  if (is_gltf_path(job.output))
    summary.output_notes = write_gltf_occlusion_map(job.input, job.output, encode_lightmap_png(map, wo), ls.uv_set);
  else
    write_lightmap(job.output, map, wo);
  if (!unwrapped.empty()) {
    MeshWriteOptions mo;
    mo.comment = std::string("aobox ") + AOBOX_VERSION + " --unwrap layout for " + job.output;
    write_mesh(unwrapped, mesh, normals, mo);
    ls.unwrapped_mesh = unwrapped;
  }
  summary.seconds.write = clock.seconds();
  return summary;
}

}  // namespace aobox
