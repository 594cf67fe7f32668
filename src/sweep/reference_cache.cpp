#include "sweep/reference_cache.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/sampling.h"
#include "output/atomic_file.h"

namespace aobox {

namespace {

// File layout, little-endian as written by this machine (the cache is a
// local file, never shared between machines):
//   8 bytes magic, u32 format version, u32 description length, description,
//   u64 point count, f64 bake seconds, i32 threads, u32 subset size,
//   u32 subset[n], f32 values[n].
constexpr char kMagic[8] = {'A', 'O', 'B', 'X', 'R', 'E', 'F', '\0'};
// Bump when the layout changes; old files are then recomputed.
constexpr uint32_t kFormatVersion = 1;
// Reading 1 MiB at a time keeps hashing a large mesh file at disk speed
// without holding it in memory.
constexpr size_t kHashChunkBytes = size_t(1) << 20;

template <typename T>
void put(std::string& out, const T& v) {
  out.append(reinterpret_cast<const char*>(&v), sizeof(T));
}

template <typename T>
bool get(std::istream& in, T& v) {
  return bool(in.read(reinterpret_cast<char*>(&v), sizeof(T)));
}

uint64_t hash_bytes(uint64_t h, const unsigned char* data, size_t n) {
  size_t i = 0;
  for (; i + 8 <= n; i += 8) {
    uint64_t word;
    std::memcpy(&word, data + i, 8);
    h = hash_combine(h, word);
  }
  if (i < n) {
    uint64_t word = 0;
    std::memcpy(&word, data + i, n - i);
    h = hash_combine(h, word ^ (uint64_t(n - i) << 56));
  }
  return h;
}

}  // namespace

uint64_t hash_file_content(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw file_error(ErrorCode::io, path, std::string("cannot be read: ") + std::strerror(errno));
  std::vector<unsigned char> buffer(kHashChunkBytes);
  // Each chunk but the last is full, so hashing chunk by chunk equals hashing
  // the whole file's words in one pass.
  uint64_t h = 0x6a09e667f3bcc908ull;  // any fixed start; the first 64 bits of sqrt(2)'s fraction
  uint64_t total = 0;
  while (in) {
    in.read(reinterpret_cast<char*>(buffer.data()), std::streamsize(buffer.size()));
    size_t got = size_t(in.gcount());
    h = hash_bytes(h, buffer.data(), got);
    total += got;
    if (got < buffer.size()) break;
  }
  if (in.bad()) throw file_error(ErrorCode::io, path, "read error while hashing");
  return hash_combine(h, total);
}

uint64_t hash_text(const std::string& text) {
  return hash_combine(
      hash_bytes(0x6a09e667f3bcc908ull, reinterpret_cast<const unsigned char*>(text.data()), text.size()), text.size());
}

std::string default_reference_cache_dir() {
  const char* xdg = std::getenv("XDG_CACHE_HOME");
  if (xdg && xdg[0] == '/') return std::string(xdg) + "/aobox";
  const char* home = std::getenv("HOME");
  if (home && home[0]) return std::string(home) + "/.cache/aobox";
  return {};
}

bool read_cached_reference(const std::string& path, const std::string& description, size_t point_count,
                           CachedReference& out, std::string* problem) {
  auto fail = [&](const char* why) {
    if (problem) *problem = why;
    return false;
  };
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    if (problem) problem->clear();
    return false;
  }
  char magic[8];
  uint32_t version = 0, description_size = 0, subset_size = 0;
  if (!in.read(magic, 8) || std::memcmp(magic, kMagic, 8) != 0) return fail("not an aobox reference file");
  if (!get(in, version) || version != kFormatVersion) return fail("written by another aobox format version");
  if (!get(in, description_size) || description_size != description.size())
    return fail("its key does not match (stale or colliding file)");
  std::string stored(description_size, '\0');
  if (!in.read(stored.data(), std::streamsize(description_size)) || stored != description)
    return fail("its key does not match (stale or colliding file)");
  uint64_t points = 0;
  CachedReference r;
  if (!get(in, points) || points != point_count) return fail("made for another point count");
  r.point_count = points;
  if (!get(in, r.bake_seconds) || !get(in, r.threads) || !get(in, subset_size)) return fail("truncated");
  if (subset_size > point_count) return fail("corrupt subset size");
  r.subset.resize(subset_size);
  r.values.resize(subset_size);
  if (!in.read(reinterpret_cast<char*>(r.subset.data()), std::streamsize(subset_size * sizeof(uint32_t))) ||
      !in.read(reinterpret_cast<char*>(r.values.data()), std::streamsize(subset_size * sizeof(float))))
    return fail("truncated");
  if (in.peek() != std::char_traits<char>::eof()) return fail("has trailing data");
  for (size_t i = 0; i < subset_size; ++i) {
    if (r.subset[i] >= point_count || (i > 0 && r.subset[i] <= r.subset[i - 1])) return fail("corrupt subset");
    if (!std::isfinite(r.values[i])) return fail("corrupt values");
  }
  out = std::move(r);
  return true;
}

void write_cached_reference(const std::string& path, const std::string& description, const CachedReference& r) {
  std::filesystem::path folder = std::filesystem::path(path).parent_path();
  std::error_code ec;
  if (!folder.empty()) std::filesystem::create_directories(folder, ec);
  if (ec) throw file_error(ErrorCode::io, folder.string(), "cannot create the cache folder: " + ec.message());
  std::string bytes(kMagic, 8);
  put(bytes, kFormatVersion);
  put(bytes, uint32_t(description.size()));
  bytes += description;
  put(bytes, r.point_count);
  put(bytes, r.bake_seconds);
  put(bytes, r.threads);
  put(bytes, uint32_t(r.subset.size()));
  bytes.append(reinterpret_cast<const char*>(r.subset.data()), r.subset.size() * sizeof(uint32_t));
  bytes.append(reinterpret_cast<const char*>(r.values.data()), r.values.size() * sizeof(float));
  write_text_file(path, bytes);
}

}  // namespace aobox
