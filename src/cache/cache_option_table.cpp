#include "cache/cache_option_table.h"

#include <algorithm>
#include <cmath>

namespace aobox {

namespace {

#define AOBOX_CACHE_FIELD(field, type)                                 \
  [](const CacheOptions& o) { return double(o.field); },              \
  [](CacheOptions& o, double v) { o.field = type(v); }

constexpr double kSame = NAN;
constexpr double kMaxFallbackRays = 1u << 20;  // as `bake --rays`

// Presets measured in docs/cache.md and docs/accuracy.md (1.7 M-vertex
// armadillo): fast RMSE 0.0097 in 0.6 of the default's time, default 0.0052,
// accurate 0.0044 in 1.5 times it.
const std::vector<CacheOptionSpec> kTable = {
    {"box_size", "k", "--box-size", 4, 32, false, kSame, 12,
     "largest ambient box edge in local point spacings", AOBOX_CACHE_FIELD(box_size, float)},
    {"buffer_resolution", "R", "--buffer-res", 2, 16, true, 6, 12,
     "occlusion buffer cells per cube face edge", AOBOX_CACHE_FIELD(buffer_resolution, int)},
    {"buffer_cell_rays", "cell_rays", "--cell-rays", 1, 16, true, kSame, 3,
     "rays per traced occlusion-buffer cell", AOBOX_CACHE_FIELD(buffer_cell_rays, int)},
    {"share_smooth_rings", "smooth", nullptr, 0, 16, true, kSame, kSame,
     "rings of the second gather (0 = off)", AOBOX_CACHE_FIELD(share_smooth_rings, int)},
    {"near_factor", "rho", nullptr, 0, 64, false, kSame, kSame,
     "buffer rays start rho box sizes from their corner", AOBOX_CACHE_FIELD(near_factor, float)},
    {"refine_tolerance", "tol", nullptr, 0, 1, false, kSame, kSame,
     "more than one surface: geometry above a point's plane by this x box size",
     AOBOX_CACHE_FIELD(refine_tolerance, float)},
    {"refine_facing", "facing", nullptr, -1, 1, false, kSame, kSame,
     "... on a surface turned against the point's (normals' dot below this)", AOBOX_CACHE_FIELD(refine_facing, float)},
    {"horizon_degrees", "horizon", nullptr, 0, 45, false, kSame, kSame,
     "near-field geometry lower than this elevation is ignored", AOBOX_CACHE_FIELD(horizon_degrees, float)},
    {"fallback_rays", "fallback", nullptr, 1, kMaxFallbackRays, true, kSame, kSame,
     "Monte Carlo rays for points no corner serves", AOBOX_CACHE_FIELD(fallback_rays, uint32_t)},
    {"near_share_rings", "rings", nullptr, 0, 16, true, kSame, kSame,
     "a point reads the records within this many rings (0 = no sharing)", AOBOX_CACHE_FIELD(near_share_rings, int)},
    {"near_share_spread", "spread", nullptr, 0, 1, false, kSame, kSame,
     "... when their accessibilities differ by at most this", AOBOX_CACHE_FIELD(near_share_spread, float)},
    {"near_record_rings", "record_rings", nullptr, 1, 16, true, kSame, kSame,
     "records: local priority maxima within this many rings", AOBOX_CACHE_FIELD(near_record_rings, int)},
    {"near_record_levels", "record_levels", nullptr, 1, 8, true, kSame, kSame,
     "levels of records", AOBOX_CACHE_FIELD(near_record_levels, int)},
    {"near_share_min_records", "min_records", nullptr, 1, 1000, true, kSame, kSame,
     "... and at least this many records", AOBOX_CACHE_FIELD(near_share_min_records, int)},
    {"near_share_degrees", "share_degrees", nullptr, 0, 90, false, kSame, kSame,
     "... facing within this angle of the point's normal", AOBOX_CACHE_FIELD(near_share_degrees, float)},
    {"near_share_turn_degrees", "share_turn", nullptr, 0, 180, false, kSame, kSame,
     "... where a record's normal, turning at its rate, has turned at most this",
     AOBOX_CACHE_FIELD(near_share_turn_degrees, float)},
    {"near_share_reach", "share_reach", nullptr, 0, 1e6, false, kSame, kSame,
     "... within this x the record's harmonic mean distance", AOBOX_CACHE_FIELD(near_share_reach, float)},
    {"texel_step", "texel_step", nullptr, 1, 64, true, kSame, kSame,
     "lightmaps: first computed texels every this many in x and y (a power of 2)", AOBOX_CACHE_FIELD(texel_step, int)},
    {"texel_spread", "texel_spread", nullptr, 0, 1, false, kSame, kSame,
     "lightmaps: a texel cell interpolates when its corners differ by at most this",
     AOBOX_CACHE_FIELD(texel_spread, float)},
    {"direct_rays", "direct_rays", nullptr, 1, kMaxFallbackRays, true, 64, 256,
     "Monte Carlo rays of a lightmap's computed texel, and of every point where sharing cannot pay",
     AOBOX_CACHE_FIELD(direct_rays, uint32_t)},
    // Buffer rays per point predicted (docs/cache.md) against direct_rays.
    // accurate: 0.7 (limit 179), since its finer buffers predict more where
    // the boxes still win (armadillo Loop x2: 150, boxes 1.67x Monte Carlo
    // against 0.95x without; Loop x3: 108, 5.6x) and the coarse meshes
    // predict 216 (bunny00) to 1429 (human). fast: 0.33 (limit 21), since
    // its coarser buffers predict less: bunny00 24 (boxes 0.78x), Loop x2
    // 18 (boxes 2.06x).
    {"direct_threshold", "direct_threshold", "--direct-threshold", 0, 1000, false, 0.33, 0.7,
     "vertex bakes: Monte Carlo at direct_rays when the predicted buffer rays per point exceed this x direct_rays",
     AOBOX_CACHE_FIELD(direct_threshold, float)},
};

#undef AOBOX_CACHE_FIELD

}  // namespace

const std::vector<CacheOptionSpec>& cache_option_table() { return kTable; }

// The bake flag in snake case: "--buffer-res" -> "buffer_res".
std::string flag_as_name(const char* flag) {
  std::string name = flag ? flag + 2 : "";
  std::replace(name.begin(), name.end(), '-', '_');
  return name;
}

const CacheOptionSpec* find_cache_option(const std::string& name) {
  for (const CacheOptionSpec& spec : kTable)
    if (name == spec.name || name == spec.alias || (spec.flag && name == flag_as_name(spec.flag))) return &spec;
  return nullptr;
}

std::string cache_option_aliases() {
  std::string list;
  for (const CacheOptionSpec& spec : kTable) list += (list.empty() ? "" : ", ") + std::string(spec.alias);
  return list;
}

CacheOptions clamp_cache_options(CacheOptions options) {
  for (const CacheOptionSpec& spec : kTable) {
    double v = spec.get(options);
    if (std::isnan(v)) v = spec.min;
    v = std::clamp(v, spec.min, spec.max);
    spec.set(options, spec.integer ? std::round(v) : v);
  }
  return options;
}

}  // namespace aobox
