// Adapter: nlohmann::json for the bake report.
#include <cstdlib>
#include <nlohmann/json.hpp>

#include "bake/bake_job.h"
#include "cache/cache_options_json.h"

namespace aobox {

namespace {
nlohmann::json number_or_null(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

nlohmann::json subdivision_json(const SubdivisionOptions& o, const SubdivisionStats& s) {
  nlohmann::json levels = nlohmann::json::array();
  for (const SubdivisionLevelStats& l : s.levels)
    levels.push_back({{"level", l.level},
                      {"faces", l.faces},
                      {"vertices", l.vertices},
                      {"interpolate_seconds", l.seconds},
                      {"bytes_estimate", l.bytes}});
  return {{"levels", o.levels},
          {"scheme", to_string(s.scheme)},
          {"boundary", to_string(o.boundary)},
          {"limit", o.limit},
          {"max_faces", o.max_faces},
          {"topology_seconds", s.topology_seconds},
          {"limit_seconds", s.limit_seconds},
          {"output_seconds", s.output_seconds},
          {"total_seconds", s.total_seconds},
          {"peak_bytes_estimate", s.peak_bytes},
          {"limit_normal_fallbacks", s.limit_normal_fallbacks},
          {"warnings", s.warnings},
          {"per_level", levels}};
}
// Per MPI rank (or, for a shard, per share): its share of the points, and
// with MPI the seconds of its bake phase and the bytes it exchanged.
nlohmann::json share_json(const BakeJob& job, const ShareStats& share) {
  nlohmann::json ranks = nlohmann::json::array();
  for (size_t r = 0; r < share.points.size(); ++r) {
    nlohmann::json rank = {{"rank", r}, {"points", share.points[r]}};
    if (r < share.seconds.size() && share.seconds[r] >= 0) rank["seconds"] = share.seconds[r];
    if (r < share.exchange_bytes.size()) rank["exchange_bytes"] = share.exchange_bytes[r];
    if (r < share.exchange_seconds.size()) rank["exchange_seconds"] = share.exchange_seconds[r];
    if (job.share.is_shard()) rank["this_shard"] = int(r) == job.share.index();
    ranks.push_back(rank);
  }
  return ranks;
}

}  // namespace

std::string bake_report_json(const BakeJob& job, const BakeSummary& s) {
  nlohmann::json j;
  j["aobox_version"] = AOBOX_VERSION;
  j["input"] = job.input;
  j["output"] = job.output;
  j["options"] = {{"method", to_string(job.method)},
                  {"rays", job.monte_carlo.rays},
                  {"cache", cache_options_json(job.cache)},
                  {"seed", job.monte_carlo.seed},
                  {"threads", s.threads},
                  {"max_distance_world", number_or_null(s.max_distance)},
                  {"ascii", job.ascii},
                  {"subdivide", job.subdivision.levels}};
  const MeshCheck& c = s.check;
  j["mesh"] = {{"vertices", c.vertices},
               {"faces", c.faces},
               {"triangles", c.triangles},
               {"non_triangle_faces", c.non_triangle_faces},
               {"components", c.components},
               {"boundary_edges", c.boundary_edges},
               {"has_file_normals", c.has_file_normals},
               {"has_uvs", c.has_texcoords},
               {"bounds_min", {c.bounds.lo.x, c.bounds.lo.y, c.bounds.lo.z}},
               {"bounds_max", {c.bounds.hi.x, c.bounds.hi.y, c.bounds.hi.z}},
               {"warnings",
                {{"degenerate_faces", c.degenerate_faces},
                 {"duplicate_vertices", c.duplicate_vertices},
                 {"unreferenced_vertices", c.unreferenced_vertices},
                 {"non_manifold_edges", c.non_manifold_edges},
                 {"vertices_without_normal", c.vertices_without_normal},
                 {"file_normals_replaced", c.file_normals_replaced},
                 {"read_notes", c.read_notes}}}};
  j["rays_traced"] = s.rays_traced;
  // The malloc tunables the bake ran with: the CLI asks for transparent huge
  // pages and for freed memory to be kept (tools/aobox/malloc_tunables.cpp),
  // which changes the load, subdivision and build times a lot
  // (docs/performance.md), so a report says whether they were on.
  const char* tunables = std::getenv("GLIBC_TUNABLES");
  j["glibc_tunables"] = tunables ? nlohmann::json(tunables) : nlohmann::json(nullptr);
  j["seconds"] = {{"load", s.seconds.load}, {"subdivide", s.seconds.subdivide}, {"build", s.seconds.build},
                  {"bake", s.seconds.bake}, {"write", s.seconds.write},         {"total", s.seconds.total()}};
  if (job.subdivision.levels > 0) j["subdivision"] = subdivision_json(job.subdivision, s.subdivision);
  j["mean_accessibility"] = s.mean_accessibility;
  if (job.lightmap.texels > 0) {
    const LightmapOptions& o = job.lightmap;
    const LightmapStats& l = s.lightmap;
    const TexelStats& t = l.texels;
    j["lightmap"] = {
        {"texels", o.texels},
        {"padding", o.padding == kPaddingAll ? nlohmann::json("inf") : nlohmann::json(o.padding)},
        {"half", o.half},
        {"coverage", o.coverage},
        {"png_bits", o.png_bits},
        {"srgb", o.srgb},
        {"supersample", o.supersample},
        {"normals", to_string(o.normals)},
        {"uv_set", l.uv_set},  // the set baked with (the option may say auto)
        {"unwrap", o.unwrap},
        {"unwrapped_mesh", l.unwrapped_mesh.empty() ? nlohmann::json(nullptr) : nlohmann::json(l.unwrapped_mesh)},
        {"unwrap_charts", l.unwrap.charts},
        {"covered_texels", t.covered_texels},
        {"centre_outside_texels", t.centre_outside_texels},
        {"overlapping_texels", t.overlapping_texels},
        {"corners_outside_unit", t.corners_outside_unit},
        {"triangles_without_uv", t.triangles_without_uv},
        {"triangles_degenerate_uv", t.triangles_degenerate_uv},
        {"charts", t.charts},
        {"seam_edges", t.seam_edges},
        {"seam_links", t.seam_links},
        {"inside_texels", t.inside_texels},
        {"inside_without_value", l.filled_without_value},
        {"padded_texels", l.padded_texels},
        {"samples", l.samples},
        {"seconds",
         {{"unwrap", l.seconds_unwrap},
          {"texels", l.seconds_texels},
          {"inside", l.seconds_inside},
          {"assemble", l.seconds_assemble}}}};
  }
  j["ranks"] = s.share.ranks;
  j["per_rank"] = share_json(job, s.share);
  nlohmann::json stats = nlohmann::json::object();
  for (const auto& [key, value] : s.method_stats) stats[key] = value;
  j["method_stats"] = stats;
  return j.dump(2) + "\n";
}

}  // namespace aobox
