// Adapter: nlohmann::json for the part files' header and the job's options.
#include "bake/shard_part.h"

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bake/bake_job.h"
#include "cache/cache_option_table.h"
#include "cache/cache_options_json.h"
#include "core/error.h"
#include "output/atomic_file.h"

namespace aobox {

namespace {

constexpr char kMagic[8] = {'A', 'O', 'B', 'O', 'X', 'P', 'R', 'T'};
// A header longer than this is not one aobox wrote (it is a few hundred bytes).
constexpr uint64_t kMaxHeaderBytes = uint64_t(1) << 20;

nlohmann::json lightmap_options_json(const LightmapOptions& o) {
  return {{"texels", o.texels},           {"padding", o.padding},        {"half", o.half},
          {"coverage", o.coverage},       {"png_bits", o.png_bits},      {"srgb", o.srgb},
          {"supersample", o.supersample}, {"normals", int(o.normals)},   {"uv_set", o.uv_set},
          {"unwrap", o.unwrap},           {"inside_rays", o.inside_rays}};
}

void read_lightmap_options(const nlohmann::json& j, LightmapOptions& o) {
  o.texels = j.at("texels");
  o.padding = j.at("padding");
  o.half = j.at("half");
  o.coverage = j.at("coverage");
  o.png_bits = j.at("png_bits");
  o.srgb = j.at("srgb");
  o.supersample = j.at("supersample");
  o.normals = TexelNormals(int(j.at("normals")));
  o.uv_set = j.at("uv_set");
  o.unwrap = j.at("unwrap");
  o.inside_rays = j.at("inside_rays");
}

template <class T>
void write_array(std::FILE* f, const std::vector<T>& v, const std::string& path) {
  if (!v.empty() && std::fwrite(v.data(), sizeof(T), v.size(), f) != v.size())
    throw file_error(ErrorCode::io, path, "could not be written");
}

template <class T>
void read_array(std::ifstream& in, std::vector<T>& v, uint64_t count, const std::string& path) {
  v.resize(size_t(count));
  if (count && !in.read(reinterpret_cast<char*>(v.data()), std::streamsize(count * sizeof(T))))
    throw file_error(ErrorCode::invalid_input, path, "is a truncated aobox part");
}

}  // namespace

std::string file_checksum(const std::string& path, uint64_t* bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be read");
  uint64_t hash = 14695981039346656037ull, size = 0;  // FNV-1a 64 offset basis and prime
  std::vector<char> block(1 << 16);
  while (in.read(block.data(), std::streamsize(block.size())) || in.gcount() > 0) {
    for (std::streamsize i = 0; i < in.gcount(); ++i) hash = (hash ^ uint8_t(block[size_t(i)])) * 1099511628211ull;
    size += uint64_t(in.gcount());
  }
  if (bytes) *bytes = size;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  return hex;
}

std::string job_options_json(const BakeJob& job) {
  const SubdivisionOptions& s = job.subdivision;
  nlohmann::json j = {
      {"method", to_string(job.method)},
      {"rays", job.monte_carlo.rays},
      {"seed", job.monte_carlo.seed},
      {"cache", cache_options_json(job.cache)},
      {"distance",
       {{"value", std::isfinite(job.distance.value) ? nlohmann::json(job.distance.value) : nlohmann::json(nullptr)},
        {"fraction_of_diagonal", job.distance.fraction_of_diagonal}}},
      {"ascii", job.ascii},
      {"linear_colours", job.linear_colours},
      {"subdivision",
       {{"levels", s.levels},
        {"scheme", int(s.scheme)},
        {"boundary", int(s.boundary)},
        {"limit", s.limit},
        {"max_faces", s.max_faces}}},
      {"lightmap", lightmap_options_json(job.lightmap)}};
  return j.dump();
}

void apply_job_options(const std::string& options_json, const std::string& source, BakeJob& job) {
  try {
    const nlohmann::json j = nlohmann::json::parse(options_json);
    job.method = j.at("method") == "cache" ? BakeMethod::cache : BakeMethod::monte_carlo;
    job.monte_carlo.rays = j.at("rays");
    job.monte_carlo.seed = j.at("seed");
    for (const CacheOptionSpec& spec : cache_option_table()) spec.set(job.cache, j.at("cache").at(spec.name));
    const nlohmann::json& d = j.at("distance");
    job.distance.value = d.at("value").is_null() ? INFINITY : double(d.at("value"));
    job.distance.fraction_of_diagonal = d.at("fraction_of_diagonal");
    job.ascii = j.at("ascii");
    job.linear_colours = j.at("linear_colours");
    const nlohmann::json& s = j.at("subdivision");
    job.subdivision.levels = s.at("levels");
    job.subdivision.scheme = SubdivisionScheme(int(s.at("scheme")));
    job.subdivision.boundary = SubdivisionBoundary(int(s.at("boundary")));
    job.subdivision.limit = s.at("limit");
    job.subdivision.max_faces = s.at("max_faces");
    read_lightmap_options(j.at("lightmap"), job.lightmap);
  } catch (const nlohmann::json::exception& e) {
    throw file_error(ErrorCode::invalid_input, source, std::string("has malformed bake options: ") + e.what());
  }
}

void write_shard_part(const std::string& path, const ShardPart& part) {
  nlohmann::json header = {
      {"format", "aobox-part"},
      {"version", kShardPartVersion},
      {"share", part.share},
      {"shares", part.shares},
      {"mesh", {{"path", part.mesh_path}, {"bytes", part.mesh_bytes}, {"fnv1a64", part.mesh_checksum}}},
      {"options", nlohmann::json::parse(part.options)},
      {"points", part.points},
      {"values", part.values.size()},
      {"inside", part.inside.size()}};
  const std::string text = header.dump();
  const uint64_t length = text.size();
  AtomicOutputFile out(path);
  std::FILE* f = std::fopen(out.temp_path().c_str(), "wb");
  if (!f) throw file_error(ErrorCode::io, path, "could not be written");
  bool ok = std::fwrite(kMagic, 1, sizeof kMagic, f) == sizeof kMagic &&
            std::fwrite(&length, sizeof length, 1, f) == 1 &&
            std::fwrite(text.data(), 1, text.size(), f) == text.size();
  try {
    if (!ok) throw file_error(ErrorCode::io, path, "could not be written");
    write_array(f, part.indices, path);
    write_array(f, part.values, path);
    write_array(f, part.inside, path);
  } catch (...) {
    std::fclose(f);
    throw;
  }
  if (std::fclose(f) != 0) throw file_error(ErrorCode::io, path, "could not be written");
  out.commit();
}

ShardPart read_shard_part(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, "cannot be read");
  char magic[sizeof kMagic];
  uint64_t length = 0;
  if (!in.read(magic, sizeof magic) || std::memcmp(magic, kMagic, sizeof kMagic) != 0 ||
      !in.read(reinterpret_cast<char*>(&length), sizeof length) || length > kMaxHeaderBytes)
    throw file_error(ErrorCode::invalid_input, path, "is not an aobox part (aobox bake --shard i/N writes them)");
  std::string text(size_t(length), '\0');
  if (!in.read(text.data(), std::streamsize(length)))
    throw file_error(ErrorCode::invalid_input, path, "is a truncated aobox part");
  ShardPart part;
  uint64_t values = 0, inside = 0;
  try {
    const nlohmann::json h = nlohmann::json::parse(text);
    if (h.at("format") != "aobox-part" || h.at("version") != kShardPartVersion)
      throw file_error(
          ErrorCode::invalid_input, path,
          "is an aobox part of another version (this aobox reads version " + std::to_string(kShardPartVersion) + ")");
    part.share = h.at("share");
    part.shares = h.at("shares");
    part.mesh_path = h.at("mesh").at("path");
    part.mesh_bytes = h.at("mesh").at("bytes");
    part.mesh_checksum = h.at("mesh").at("fnv1a64");
    part.options = h.at("options").dump();
    part.points = h.at("points");
    values = h.at("values");
    inside = h.at("inside");
  } catch (const nlohmann::json::exception& e) {
    throw file_error(ErrorCode::invalid_input, path, std::string("has a malformed header: ") + e.what());
  }
  if (values > part.points || inside > part.points)
    throw file_error(ErrorCode::invalid_input, path, "holds more values than the bake has points");
  read_array(in, part.indices, values, path);
  read_array(in, part.values, values, path);
  read_array(in, part.inside, inside, path);
  return part;
}

