// Everything known about the cache's options, in one table: each option's
// name (the CacheOptions field and its JSON name), its short name in `aobox
// sweep --cache`, its command-line flag where it has one, its range, the
// presets' values and its help text. The CLIs, the sweep's parser, the JSON
// writer, the presets and the library's clamps all read it.
#pragma once

#include <string>
#include <vector>

#include "cache/ambient_cache.h"

namespace aobox {

struct CacheOptionSpec {
  const char* name;   // CacheOptions field, JSON name, and long name in `sweep --cache`
  const char* alias;  // short name in `sweep --cache`
  const char* flag;   // `bake` flag, or nullptr
  double min, max;    // accepted range; the library clamps to it
  bool integer;
  // Preset values; NAN = the CacheOptions default (the "default" preset).
  double fast, accurate;
  const char* help;
  double (*get)(const CacheOptions&);
  void (*set)(CacheOptions&, double);
};

const std::vector<CacheOptionSpec>& cache_option_table();

// The entry named `name` (its name, its alias, or its bake flag in snake
// case: buffer_res), or nullptr.
const CacheOptionSpec* find_cache_option(const std::string& name);

// "k, R, cell_rays, ..." : the aliases, for help and error texts.
std::string cache_option_aliases();

// Every option clamped to its range in the table (integers rounded).
CacheOptions clamp_cache_options(CacheOptions options);

}  // namespace aobox
