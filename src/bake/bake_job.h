// One bake from file to file: load -> check -> build -> bake -> write, with
// the statistics a report needs. The CLI is a thin layer over this.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "bake/lightmap_bake.h"
#include "cache/ambient_cache.h"
#include "core/progress.h"
#include "distribute/work_share.h"
#include "mesh/mesh_check.h"
#include "mesh/unit_frame.h"
#include "reference/monte_carlo.h"
#include "subdivision/subdivision.h"

namespace aobox {

struct MergedParts;  // bake/shard_part.h

enum class BakeMethod { monte_carlo, cache };
const char* to_string(BakeMethod method);

// Maximum ray distance as given by the user: world units, or a fraction of the
// bounding-box diagonal ("5%"). Empty = unbounded.
struct DistanceSpec {
  double value = INFINITY;
  bool fraction_of_diagonal = false;
  // In the unit frame's units (what the bakers take), from the mesh's diagonal
  // in those units: a fraction of it, or world units scaled by the frame.
  double resolve(double unit_diagonal, const UnitFrame& unit) const {
    return fraction_of_diagonal ? value * unit_diagonal : unit.to_unit(value);
  }
};
// Throws aobox::Error (usage) on a malformed, negative or zero distance.
DistanceSpec parse_distance(const std::string& text);

struct BakeJob {
  std::string input;
  std::string output;           // .ply, .obj, or for a glTF input .gltf / .glb
  std::string report_path;      // optional JSON report
  std::string cache_view_path;  // --method cache: optional .ply/.obj coloured by where each value came from
  BakeMethod method = BakeMethod::monte_carlo;
  MonteCarloOptions monte_carlo;  // rays, seed (max_distance is set from `distance`)
  CacheOptions cache;             // --method cache: preset and overrides (seed, max_distance set from the job)
  DistanceSpec distance;
  int threads = 0;  // 0 = all hardware threads
  bool ascii = false;
  bool linear_colours = false;     // mesh output: grey colours = ao itself (default: sRGB-encoded ao)
  SubdivisionOptions subdivision;  // applied right after loading; levels 0 = off
  LightmapOptions lightmap;        // texels > 0: a lightmap bake, output .exr or .png
  ProgressCallback progress;       // may be empty
  // Which part of the work this process does (distribute/work_share.h): with
  // MPI ranks rank 0 writes the outputs; a shard writes its part to `output`.
  WorkShare share;
  // `aobox merge`: the values of the parts (bake/shard_part.h) instead of a bake.
  const MergedParts* merged = nullptr;
};

struct PhaseTimes {
  double load = 0, subdivide = 0, build = 0, bake = 0, write = 0;
  double total() const { return load + subdivide + build + bake + write; }
};

// How the bake was shared (the report's "ranks" and "per_rank").
struct ShareStats {
  int ranks = 1;                         // MPI ranks, or shards
  std::vector<uint64_t> points;          // per rank: the points (samples) of its share
  std::vector<double> seconds;           // per rank: its bake phase
  std::vector<double> exchange_bytes;    // per rank: bytes it sent and received
  std::vector<double> exchange_seconds;  // per rank: seconds in the exchanges (transfer and waiting)
  // Shards: the points (samples) whose values this part holds, and for cache
  // lightmaps the covered texels of the share found inside geometry.
  std::vector<uint32_t> owned, inside;
};

struct BakeSummary {
  MeshCheck check;
  PhaseTimes seconds;
  uint64_t rays_traced = 0;
  double max_distance = INFINITY;  // world units
  // The frame the bake traced in (mesh/unit_frame.h); check.bounds are in it
  // during the bake and in file units in the finished summary.
  UnitFrame unit;
  int threads = 0;
  std::map<std::string, double> method_stats;  // method-specific counters, as the JSON report names them
  CacheStats cache_stats;                      // --method cache: the same counters, by field
  SubdivisionStats subdivision;                // per level; empty levels when off
  double mean_accessibility = 0;
  LightmapStats lightmap;                 // lightmap bakes only
  std::vector<std::string> output_notes;  // what a glTF writer chose, one sentence each, for the log
  ShareStats share;
};

// Throws aobox::Error (usage) unless a glTF output (.gltf, .glb) can write
// the job back: the input is glTF, its vertices are kept (no --subdivide)
// and, for a lightmap, its UVs and colours are (no --unwrap, no --srgb).
void check_gltf_output(const BakeJob& job);

// The job's maximum distance in the unit frame's units (what the bakers
// take); sets summary.max_distance in the file's units.
double resolve_max_distance(const BakeJob& job, BakeSummary& summary);

// The bake phase shared by vertex and lightmap bakes: runs the job's method
// over `points`, filling rays_traced, max_distance and method_stats.
class TracedScene;
struct SamplePoints;
std::vector<float> bake_points(const BakeJob& job, const TracedScene& scene, const SamplePoints& points,
                               BakeSummary& summary, CacheInspection* inspection = nullptr);

// After the bake phase: the share's per-rank statistics; for a shard its
// part file written to job.output. Returns whether this process writes the
// job's outputs (one process, or MPI rank 0, or a merge).
bool finish_share(const BakeJob& job, size_t points, const std::vector<float>& values, BakeSummary& summary);

// Runs the whole job. Throws aobox::Error; on error no output file exists.
BakeSummary run_bake(const BakeJob& job);
// The lightmap mode of run_bake (job.lightmap.texels > 0), lightmap_bake.cpp.
BakeSummary run_lightmap_bake(const BakeJob& job);

// The JSON report of a finished bake (version, options, counts, rays, phases).
std::string bake_report_json(const BakeJob& job, const BakeSummary& summary);

// "3 degenerate faces, 1 non-manifold edge", or "" when the mesh is clean.
std::string warning_summary(const MeshCheck& check);

}  // namespace aobox