namespace {

// The first part is the reference; every other must describe the same bake.
void check_part_agrees(const ShardPart& first, const std::string& first_path, const ShardPart& part,
                       const std::string& path) {
  auto foreign = [&](const std::string& what) {
    return file_error(ErrorCode::invalid_input, path, "is a part of another bake than " + first_path + ": " + what);
  };
  if (part.mesh_checksum != first.mesh_checksum || part.mesh_bytes != first.mesh_bytes)
    throw foreign("another mesh (" + part.mesh_path + ", checksum " + part.mesh_checksum + ")");
  if (part.options != first.options) throw foreign("other bake options");
  if (part.shares != first.shares || part.points != first.points)
    throw foreign("split into " + std::to_string(part.shares) + " shares, not " + std::to_string(first.shares));
}

}  // namespace

MergedParts merge_shard_parts(const std::vector<ShardPart>& parts, const std::vector<std::string>& paths) {
  if (parts.empty()) throw Error(ErrorCode::usage, "aobox merge needs the parts to merge");
  const ShardPart& first = parts[0];
  std::vector<int> seen(size_t(std::max(first.shares, 1)), -1);
  for (size_t k = 0; k < parts.size(); ++k) {
    check_part_agrees(first, paths[0], parts[k], paths[k]);
    const int s = parts[k].share;
    if (s < 0 || s >= first.shares) throw file_error(ErrorCode::invalid_input, paths[k], "names no share of the bake");
    if (seen[size_t(s)] >= 0)
      throw file_error(ErrorCode::invalid_input, paths[k],
                       "duplicates share " + std::to_string(s) + "/" + std::to_string(first.shares) + " of " +
                           paths[size_t(seen[size_t(s)])]);
    seen[size_t(s)] = int(k);
  }
  for (int s = 0; s < first.shares; ++s)
    if (seen[size_t(s)] < 0)
      throw Error(ErrorCode::invalid_input, "share " + std::to_string(s) + "/" + std::to_string(first.shares) +
                                                " is missing (aobox bake --shard " + std::to_string(s) + "/" +
                                                std::to_string(first.shares) + " writes it)");
  MergedParts merged;
  merged.values.assign(size_t(first.points), 0.0f);
  std::vector<uint8_t> have(size_t(first.points), 0);
  for (size_t k = 0; k < parts.size(); ++k) {
    for (size_t i = 0; i < parts[k].indices.size(); ++i) {
      const uint32_t p = parts[k].indices[i];
      if (p >= first.points || have[p])
        throw file_error(ErrorCode::invalid_input, paths[k], "holds a point another part holds, or none of the bake's");
      have[p] = 1;
      merged.values[p] = parts[k].values[i];
    }
    merged.inside.insert(merged.inside.end(), parts[k].inside.begin(), parts[k].inside.end());
  }
  std::sort(merged.inside.begin(), merged.inside.end());
  return merged;
}

}  // namespace aobox
