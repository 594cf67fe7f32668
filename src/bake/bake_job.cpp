#include "bake/bake_job.h"

#include <array>
#include <cerrno>
#include <cstdlib>
#include <filesystem>
#include <utility>

#include "bake/prepare_input.h"
#include "bake/shard_part.h"
#include "core/error.h"
#include "core/parallel.h"
#include "core/timer.h"
#include "mesh/gltf_io.h"
#include "mesh/mesh_io.h"
#include "output/atomic_file.h"
#include "output/mesh_writer.h"
#include "points/sample_points.h"
#include "points/spatial_order.h"
#include "tracing/scene.h"

namespace aobox {

const char* to_string(BakeMethod method) { return method == BakeMethod::monte_carlo ? "mc" : "cache"; }

DistanceSpec parse_distance(const std::string& text) {
  DistanceSpec spec;
  if (text.empty()) return spec;
  std::string number = text;
  if (number.back() == '%') {
    spec.fraction_of_diagonal = true;
    number.pop_back();
  }
  errno = 0;
  char* end = nullptr;
  double v = std::strtod(number.c_str(), &end);
  if (number.empty() || end != number.c_str() + number.size() || errno == ERANGE || std::isnan(v))
    throw Error(ErrorCode::usage,
                "--distance '" + text +
                    "' is not a number (world units, or a percentage of the bounding-box diagonal such as 5%)");
  if (!(v > 0)) throw Error(ErrorCode::usage, "--distance must be positive, got '" + text + "'");
  spec.value = spec.fraction_of_diagonal ? v / 100.0 : v;
  return spec;
}

std::string warning_summary(const MeshCheck& c) {
  std::string s;
  auto add = [&](size_t n, const char* one, const char* many) {
    if (!n) return;
    if (!s.empty()) s += ", ";
    s += std::to_string(n) + " " + (n == 1 ? one : many);
  };
  add(c.degenerate_faces, "degenerate (zero-area) face", "degenerate (zero-area) faces");
  add(c.duplicate_vertices, "duplicate vertex", "duplicate vertices");
  add(c.unreferenced_vertices, "unreferenced vertex", "unreferenced vertices");
  add(c.non_manifold_edges, "non-manifold edge", "non-manifold edges");
  add(c.vertices_without_normal, "vertex without a usable normal (baked over the whole sphere)",
      "vertices without a usable normal (baked over the whole sphere)");
  add(c.file_normals_replaced, "unusable file normal replaced by a computed one",
      "unusable file normals replaced by computed ones");
  for (const std::string& note : c.read_notes) s += (s.empty() ? "" : ", ") + note;
  return s;
}

double resolve_max_distance(const BakeJob& job, BakeSummary& summary) {
  const double unit_distance = job.distance.resolve(summary.check.bounds.diagonal(), summary.unit);
  summary.max_distance = summary.unit.to_file(unit_distance);
  return unit_distance;
}

namespace {

// The cache's share: bake_cache splits its stages (cache/ambient_cache.h);
// a shard holds the values of its range of the points in spatial order, the
// range the cache's final stages computed.
void own_cache_share(const BakeJob& job, const SamplePoints& points, ShareStats& share_stats) {
  if (!job.share.is_shard()) return;
  const std::vector<uint32_t> order = spatial_order(points.position);
  const auto [begin, end] = job.share.range(order.size());
  share_stats.owned.assign(order.begin() + long(begin), order.begin() + long(end));
}

}  // namespace

std::vector<float> bake_points(const BakeJob& job, const TracedScene& scene, const SamplePoints& points,
                               BakeSummary& summary, CacheInspection* inspection) {
  MonteCarloOptions mc = job.monte_carlo;
  mc.max_distance = float(resolve_max_distance(job, summary));
  if (points.size() == 0) return {};
  if (job.merged) {
    if (job.merged->values.size() != points.size())
      throw file_error(ErrorCode::invalid_input, job.input,
                       "has " + std::to_string(points.size()) + " points to bake, the parts " +
                           std::to_string(job.merged->values.size()) + " (baked by another aobox?)");
    return job.merged->values;
  }
  if (job.method == BakeMethod::cache) {
    CacheOptions cache = job.cache;
    cache.seed = mc.seed;
    cache.max_distance = mc.max_distance;
    CacheStats stats;
    std::vector<float> a = bake_cache(scene, points, cache, job.progress, &stats, inspection, job.share);
    own_cache_share(job, points, summary.share);
    summary.rays_traced = stats.rays_total();
    summary.method_stats = stats.as_map();
    summary.cache_stats = stats;
    return a;
  }
  MonteCarloStats stats;
  std::vector<float> a = bake_monte_carlo_share(scene, scene.frame(), points, mc, job.share, job.progress, &stats,
                                                job.share.is_shard() ? &summary.share.owned : nullptr);
  summary.rays_traced = stats.rays_traced;
  summary.method_stats["points_without_normal"] = double(stats.points_without_normal);
  return a;
}

bool finish_share(const BakeJob& job, size_t points, const std::vector<float>& values, BakeSummary& summary) {
  const WorkShare& share = job.share;
  ShareStats& s = summary.share;
  s.ranks = share.count();
  s.points.clear();
  for (int r = 0; r < share.count(); ++r) {
    const auto [begin, end] = share.range(points, r);
    s.points.push_back(end - begin);
  }
  s.seconds = gather_from_ranks(share, summary.seconds.bake);
  if (share.is_shard()) {  // a shard knows its own time only
    s.seconds.assign(size_t(share.count()), -1.0);
    s.seconds[size_t(share.index())] = summary.seconds.bake;
  }
  if (share.exchanges()) {
    RankExchange& ranks = *share.exchange();
    const double seconds = ranks.seconds;  // before the gathers below add to it
    s.exchange_bytes = gather_from_ranks(share, double(ranks.bytes_sent + ranks.bytes_received));
    s.exchange_seconds = gather_from_ranks(share, seconds);
  }
  if (!share.is_shard()) return !share.exchanges() || share.index() == 0;
  ShardPart part;
  part.share = share.index();
  part.shares = share.count();
  part.mesh_path = std::filesystem::absolute(job.input).lexically_normal().string();
  part.mesh_checksum = file_checksum(job.input, &part.mesh_bytes);
  part.options = job_options_json(job);
  part.points = points;
  part.indices = s.owned;
  std::sort(part.indices.begin(), part.indices.end());
  for (uint32_t p : part.indices) part.values.push_back(values[p]);
  part.inside = s.inside;
  write_shard_part(job.output, part);
  return false;
}

// The outputs a job names, checked before anything is read: each a file of
// its own (a report on -o overwrote the mesh), and --cache-view only where
// there is a vertex bake to colour.
void check_job_outputs(const BakeJob& job) {
  if (job.share.is_shard()) {
    if (file_suffix(job.output) != "aobox")
      throw file_error(ErrorCode::usage, job.output,
                       "--shard writes a part: the output must end in .aobox (aobox merge joins the parts)");
    if (!job.cache_view_path.empty())
      throw Error(ErrorCode::usage, "--cache-view needs the whole bake: drop it with --shard (or bake without shards)");
  }
  if (!job.cache_view_path.empty() && job.lightmap.texels > 0)
    throw Error(ErrorCode::usage,
                "--cache-view colours a vertex bake's mesh; with --texels there is none (drop one of them)");
  const std::pair<const char*, const std::string*> extra[] = {{"--report", &job.report_path},
                                                              {"--cache-view", &job.cache_view_path}};
  for (const auto& [option, path] : extra)
    if (!path->empty()) ensure_distinct_outputs(job.output, *path, std::string(option) + " and -o");
  if (!job.report_path.empty() && !job.cache_view_path.empty())
    ensure_distinct_outputs(job.report_path, job.cache_view_path, "--report and --cache-view");
}

void check_gltf_output(const BakeJob& job) {
  if (!is_gltf_path(job.output)) return;
  if (!is_gltf_path(job.input))
    throw file_error(ErrorCode::usage, job.output,
                     "a glTF output is the input's scene written back: it needs a .gltf or .glb input (write .ply or "
                     ".obj instead)");
  if (job.subdivision.levels > 0)
    throw Error(ErrorCode::usage, "--subdivide changes the vertices a glTF output writes back: drop one of them");
  if (job.lightmap.texels > 0 && job.lightmap.unwrap)
    throw Error(ErrorCode::usage,
                "--unwrap makes UVs a glTF output would not carry: drop it, or write the lightmap as .exr or .png");
  if (job.lightmap.texels > 0 && job.lightmap.srgb)
    throw Error(ErrorCode::usage, "--srgb: a glTF occlusion texture is linear data (glTF 2.0 section 3.9.4)");
}

BakeSummary run_bake(const BakeJob& job) {
  check_job_outputs(job);
  check_gltf_output(job);
  if (job.lightmap.texels > 0) return run_lightmap_bake(job);
  const bool shard = job.share.is_shard();
  if (!shard && (file_suffix(job.output) == "exr" || file_suffix(job.output) == "png"))
    throw file_error(ErrorCode::usage, job.output, "a lightmap output needs --texels N (the lightmap resolution)");
  if (!shard && file_suffix(job.output) != "ply" && file_suffix(job.output) != "obj" && !is_gltf_path(job.output))
    throw file_error(ErrorCode::usage, job.output,
                     "unknown output format (aobox writes .ply and .obj meshes, and .gltf / .glb for a glTF input)");
  ensure_not_same_file(job.input, job.output);
  ensure_writable_target(job.output);
  if (!job.report_path.empty()) {
    ensure_not_same_file(job.input, job.report_path);
    ensure_writable_target(job.report_path);
  }
  if (!job.cache_view_path.empty()) {
    if (job.method != BakeMethod::cache)
      throw Error(ErrorCode::usage, "--cache-view shows the cache's work: it needs --method cache");
    if (file_suffix(job.cache_view_path) != "ply" && file_suffix(job.cache_view_path) != "obj")
      throw file_error(ErrorCode::usage, job.cache_view_path,
                       "unknown output format (aobox writes .ply and .obj meshes)");
    ensure_not_same_file(job.input, job.cache_view_path);
    ensure_writable_target(job.cache_view_path);
  }

  ThreadLimit limit(job.threads);
  BakeSummary summary;
  summary.threads = limit.threads();

  PreparedInput in = prepare_input({job.input, job.subdivision, {}});
  Mesh& mesh = in.mesh;  // restored to the file's units before writing
  const std::vector<Vec3f>& normals = in.normals;
  summary.unit = in.unit;
  summary.check = in.check;
  summary.subdivision = std::move(in.subdivision);
  summary.seconds.load = in.seconds.load;
  summary.seconds.subdivide = in.seconds.subdivide;
  summary.seconds.build = in.seconds.build;

  Stopwatch clock;
  if (!shard) check_mesh_fits_format(job.output, mesh);  // before the bake, not after it
  if (!job.cache_view_path.empty()) check_mesh_fits_format(job.cache_view_path, mesh);

  const MonteCarloOptions& mc = job.monte_carlo;
  CacheInspection inspection;
  std::vector<float> accessibility = bake_points(job, in.scene(), in.points(), summary, &inspection);
  summary.seconds.bake = clock.seconds();
  double sum = 0;
  for (float a : accessibility) sum += a;
  summary.mean_accessibility = accessibility.empty() ? 0 : sum / double(accessibility.size());
  if (!finish_share(job, in.points().size(), accessibility, summary)) {  // a shard, or an MPI rank but 0
    summary.check.bounds = summary.unit.to_file(summary.check.bounds);
    return summary;
  }

  clock.restart();
  MeshWriteOptions write_options;
  write_options.ascii = job.ascii;
  write_options.linear_colours = job.linear_colours;
  write_options.comment =
      std::string("aobox ") + AOBOX_VERSION + " method=" + to_string(job.method) +
      (job.method == BakeMethod::cache ? " box-size=" + std::to_string(job.cache.box_size) +
                                             " buffer-res=" + std::to_string(job.cache.buffer_resolution) +
                                             " cell-rays=" + std::to_string(job.cache.buffer_cell_rays)
                                       : " rays=" + std::to_string(mc.rays)) +
      " seed=" + std::to_string(mc.seed);
  summary.unit.restore(mesh);
  summary.check.bounds = summary.unit.to_file(summary.check.bounds);
  if (is_gltf_path(job.output))
    summary.output_notes = write_gltf_vertex_bake(job.input, job.output, accessibility);
  else
    write_baked_mesh(job.output, mesh, normals, accessibility, write_options);
  if (!job.cache_view_path.empty()) {
    // Where each value came from, as lightmapper's debug view shows where it
    // interpolated: grey = traced by the cache itself, blue = interpolated
    // from neighbouring records, red = Monte Carlo fallback, yellow = no
    // normal (sphere).
    static const std::array<unsigned char, 3> kSourceColour[4] = {
        {{200, 200, 200}}, {{60, 110, 230}}, {{230, 40, 40}}, {{240, 210, 40}}};
    MeshWriteOptions view = write_options;
    view.comment += " cache-view: grey own near field, blue shared, red fallback, yellow no normal";
    view.vertex_colours.resize(mesh.vertex_count());
    for (size_t v = 0; v < mesh.vertex_count(); ++v)
      view.vertex_colours[v] = kSourceColour[inspection.point_source[v] & 3];
    write_baked_mesh(job.cache_view_path, mesh, normals, accessibility, view);
  }
  summary.seconds.write = clock.seconds();
  return summary;
}

}  // namespace aobox
