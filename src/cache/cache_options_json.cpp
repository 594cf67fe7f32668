#include "cache/cache_options_json.h"

#include "cache/cache_option_table.h"

namespace aobox {

nlohmann::json cache_options_json(const CacheOptions& o) {
  nlohmann::json j = nlohmann::json::object();
  for (const CacheOptionSpec& spec : cache_option_table()) {
    if (spec.integer)
      j[spec.name] = int64_t(spec.get(o));
    else
      j[spec.name] = spec.get(o);
  }
  return j;
}

}  // namespace aobox
