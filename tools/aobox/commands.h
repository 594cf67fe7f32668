// The subcommands. Each registers its options on the CLI11 app and appends a
// runner that returns an exit code when its subcommand was chosen, else -1.
#pragma once

#include <functional>
#include <vector>

namespace CLI {
class App;
}

namespace aobox::cli {

struct CommonFlags {
  bool quiet = false;
  bool verbose = false;
};

using Runners = std::vector<std::function<int()>>;

void add_bake_command(CLI::App& app, const CommonFlags& common, Runners& runners);
void add_info_command(CLI::App& app, const CommonFlags& common, Runners& runners);

// Progress bar on stderr when it is a terminal and --quiet is not set.
bool want_progress(const CommonFlags& common);

}  // namespace aobox::cli
