#include "core/error.h"

#include <cstdint>

namespace aobox {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::usage:
      return "usage";
    case ErrorCode::io:
      return "io";
    case ErrorCode::invalid_input:
      return "invalid input";
    case ErrorCode::internal:
      return "internal";
  }
  return "unknown";
}

Error file_error(ErrorCode code, const std::string& path, const std::string& problem) {
  return Error(code, path + ": " + printable(problem));
}

namespace {

// A message is one line that a reader takes in: 1000 bytes hold a long path
// and a summary of several warnings; a 1 MB garbage "token" does not belong.
constexpr size_t kMaxPrintableBytes = 1000;

// The length of the valid UTF-8 sequence at text[i] (2..4 bytes, not a C1
// control, not overlong), or 0.
size_t utf8_sequence(const std::string& text, size_t i) {
  const auto byte = [&](size_t k) { return k < text.size() ? uint8_t(text[k]) : uint8_t(0); };
  const uint8_t lead = byte(i);
  const size_t n =
      lead >= 0xc2 && lead < 0xe0 ? 2 : (lead >= 0xe0 && lead < 0xf0 ? 3 : (lead >= 0xf0 && lead < 0xf5 ? 4 : 0));
  if (n == 0) return 0;
  for (size_t k = 1; k < n; ++k)
    if ((byte(i + k) & 0xc0) != 0x80) return 0;
  if (lead == 0xc2 && byte(i + 1) < 0xa0) return 0;  // U+0080..U+009F: C1 controls
  if (lead == 0xe0 && byte(i + 1) < 0xa0) return 0;  // overlong
  if (lead == 0xf0 && byte(i + 1) < 0x90) return 0;  // overlong
  return n;
}

}  // namespace

std::string printable(const std::string& text) {
  static const char* kHex = "0123456789abcdef";
  std::string out;
  for (size_t i = 0; i < text.size() && out.size() < kMaxPrintableBytes;) {
    const auto c = uint8_t(text[i]);
    if (c >= 0x20 && c < 0x7f) {
      out += char(c);
      ++i;
    } else if (size_t n = utf8_sequence(text, i)) {
      out.append(text, i, n);
      i += n;
    } else {
      out += "\\x";
      out += kHex[c >> 4];
      out += kHex[c & 15];
      ++i;
    }
    if (out.size() >= kMaxPrintableBytes && i < text.size()) out += "...";
  }
  return out;
}

}  // namespace aobox
