// aobox command-line interface: a thin layer over the library. Parses
// options (CLI11), runs a library call, maps aobox::Error to exit codes.
#include <fmt/core.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cctype>
#include <cstdio>

#include "commands.h"
#include "core/error.h"
#include "distribute/rank_exchange.h"
#include "malloc_tunables.h"

namespace {

bool is_option_text(const std::string& arg) {
  // "-1" and "-.5" are values (a negative seed is refused by its check, not here).
  return arg.size() > 1 && arg[0] == '-' && !(std::isdigit((unsigned char)arg[1]) || arg[1] == '.');
}

const CLI::Option* find_option(const CLI::App& app, const CLI::App* command, const std::string& name) {
  if (command)
    if (const CLI::Option* o = command->get_option_no_throw(name)) return o;
  return app.get_option_no_throw(name);
}

// Whether the command (or the app) has the option `arg` names: "--rays=8",
// "-o", "-ofile" or flags run together ("-qv").
bool is_known_option(const CLI::App& app, const CLI::App* command, const std::string& arg) {
  if (arg[1] == '-') return find_option(app, command, arg.substr(0, arg.find('='))) != nullptr;
  for (size_t i = 1; i < arg.size(); ++i) {
    const CLI::Option* o = find_option(app, command, std::string{'-', arg[i]});
    if (!o) return false;
    if (o->get_type_size() > 0) return true;  // the rest is its value
  }
  return true;
}

const CLI::App* find_command(const CLI::App& app, const std::string& name) {
  for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
    if (sub->check_name(name)) return sub;
  return nullptr;
}

// CLI11 reports a missing required option before an unknown one, and an
// unknown command as "A subcommand is required". Name the word the user
// mistyped instead: the first command that is not one, or the first option
// the command does not have (empty when all are known).
std::string first_unknown_word(const CLI::App& app, int argc, char** argv) {
  const CLI::App* command = nullptr;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--") break;
    if (is_option_text(arg)) {
      if (is_known_option(app, command, arg)) continue;
      const std::string name = arg.substr(0, arg.find('='));
      return command ? fmt::format("unknown option '{}' for '{}'", name, command->get_name())
                     : fmt::format("unknown option '{}'", name);
    }
    if (command) continue;  // a value or a positional argument
    command = find_command(app, arg);
    if (!command) {
      std::string names;
      for (const CLI::App* sub : app.get_subcommands([](const CLI::App*) { return true; }))
        names += (names.empty() ? "" : ", ") + sub->get_name();
      return fmt::format("unknown command '{}' (commands: {})", arg, names);
    }
  }
  return "";
}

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

  if (std::string unknown = first_unknown_word(app, argc, argv); !unknown.empty()) {
    fmt::print(stderr, "aobox error: {}\nSee 'aobox --help'.\n", aobox::printable(unknown));
    return int(aobox::ErrorCode::usage);
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "aobox error: {}\nSee 'aobox --help'.\n", aobox::printable(e.what()));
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
    return fail(common, int(e.code()), aobox::printable(e.what()));
  } catch (const std::bad_alloc&) {
    return fail(common, int(aobox::ErrorCode::internal), "out of memory");
  } catch (const std::exception& e) {
    return fail(common, int(aobox::ErrorCode::internal), aobox::printable(e.what()));
  }
  return 0;
}
