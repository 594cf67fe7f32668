// Speed-up at equal error: where on the Monte Carlo curve (cost against RMSE,
// one point per ray count K) a given RMSE falls, interpolated log-log.
//
// Monte Carlo's error falls as K^-1/2 or faster (its stratified directions
// do better than independent ones: up to K^-3/4 for a visibility edge) and its
// cost grows as K, so on log-log axes its curve of cost against RMSE is close
// to a straight line of slope between -2 and -4/3. Between measured points the
// interpolation is linear in (log RMSE, log cost). Outside the measured range
// the slope of the nearest measured segment is continued, clamped to
// [-2, -4/3] so that one noisy segment (or the flattening that the
// reference's own noise causes at large K) cannot make the answer absurd;
// such answers are flagged, and given only up to a stated factor in RMSE
// beyond the range: further out the answer is "outside the range".
#pragma once

#include <string>
#include <vector>

namespace aobox {

// One measured point of a curve: a cost (seconds, or rays per point) and the
// RMSE reached at it. Both must be > 0 and finite to be used.
struct CostRmsePoint {
  double cost = 0;
  double rmse = 0;
};

enum class EqualErrorKind {
  interpolated,  // inside the measured RMSE range (or exactly on a point)
  extrapolated,  // outside it by at most the allowed factor, along the clamped end slope
  outside,       // further outside, or no usable curve: cost is NaN
};
const char* to_string(EqualErrorKind kind);  // "interpolated", "extrapolated", "outside"

struct EqualErrorCost {
  EqualErrorKind kind = EqualErrorKind::outside;
  double cost = 0;  // NaN when kind == outside
};

// Slopes of log cost against log RMSE used outside the measured range:
// independent sampling (RMSE ~ K^-1/2) and the best stratified convergence
// (K^-3/4). With a single measured point the independent-sampling slope is used.
constexpr double kSteepestCostSlope = -2.0;
constexpr double kFlattestCostSlope = -4.0 / 3.0;
// How far past the measured RMSE range an answer is still extrapolated: a
// factor 2 in RMSE is a factor 4 in rays, about one more step of a sweep's
// doubling ray counts on either side.
constexpr double kDefaultMaxRmseExtrapolation = 2.0;

// The cost at which `curve` reaches `rmse`. Points are used in order of
// increasing cost, keeping only those that improve on every cheaper point's
// RMSE (the lower envelope: a noisy point that got worse with more work is
// ignored), so the result is the least cost the curve shows for that error.
// `max_extrapolation` >= 1 is the largest factor between `rmse` and the
// nearest end of the measured range that is still extrapolated. Never throws.
EqualErrorCost cost_at_equal_rmse(const std::vector<CostRmsePoint>& curve, double rmse,
                                  double max_extrapolation = kDefaultMaxRmseExtrapolation);

}  // namespace aobox
