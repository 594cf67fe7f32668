// The on-disk cache of sweep references: a high-ray Monte Carlo bake of a
// seeded subset of a mesh's points is the expensive part of a sweep and the
// same on every rerun, so it is stored under a key of everything it depends
// on and read back instead of recomputed.
//
// A cache file holds a text description of its key (checked in full when
// read, so a hash collision or a stale file is never used), the subset's
// point indices and the reference values. Files are written atomically; a
// missing, unreadable or mismatching file is simply recomputed.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace aobox {

// 64-bit content hash of a file (SplitMix64-mixed 8-byte words and the
// length): the mesh part of a reference key. Throws aobox::Error (io) when
// the file cannot be read.
uint64_t hash_file_content(const std::string& path);

// 64-bit hash of a string (the key description).
uint64_t hash_text(const std::string& text);

// The default cache folder: $XDG_CACHE_HOME/aobox when XDG_CACHE_HOME is an
// absolute path (as the XDG base directory spec asks), else $HOME/.cache/aobox;
// "" when neither is set.
std::string default_reference_cache_dir();

struct CachedReference {
  uint64_t point_count = 0;      // points of the (subdivided) mesh the subset indexes
  std::vector<uint32_t> subset;  // point indices, increasing
  std::vector<float> values;     // accessibility of subset[i]
  double bake_seconds = 0;       // wall time of the reference bake when it was computed
  int threads = 0;               // threads that bake used
};

// Reads `path` if it exists and its key description is exactly `description`
// and its sizes are consistent with `point_count`. Returns false (never
// throws) when the file is missing, of another key, truncated or corrupt;
// `problem` then says why for anything but a missing file.
bool read_cached_reference(const std::string& path, const std::string& description, size_t point_count,
                           CachedReference& out, std::string* problem = nullptr);

// Writes the reference (its point_count too) atomically, creating the cache folder (and its
// parents) when needed. Throws aobox::Error (io).
void write_cached_reference(const std::string& path, const std::string& description, const CachedReference& reference);

}  // namespace aobox
