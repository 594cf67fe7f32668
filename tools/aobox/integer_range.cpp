#include "integer_range.h"

#include <fmt/core.h>

namespace aobox::cli {

namespace {

// Whether `text` is an optional sign and decimal digits.
bool is_integer_text(const std::string& text) {
  size_t start = !text.empty() && (text[0] == '-' || text[0] == '+') ? 1 : 0;
  if (start == text.size()) return false;
  for (size_t i = start; i < text.size(); ++i)
    if (text[i] < '0' || text[i] > '9') return false;
  return true;
}

// Whether the integer `text` lies in [lo, hi]; digits are compared as
// unsigned 128-bit values, capped once past 64 bits.
bool in_range(const std::string& text, int64_t lo, uint64_t hi) {
  const bool negative = text[0] == '-';
  unsigned __int128 magnitude = 0;
  const unsigned __int128 cap = (unsigned __int128)UINT64_MAX + 1;
  for (char c : text) {
    if (c < '0' || c > '9') continue;
    magnitude = std::min(cap, magnitude * 10 + unsigned(c - '0'));
  }
  if (negative && magnitude != 0) return lo < 0 && magnitude <= (unsigned __int128)(-(lo + 1)) + 1;
  return magnitude <= hi && (lo <= 0 || magnitude >= (unsigned __int128)lo);
}

}  // namespace

IntegerRange::IntegerRange(int64_t lo, uint64_t hi) : CLI::Validator(fmt::format("INT in [{} - {}]", lo, hi)) {
  func_ = [lo, hi](std::string& value) -> std::string {
    if (!is_integer_text(value)) return value + " is not an integer";
    if (!in_range(value, lo, hi)) return fmt::format("{} is not in range {} to {}", value, lo, hi);
    return std::string();
  };
}

}  // namespace aobox::cli
