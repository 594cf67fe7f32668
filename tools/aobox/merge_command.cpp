// `aobox merge part_*.aobox -o OUT`: the output of a bake split with
// --shard i/N, from its parts (bake/shard_part.h, docs/scaling.md).
#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <memory>

#include "bake/bake_job.h"
#include "bake/shard_part.h"
#include "commands.h"
#include "core/error.h"

namespace aobox::cli {

namespace {

struct MergeArgs {
  std::vector<std::string> parts;
  std::string output;
  int threads = 0;
};

// The bake the parts describe, checked against the mesh as it is now.
BakeJob job_of_parts(const std::vector<ShardPart>& parts, const MergeArgs& args) {
  BakeJob job;
  job.input = parts[0].mesh_path;
  job.output = args.output;
  job.threads = args.threads;
  apply_job_options(parts[0].options, args.parts[0], job);
  uint64_t bytes = 0;
  if (file_checksum(job.input, &bytes) != parts[0].mesh_checksum || bytes != parts[0].mesh_bytes)
    throw file_error(ErrorCode::invalid_input, job.input, "changed since the parts were baked (its checksum differs)");
  return job;
}

int run_merge(const MergeArgs& args, const CommonFlags& common) {
  std::vector<ShardPart> parts;
  for (const std::string& path : args.parts) parts.push_back(read_shard_part(path));
  const MergedParts merged = merge_shard_parts(parts, args.parts);
  BakeJob job = job_of_parts(parts, args);
  job.merged = &merged;
  BakeSummary s = run_bake(job);
  if (common.verbose)
    fmt::print(stderr, "aobox merge: {} parts, {} values -> {}; mean accessibility {:.4f}\n", parts.size(),
               merged.values.size(), job.output, s.mean_accessibility);
  return 0;
}

}  // namespace

void add_merge_command(CLI::App& app, const CommonFlags& common, Runners& runners) {
  auto args = std::make_shared<MergeArgs>();
  CLI::App* cmd = app.add_subcommand(
      "merge", "Join the parts of a bake split with `bake --shard i/N` into the output the single-process bake writes");
  cmd->add_option("parts", args->parts, "The part files (every share once)")->required();
  cmd->add_option("-o,--output", args->output, "Output: what `bake -o` would write (.ply/.obj, or .exr/.png)")
      ->required();
  cmd->add_option("--threads", args->threads, "Worker threads for loading the mesh again (0 = all cores)")
      ->check(CLI::Range(0, 1024))
      ->capture_default_str();
  runners.push_back([cmd, args, &common]() -> int {
    if (!*cmd) return -1;
    return run_merge(*args, common);
  });
}

}  // namespace aobox::cli
