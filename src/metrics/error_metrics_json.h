// Adapter: the error metrics as nlohmann::json, the one block that
// `aobox compare --format json` prints and every run in `aobox sweep`'s JSON
// carries, so the two always name and compute the fields alike.
#pragma once

#include <nlohmann/json.hpp>

#include "metrics/error_metrics.h"

namespace aobox {

// count, non_finite, rmse, mae, mean_signed, p95_abs, p99_abs, max_abs,
// threshold, over_threshold, over_threshold_fraction. Where the largest
// error is (max_abs_index) means a vertex, a texel or a sweep point, so the
// caller adds it under its own key (max_abs_vertex, max_abs_texel, ...).
nlohmann::json error_metrics_json(const ErrorMetrics& metrics);

}  // namespace aobox
