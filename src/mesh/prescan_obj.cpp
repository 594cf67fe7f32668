// OBJ pre-scan (prescan.h): byte-order marks, face lines and vertex lines
// OpenMesh's OBJ reader misreads.
#include <algorithm>
#include <cerrno>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <iterator>
#include <sstream>

#include "mesh/obj_vertex_lines.h"
#include "mesh/prescan.h"

namespace aobox {

namespace {

void append_utf8(uint32_t code, std::string& out) {
  if (code < 0x80) {
    out += char(code);
  } else if (code < 0x800) {
    out += char(0xc0 | (code >> 6));
    out += char(0x80 | (code & 0x3f));
  } else if (code < 0x10000) {
    out += char(0xe0 | (code >> 12));
    out += char(0x80 | ((code >> 6) & 0x3f));
    out += char(0x80 | (code & 0x3f));
  } else {
    out += char(0xf0 | (code >> 18));
    out += char(0x80 | ((code >> 12) & 0x3f));
    out += char(0x80 | ((code >> 6) & 0x3f));
    out += char(0x80 | (code & 0x3f));
  }
}

// UTF-16 (after its mark) as UTF-8; surrogate pairs joined.
std::string utf16_to_utf8(const std::string& bytes, bool big_endian) {
  if (bytes.size() % 2) throw InputProblem("is UTF-16 with an odd number of bytes (truncated or not UTF-16)");
  std::string out;
  out.reserve(bytes.size() / 2);
  auto unit = [&](size_t i) {
    auto hi = uint8_t(bytes[i + (big_endian ? 0 : 1)]), lo = uint8_t(bytes[i + (big_endian ? 1 : 0)]);
    return uint32_t(hi) << 8 | lo;
  };
  for (size_t i = 0; i < bytes.size(); i += 2) {
    uint32_t code = unit(i);
    if (code >= 0xd800 && code < 0xdc00 && i + 2 < bytes.size() && unit(i + 2) >= 0xdc00 && unit(i + 2) < 0xe000) {
      code = 0x10000 + ((code - 0xd800) << 10) + (unit(i + 2) - 0xdc00);
      i += 2;
    } else if (code >= 0xd800 && code < 0xe000) {
      throw InputProblem("is UTF-16 with a broken surrogate pair at byte " + std::to_string(i) + " (corrupt)");
    }
    append_utf8(code, out);
  }
  return out;
}

}  // namespace

std::string obj_text_normalised(std::istream& in) {
  char mark[3] = {};
  in.read(mark, 3);
  const auto got = size_t(in.gcount());
  const bool utf8 = got == 3 && mark[0] == '\xef' && mark[1] == '\xbb' && mark[2] == '\xbf';
  const bool utf16_le = got >= 2 && mark[0] == '\xff' && mark[1] == '\xfe';
  const bool utf16_be = got >= 2 && mark[0] == '\xfe' && mark[1] == '\xff';
  in.clear();
  in.seekg(utf8 ? 3 : (utf16_le || utf16_be ? 2 : 0));
  std::string text;
  if (utf8 || utf16_le || utf16_be) {
    std::string rest((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    text = utf8 ? std::move(rest) : utf16_to_utf8(rest, utf16_be);
  } else {
    // A CR in the first 64 KiB (a few thousand lines) and no LF: CR-only lines.
    std::string head(size_t(64) << 10, '\0');
    in.read(head.data(), std::streamsize(head.size()));
    head.resize(size_t(in.gcount()));
    if (head.find('\r') == std::string::npos || head.find('\n') != std::string::npos) return {};
    in.clear();
    in.seekg(0);
    text.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }
  if (text.find('\n') == std::string::npos) std::replace(text.begin(), text.end(), '\r', '\n');
  return text;
}

std::string obj_not_text_problem(std::istream& in) {
  std::string head(4096, '\0');  // a page: enough lines to tell text from data
  in.read(head.data(), std::streamsize(head.size()));
  head.resize(size_t(in.gcount()));
  if (looks_like_utf16_without_bom(head))
    return "looks like UTF-16 text without a byte-order mark, not OBJ text (save it as UTF-8)";
  if (looks_like_binary(head)) return "looks like binary data, not OBJ text";
  return {};
}

// OpenMesh's OBJ reader drops a face line with fewer than 3 vertices without
// a word ("f 1 2" vanished and the bake went on), and aborts the process on
// a corner without a vertex index ("f /1 2 3": an assertion in OBJReader.cc,
// found by fuzz/fuzz_load_bake). So one pass over the face lines checks
// every corner (v, v/vt, v//vn or v/vt/vn, v a non-zero integer) and the
// count before OpenMesh reads the file.
std::string find_bad_obj_face_line(std::istream& in) {
  std::string line;
  for (size_t number = 1; std::getline(in, line); ++number) {
    // The keyword as OpenMesh reads it: the first word, after any whitespace
    // (a form feed after 'f' counts, found by fuzz/fuzz_load_bake).
    std::istringstream fields(line);
    std::string token;
    if (!(fields >> token) || token != "f") continue;
    int corners = 0;
    while (fields >> token && token[0] != '#') {
      std::string index = token.substr(0, token.find('/'));
      char* end = nullptr;
      errno = 0;
      long value = std::strtol(index.c_str(), &end, 10);
      if (index.empty() || end != index.c_str() + index.size() || value == 0)
        return "line " + std::to_string(number) + ": face corner '" + token + "' has no vertex index";
      // strtol clamps at 2^63-1, which OpenMesh would read as some index.
      if (errno == ERANGE || value > INT32_MAX || value < INT32_MIN)
        return "line " + std::to_string(number) + ": face corner '" + token + "' has a vertex index too large";
      ++corners;
    }
    if (corners < 3)
      return "line " + std::to_string(number) + ": face has " + std::to_string(corners) +
             " vertices (at least 3 needed)";
  }
  return {};
}

// OpenMesh's OBJ reader drops a `v` line whose numbers do not parse (nan,
// inf, garbage), which would surface later as a misleading index error. On
// that path only, find the first such line to name it.
std::string find_bad_obj_vertex_line(std::istream& in) {
  std::string bad;
  for_each_obj_vertex_line(in, [&](size_t number, std::istringstream& fields) {
    std::string token;
    int parsed = 0;
    for (; parsed < 3 && fields >> token; ++parsed) {
      char* end = nullptr;
      double value = std::strtod(token.c_str(), &end);
      if (end != token.c_str() + token.size()) {
        bad = "line " + std::to_string(number) + ": vertex coordinate '" + token + "' is not a number";
        return false;
      }
      if (!std::isfinite(value)) {
        bad = "line " + std::to_string(number) + ": vertex has a non-finite coordinate (" + token + ")";
        return false;
      }
      if (std::fabs(value) > FLT_MAX) {  // OpenMesh reads floats and drops the line
        bad = "line " + std::to_string(number) + ": vertex coordinate '" + token +
              "' is out of float range (OBJ coordinates are read as 32-bit floats, at most 3.4e38)";
        return false;
      }
    }
    if (parsed < 3) {
      bad = "line " + std::to_string(number) + ": vertex has fewer than 3 coordinates";
      return false;
    }
    return true;
  });
  return bad;
}

}  // namespace aobox
