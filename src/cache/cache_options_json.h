// Adapter: the cache's options as nlohmann::json, the one block that the bake
// report (`aobox bake --report`) and every cache run in `aobox sweep`'s JSON
// carry, so the two always name the fields alike.
#pragma once

#include <nlohmann/json.hpp>

#include "cache/ambient_cache.h"

namespace aobox {

// Every CacheOptions field a user can set (not the seed or D, which the
// callers report with the bake's other options).
nlohmann::json cache_options_json(const CacheOptions& options);

}  // namespace aobox
