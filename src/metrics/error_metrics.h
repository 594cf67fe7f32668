// Error metrics between a reference and a test array of per-point values
// (accessibility, 1 = open), as `imgtool diff --metric` in pbrt-v4: the
// numbers `aobox compare` prints and `aobox sweep` records per run.
//
// The error of point i is e_i = test[i] - reference[i], computed in double.
// Percentiles use the nearest-rank definition (the smallest |e| such that at
// least p% of the points have an error no larger), so every reported value is
// one that occurred and small synthetic cases have exact answers.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace aobox {

struct ErrorMetricOptions {
  // |e| strictly above this counts in `over_threshold`. 0.05 is about 13 grey
  // levels out of 255: a difference one sees on a smooth surface.
  double threshold = 0.05;
};

// All errors are in accessibility units (0..1). Best value of every error
// field is 0; the worst of the absolute ones is 1 when both inputs are in
// [0, 1]. With count == 0 every field is 0.
struct ErrorMetrics {
  size_t count = 0;           // points compared: finite pairs inside the mask
  size_t non_finite = 0;      // pairs inside the mask with a NaN/Inf value, left out
  double rmse = 0;            // sqrt(mean(e^2)); best 0, worst 1
  double mae = 0;             // mean(|e|); best 0, worst 1; <= rmse always
  double mean_signed = 0;     // mean(e); 0 = unbiased, > 0 test too open, < 0 too dark; in [-1, 1]
  double p95_abs = 0;         // 95th percentile of |e| (nearest rank); best 0
  double p99_abs = 0;         // 99th percentile of |e| (nearest rank); best 0
  double max_abs = 0;         // largest |e|; best 0, worst 1
  size_t max_abs_index = 0;   // index (into the input arrays) of the first point with |e| = max_abs
  double threshold = 0;       // the threshold used for over_threshold
  size_t over_threshold = 0;  // points with |e| > threshold; best 0, worst count
  double over_threshold_fraction() const { return count ? double(over_threshold) / double(count) : 0.0; }
};

// Compares `count` values. `mask` may be null (all points count) or point to
// `count` bytes where non-zero marks a point to compare. Never throws; runs in
// O(count) time (selection, not sorting) and O(count) extra memory.
ErrorMetrics compute_error_metrics(const float* reference, const float* test, size_t count,
                                   const uint8_t* mask = nullptr, const ErrorMetricOptions& options = {});

// The same on vectors. Throws aobox::Error (invalid_input) when the sizes of
// reference, test and a non-empty mask differ.
ErrorMetrics compute_error_metrics(const std::vector<float>& reference, const std::vector<float>& test,
                                   const std::vector<uint8_t>& mask = {}, const ErrorMetricOptions& options = {});

// Per-point signed error test - reference (what a heatmap stores).
std::vector<float> signed_errors(const std::vector<float>& reference, const std::vector<float>& test);

}  // namespace aobox
