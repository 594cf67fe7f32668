// The subcommands. Each registers its options on the CLI11 app and appends a
// runner that returns an exit code when its subcommand was chosen, else -1.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "subdivision/subdivision.h"

namespace CLI {
class App;
}
namespace aobox {
struct LightmapOptions;
class RankExchange;
}  // namespace aobox

namespace aobox::cli {

struct CommonFlags {
  bool quiet = false;
  bool verbose = false;
  // The MPI job's ranks when mpirun started aobox (built with MPI), else null.
  RankExchange* ranks = nullptr;
  // Whether this process prints: not a rank other than 0.
  bool speaks() const;
};

using Runners = std::vector<std::function<int()>>;

void add_bake_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_info_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_compare_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_render_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_subdivide_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_sweep_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_merge_command(CLI::App& app, const CommonFlags& common, Runners& runners);

// --scheme, --boundary, --limit and --max-faces, shared by `subdivide` and
// `bake --subdivide` (subdivide_command.cpp).
struct SubdivisionCliArgs {
  std::string scheme = "auto";
  std::string boundary = "corner";
  SubdivisionOptions options;  // limit, max_faces
  SubdivisionOptions resolve(int levels) const;
};
void add_subdivision_options(CLI::App& cmd, SubdivisionCliArgs& args);
// Per-level counts, time and memory on stderr (-v).
void print_subdivision_stats(const std::string& input, const SubdivisionStats& stats);

// --texels, --supersample, --normals, --uv-set and --unwrap: what makes a
// lightmap's texel samples, shared by `bake` and `sweep` (bake_command.cpp).
// The options bind to `options`; resolve() sets what needs parsing.
struct TexelCliArgs {
  std::string normals = "smooth";
  std::string uv_set = "auto";
  void resolve(LightmapOptions& options) const;
};
void add_texel_options(CLI::App& cmd, LightmapOptions& options, TexelCliArgs& args);

// Progress bar on stderr when it is a terminal and --quiet is not set.
bool want_progress(const CommonFlags& common);

}  // namespace aobox::cli
