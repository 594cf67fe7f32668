#include "cache/cache_options_json.h"

namespace aobox {

nlohmann::json cache_options_json(const CacheOptions& o) {
  return {{"box_size", double(o.box_size)},
          {"buffer_resolution", o.buffer_resolution},
          {"buffer_cell_rays", o.buffer_cell_rays},
          {"share_smooth_rings", o.share_smooth_rings},
          {"near_factor", o.near_factor},
          {"refine_tolerance", o.refine_tolerance},
          {"refine_facing", o.refine_facing},
          {"horizon_degrees", o.horizon_degrees},
          {"fallback_rays", o.fallback_rays},
          {"near_share_rings", o.near_share_rings},
          {"near_share_spread", o.near_share_spread},
          {"near_record_rings", o.near_record_rings},
          {"near_record_levels", o.near_record_levels},
          {"near_share_min_records", o.near_share_min_records},
          {"near_share_degrees", o.near_share_degrees},
          {"near_share_turn_degrees", o.near_share_turn_degrees},
          {"near_share_reach", o.near_share_reach}};
}

}  // namespace aobox
