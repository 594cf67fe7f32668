#include "sweep/equal_error.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace aobox {

const char* to_string(EqualErrorKind kind) {
  switch (kind) {
    case EqualErrorKind::interpolated:
      return "interpolated";
    case EqualErrorKind::extrapolated:
      return "extrapolated";
    case EqualErrorKind::outside:
      break;
  }
  return "outside";
}

EqualErrorCost cost_at_equal_rmse(const std::vector<CostRmsePoint>& curve, double rmse, double max_extrapolation) {
  EqualErrorCost out;
  out.cost = std::numeric_limits<double>::quiet_NaN();
  auto usable = [](double v) { return std::isfinite(v) && v > 0; };
  if (!usable(rmse)) return out;
  if (!(max_extrapolation >= 1)) max_extrapolation = 1;

  std::vector<CostRmsePoint> points;
  for (const CostRmsePoint& p : curve)
    if (usable(p.cost) && usable(p.rmse)) points.push_back(p);
  std::stable_sort(points.begin(), points.end(),
                   [](const CostRmsePoint& a, const CostRmsePoint& b) { return a.cost < b.cost; });
  // Lower envelope: RMSE strictly decreasing with cost.
  std::vector<CostRmsePoint> envelope;
  for (const CostRmsePoint& p : points)
    if (envelope.empty() || p.rmse < envelope.back().rmse) envelope.push_back(p);
  if (envelope.empty()) return out;

  const CostRmsePoint& worst = envelope.front();  // cheapest, largest RMSE
  const CostRmsePoint& best = envelope.back();    // dearest, smallest RMSE
  // `from` is the end point, `other` its neighbour on the envelope (or itself).
  auto extrapolate = [&](const CostRmsePoint& from, const CostRmsePoint& other) {
    double factor = rmse > from.rmse ? rmse / from.rmse : from.rmse / rmse;
    // A relative tolerance so that a value equal to an end up to rounding
    // (read back from text) is still inside.
    if (factor > max_extrapolation * (1 + 1e-12)) return out;
    EqualErrorCost e;
    e.kind = EqualErrorKind::extrapolated;
    double slope = kSteepestCostSlope;
    if (other.rmse != from.rmse)
      slope = (std::log(other.cost) - std::log(from.cost)) / (std::log(other.rmse) - std::log(from.rmse));
    slope = std::clamp(slope, kSteepestCostSlope, kFlattestCostSlope);
    e.cost = from.cost * std::pow(rmse / from.rmse, slope);
    return e;
  };
  constexpr double kSameRmse = 1e-12;  // relative: equal up to rounding
  if (std::fabs(rmse - worst.rmse) <= kSameRmse * worst.rmse) return {EqualErrorKind::interpolated, worst.cost};
  if (std::fabs(rmse - best.rmse) <= kSameRmse * best.rmse) return {EqualErrorKind::interpolated, best.cost};
  if (rmse > worst.rmse) return extrapolate(worst, envelope[std::min<size_t>(1, envelope.size() - 1)]);
  if (rmse < best.rmse) return extrapolate(best, envelope[envelope.size() >= 2 ? envelope.size() - 2 : 0]);
  for (size_t i = 0; i + 1 < envelope.size(); ++i) {
    const CostRmsePoint& a = envelope[i];
    const CostRmsePoint& b = envelope[i + 1];
    if (rmse <= a.rmse && rmse >= b.rmse) {
      double s = (std::log(rmse) - std::log(a.rmse)) / (std::log(b.rmse) - std::log(a.rmse));
      return {EqualErrorKind::interpolated, std::exp(std::log(a.cost) + s * (std::log(b.cost) - std::log(a.cost)))};
    }
  }
  return out;  // unreachable: the envelope covers [best.rmse, worst.rmse]
}

}  // namespace aobox
