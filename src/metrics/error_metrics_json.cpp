#include "metrics/error_metrics_json.h"

namespace aobox {

nlohmann::json error_metrics_json(const ErrorMetrics& m) {
  return {{"count", m.count},
          {"non_finite", m.non_finite},
          {"rmse", m.rmse},
          {"mae", m.mae},
          {"mean_signed", m.mean_signed},
          {"p95_abs", m.p95_abs},
          {"p99_abs", m.p99_abs},
          {"max_abs", m.max_abs},
          {"threshold", m.threshold},
          {"over_threshold", m.over_threshold},
          {"over_threshold_fraction", m.over_threshold_fraction()}};
}

}  // namespace aobox
