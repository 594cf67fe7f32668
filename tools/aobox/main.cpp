// aobox command-line interface: a thin layer over the library. Parses
// options (CLI11), runs a library call, maps aobox::Error to exit codes.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <fmt/core.h>

#include "commands.h"
#include "malloc_tunables.h"
#include "core/error.h"

int main(int argc, char** argv) {
  aobox::cli::run_again_with_malloc_tunables(argv);
  CLI::App app{"aobox: ambient-occlusion baker for meshes (accessibility, 1 = open)"};
  app.set_version_flag("--version", std::string("aobox ") + AOBOX_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // -q and -v may follow the subcommand too
  aobox::cli::CommonFlags common;
  app.add_flag("-q,--quiet", common.quiet, "No progress bar, no warnings summary");
  app.add_flag("-v,--verbose", common.verbose, "Print statistics after each phase");

  std::vector<std::function<int()>> runners;
  aobox::cli::add_bake_command(app, common, runners);
  aobox::cli::add_info_command(app, common, runners);
  aobox::cli::add_compare_command(app, common, runners);
  aobox::cli::add_render_command(app, common, runners);
  aobox::cli::add_subdivide_command(app, common, runners);
  aobox::cli::add_sweep_command(app, common, runners);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "aobox error: {}\nSee 'aobox --help'.\n", e.what());
    return int(aobox::ErrorCode::usage);
  }

  try {
    for (auto& run : runners)
      if (int rc = run(); rc >= 0) return rc;
  } catch (const aobox::Error& e) {
    fmt::print(stderr, "aobox error: {}\n", e.what());
    if (e.code() == aobox::ErrorCode::usage) fmt::print(stderr, "See 'aobox --help'.\n");
    return int(e.code());
  } catch (const std::bad_alloc&) {
    fmt::print(stderr, "aobox error: out of memory\n");
    return int(aobox::ErrorCode::internal);
  } catch (const std::exception& e) {
    fmt::print(stderr, "aobox error: {}\n", e.what());
    return int(aobox::ErrorCode::internal);
  }
  return 0;
}
