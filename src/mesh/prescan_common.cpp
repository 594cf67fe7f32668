// Token tests shared by the pre-scans (prescan.h).
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <string>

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

bool looks_like_utf16_without_bom(const std::string& head) {
  size_t pairs = 0, ascii_le = 0, ascii_be = 0;
  for (size_t i = 0; i + 1 < head.size(); i += 2, ++pairs) {
    const auto a = uint8_t(head[i]), b = uint8_t(head[i + 1]);
    ascii_le += a != 0 && a < 0x80 && b == 0;
    ascii_be += a == 0 && b != 0 && b < 0x80;
  }
  // 90%: ASCII text as UTF-16 is all such pairs; a binary mesh's floats are
  // not (four bytes, at most one of them zero in a typical coordinate).
  return pairs >= 2 && (ascii_le * 10 >= pairs * 9 || ascii_be * 10 >= pairs * 9);
}

bool looks_like_binary(const std::string& head) {
  size_t odd = 0;
  for (char ch : head) {
    const auto c = uint8_t(ch);
    odd += c < 0x20 && c != '\t' && c != '\n' && c != '\r' && c != '\f' && c != '\v';
  }
  // 5%: text has none of these bytes; a stray one in a comment is not binary.
  return odd * 20 > head.size();
}

}  // namespace aobox
