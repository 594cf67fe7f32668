// aobox command-line interface: a thin layer over the library. Parses
// options (CLI11), runs a library call, maps aobox::Error to exit codes.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "distribute/rank_exchange.h"
#include "malloc_tunables.h"

namespace {

// One line on stderr; in an MPI job with the rank's number, and the whole
// job stopped with `code` (MPI_Abort), so that no rank waits for it and no
// output is written.
int fail(const aobox::cli::CommonFlags& common, int code, const std::string& message) {
  aobox::RankExchange* ranks = common.ranks;
  if (ranks && ranks->size() > 1) {
    fmt::print(stderr, "aobox error: rank {} of {}: {}\n", ranks->rank(), ranks->size(), message);
    std::fflush(stderr);
    ranks->abort(code);
  }
  fmt::print(stderr, "aobox error: {}\n", message);
  if (code == int(aobox::ErrorCode::usage)) fmt::print(stderr, "See 'aobox --help'.\n");
  return code;
}

}  // namespace

int main(int argc, char** argv) {
  aobox::cli::run_again_with_malloc_tunables(argv);
  // Before the parse: MPI_Init may take its own arguments out of argv.
  std::unique_ptr<aobox::RankExchange> ranks;
  try {
    ranks = aobox::join_mpi_job(argc, argv);
  } catch (const aobox::Error& e) {
    fmt::print(stderr, "aobox error: {}\n", e.what());
    return int(e.code());
  }
  CLI::App app{"aobox: ambient-occlusion baker for meshes (accessibility, 1 = open)"};
  app.set_version_flag("--version", std::string("aobox ") + AOBOX_VERSION);
  app.require_subcommand(1);
  app.fallthrough();  // -q and -v may follow the subcommand too
  aobox::cli::CommonFlags common;
  common.ranks = ranks.get();
  app.add_flag("-q,--quiet", common.quiet, "No progress bar, no warnings summary");
  app.add_flag("-v,--verbose", common.verbose, "Print statistics after each phase");

  std::vector<std::function<int()>> runners;
  aobox::cli::add_bake_command(app, common, runners);
  aobox::cli::add_info_command(app, common, runners);
  aobox::cli::add_compare_command(app, common, runners);
  aobox::cli::add_render_command(app, common, runners);
  aobox::cli::add_subdivide_command(app, common, runners);
  aobox::cli::add_sweep_command(app, common, runners);
  aobox::cli::add_merge_command(app, common, runners);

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
    // Only a bake shares its work among ranks; any other command would run
    // once per rank, each writing the same files.
    if (common.ranks && common.ranks->size() > 1 && !app.got_subcommand("bake"))
      throw aobox::Error(aobox::ErrorCode::usage, "only `aobox bake` runs under mpirun (N ranks, one bake)");
    for (auto& run : runners)
      if (int rc = run(); rc >= 0) return rc;
  } catch (const aobox::Error& e) {
    return fail(common, int(e.code()), e.what());
  } catch (const std::bad_alloc&) {
    return fail(common, int(aobox::ErrorCode::internal), "out of memory");
  } catch (const std::exception& e) {
    return fail(common, int(aobox::ErrorCode::internal), e.what());
  }
  return 0;
}
