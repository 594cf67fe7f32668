#include "metrics/error_metrics.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace aobox {

namespace {

// Nearest rank of percentile p (0 < p <= 100) among n sorted values, as a
// 0-based index: ceil(p/100 * n) - 1. Computed in integers (p in per mille)
// so that 0.99 * 100 is exactly rank 99, not 99.00000000000001 -> 100.
size_t nearest_rank_index(unsigned per_mille, size_t n) {
  size_t rank = (size_t(per_mille) * n + 999) / 1000;
  return rank == 0 ? 0 : rank - 1;
}

}  // namespace

ErrorMetrics compute_error_metrics(const float* reference, const float* test, size_t count, const uint8_t* mask,
                                   const ErrorMetricOptions& options) {
  ErrorMetrics m;
  m.threshold = options.threshold;
  std::vector<double> abs_errors;
  abs_errors.reserve(count);
  double sum_signed = 0, sum_abs = 0, sum_squared = 0;
  for (size_t i = 0; i < count; ++i) {
    if (mask && !mask[i]) continue;
    if (!std::isfinite(reference[i]) || !std::isfinite(test[i])) {
      ++m.non_finite;
      continue;
    }
    double e = double(test[i]) - double(reference[i]);
    double a = std::fabs(e);
    sum_signed += e;
    sum_abs += a;
    sum_squared += e * e;
    if (abs_errors.empty() || a > m.max_abs) {  // strict: the first of equal maxima wins
      m.max_abs = a;
      m.max_abs_index = i;
    }
    m.over_threshold += a > options.threshold;
    abs_errors.push_back(a);
  }
  m.count = abs_errors.size();
  if (m.count == 0) return m;
  double n = double(m.count);
  m.mean_signed = sum_signed / n;
  m.mae = sum_abs / n;
  m.rmse = std::sqrt(sum_squared / n);

  // p95 first, then p99 among the values above it: two selections in O(n).
  size_t i95 = nearest_rank_index(950, m.count), i99 = nearest_rank_index(990, m.count);
  std::nth_element(abs_errors.begin(), abs_errors.begin() + std::ptrdiff_t(i95), abs_errors.end());
  m.p95_abs = abs_errors[i95];
  std::nth_element(abs_errors.begin() + std::ptrdiff_t(i95), abs_errors.begin() + std::ptrdiff_t(i99),
                   abs_errors.end());
  m.p99_abs = abs_errors[i99];
  return m;
}

ErrorMetrics compute_error_metrics(const std::vector<float>& reference, const std::vector<float>& test,
                                   const std::vector<uint8_t>& mask, const ErrorMetricOptions& options) {
  if (reference.size() != test.size())
    throw Error(ErrorCode::invalid_input, "cannot compare " + std::to_string(test.size()) + " values against " +
                                              std::to_string(reference.size()) + " reference values");
  if (!mask.empty() && mask.size() != reference.size())
    throw Error(ErrorCode::invalid_input, "mask has " + std::to_string(mask.size()) + " entries for " +
                                              std::to_string(reference.size()) + " values");
  return compute_error_metrics(reference.data(), test.data(), reference.size(), mask.empty() ? nullptr : mask.data(),
                               options);
}

std::vector<float> signed_errors(const std::vector<float>& reference, const std::vector<float>& test) {
  if (reference.size() != test.size())
    throw Error(ErrorCode::invalid_input, "cannot compare " + std::to_string(test.size()) + " values against " +
                                              std::to_string(reference.size()) + " reference values");
  std::vector<float> e(reference.size());
  for (size_t i = 0; i < e.size(); ++i) e[i] = float(double(test[i]) - double(reference[i]));
  return e;
}

}  // namespace aobox
