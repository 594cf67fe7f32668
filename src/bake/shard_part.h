// Farm shards (`aobox bake --shard i/N -o part_i.aobox`) and their merge
// (`aobox merge part_*.aobox -o OUT`), docs/scaling.md. A part holds the
// values of share i of the points (a contiguous range of them in spatial
// order; for cache lightmaps, of the covered texels) with what identifies
// the bake: the mesh's size and checksum and every option that decides the
// output's bytes. The merge checks that the parts agree, rebuilds the job
// from the options, loads the mesh again and writes the output from the
// parts' values instead of baking: the bytes of the single-process bake.
//
// Part format, version 1 (little-endian):
//   8 bytes    "AOBOXPRT"
//   u64        H, the header's length
//   H bytes    JSON header: format "aobox-part", version 1, share, shares,
//              mesh {path, bytes, fnv1a64}, options {...}, points (the
//              bake's total), values V, inside I
//   V x u32    the points (samples) whose values the part holds, ascending
//   V x f32    their values
//   I x u32    cache lightmaps: covered texels of the share found inside geometry
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aobox {

struct BakeJob;

struct ShardPart {
  int share = 0, shares = 1;
  std::string mesh_path;  // absolute
  uint64_t mesh_bytes = 0;
  std::string mesh_checksum;  // FNV-1a 64 of the file's bytes, hex
  std::string options;        // canonical JSON (job_options_json)
  uint64_t points = 0;        // points (samples) of the whole bake
  std::vector<uint32_t> indices;
  std::vector<float> values;
  std::vector<uint32_t> inside;
};

// What the merge hands the bake in place of baking: a value per point, and
// the covered texels the cache's lazy inside test found inside geometry.
struct MergedParts {
  std::vector<float> values;
  std::vector<uint32_t> inside;
};

constexpr int kShardPartVersion = 1;

// The FNV-1a 64 checksum of a file's bytes, in hex; `bytes` gets its size.
// Throws aobox::Error (io).
std::string file_checksum(const std::string& path, uint64_t* bytes);

// Every option of `job` that decides the output's bytes, as canonical JSON
// (not the paths, threads, report or share).
std::string job_options_json(const BakeJob& job);
// The job those options describe, baking `input` (throws invalid_input on a malformed text).
void apply_job_options(const std::string& options_json, const std::string& source, BakeJob& job);

// Through an AtomicOutputFile. Throws aobox::Error (io).
void write_shard_part(const std::string& path, const ShardPart& part);
// Throws aobox::Error: io when unreadable, invalid_input when not a part.
ShardPart read_shard_part(const std::string& path);

// Checks that the parts belong to one bake (same mesh, same options, same
// share count), that every share is present once and every point once.
// Throws aobox::Error (invalid_input) with a one-line message naming the part.
MergedParts merge_shard_parts(const std::vector<ShardPart>& parts, const std::vector<std::string>& paths);

}  // namespace aobox
