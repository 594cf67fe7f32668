// Token tests shared by the pre-scans (prescan.h).
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>

#include "mesh/prescan.h"

namespace aobox {

bool is_finite_number(const std::string& token) {
  char* end = nullptr;
  double value = std::strtod(token.c_str(), &end);
  return !token.empty() && end == token.c_str() + token.size() && std::isfinite(value);
}

bool is_stream_number(const std::string& t, bool integer) {
  size_t i = 0, n = t.size(), digits = 0;
  auto digit = [&](size_t k) { return k < n && std::isdigit(static_cast<unsigned char>(t[k])); };
  if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
  for (; digit(i); ++i) ++digits;
  if (integer) {
    if (digits == 0 || i != n) return false;
    long long value = std::strtoll(t.c_str(), nullptr, 10);
    return digits <= 10 && value >= INT32_MIN && value <= INT32_MAX;
  }
  if (i < n && t[i] == '.')
    for (++i; digit(i); ++i) ++digits;
  if (digits == 0) return false;
  if (i < n && (t[i] == 'e' || t[i] == 'E')) {
    ++i;
    if (i < n && (t[i] == '+' || t[i] == '-')) ++i;
    if (!digit(i)) return false;
    while (digit(i)) ++i;
  }
  return i == n && std::isfinite(std::strtod(t.c_str(), nullptr));
}

}  // namespace aobox
