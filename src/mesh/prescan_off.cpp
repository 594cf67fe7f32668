// OFF pre-scan: checks an ascii OFF file and writes the plain OFF OpenMesh
// reads (prescan.h).
//
// OpenMesh reads OFF as a stream of words and trusts every count: a face
// count of -1 became 4294967295 and a 4 GB vector, "2-1" was read as 2 and -1,
// a glued header ("OFF0 0*") looped (all found by fuzz/fuzz_load_bake), and
// at the end of a file with fewer faces than its header claims it repeated
// the last face. It also misreads what the format allows (geomview's OFF
// documentation): `#` comments before the keyword and in the body, a file
// without the optional OFF keyword, and a colour after a face's indices
// (RGB(A) as floats or ints, or one colour-map index: "4 0 3 2 1 3" became
// 17 triangles instead of 12). So every line is checked here and the file
// is handed to OpenMesh in the plain form: keyword, counts, one vertex and
// one face a line, no comments, no face colours.
#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <sstream>

#include "mesh/prescan.h"

namespace aobox {

namespace {

// The words of an OFF file, line by line, without comments (a `#` to the
// end of its line) and without blank lines.
class OffWords {
 public:
  explicit OffWords(std::istream& in) : in_(in) {}

  // The next word, across lines; false at the end of the file.
  bool next(std::string& word) {
    while (at_ == words_.size())
      if (!next_line()) return false;
    word = words_[at_++];
    return true;
  }
  // The whole next non-blank line's words; false at the end of the file.
  bool line(std::vector<std::string>& words) {
    if (at_ == words_.size() && !next_line()) return false;
    words.assign(words_.begin() + std::ptrdiff_t(at_), words_.end());
    at_ = words_.size();
    return true;
  }
  // The words left on the line of the last word read.
  std::vector<std::string> rest_of_line() {
    std::vector<std::string> rest(words_.begin() + std::ptrdiff_t(at_), words_.end());
    at_ = words_.size();
    return rest;
  }
  size_t line_number() const { return number_; }

 private:
  bool next_line() {
    std::string text;
    while (std::getline(in_, text)) {
      ++number_;
      size_t hash = text.find('#');
      if (hash != std::string::npos) text.resize(hash);
      std::istringstream fields(text);
      words_.clear();
      at_ = 0;
      for (std::string word; fields >> word;) words_.push_back(word);
      if (!words_.empty()) return true;
    }
    words_.clear();
    at_ = 0;
    return false;
  }
  std::istream& in_;
  std::vector<std::string> words_;
  size_t at_ = 0, number_ = 0;
};

// Plain digits, at most 19 of them (below 2^63): no sign, no overflow
// (std::stoull threw past the error handling on 70 digits: the fuzzer).
bool is_count(const std::string& word) {
  return !word.empty() && word.size() <= 19 &&
         std::all_of(word.begin(), word.end(), [](unsigned char ch) { return std::isdigit(ch); });
}

// A whole number within OpenMesh's 32-bit ints.
bool whole_number(const std::string& t, long long& value) {
  char* end = nullptr;
  value = std::strtoll(t.c_str(), &end, 10);
  return !t.empty() && end == t.c_str() + t.size() && value >= INT32_MIN && value <= INT32_MAX;
}

// The keyword [ST][C][N]OFF (or none) and the three counts, on one line or
// more. Writes the keyword line and the counts line to `scan.normalised`.
void scan_off_header(OffWords& words, OffScan& scan) {
  std::vector<std::string> header;
  std::vector<std::string> line;
  while (header.size() < 4 && words.line(line)) {
    header.insert(header.end(), line.begin(), line.end());
    if (header.size() >= 2 && header[1] == "BINARY")
      // OpenMesh's binary OFF reader trusts its counts as the ascii one
      // does, and its layout varies with the keyword's letters: refused.
      throw InputProblem("binary OFF is not supported (convert it to ascii OFF or to PLY)");
    if (!header.empty() && is_count(header[0]) && !scan.keyword_added) {
      // No keyword: geomview's reader takes the counts as the first line.
      header.insert(header.begin(), "OFF");
      scan.keyword_added = true;
    }
  }
  const std::string keyword = header.empty() ? std::string() : header[0];
  bool off_keyword = keyword.size() >= 3 && keyword.compare(keyword.size() - 3, 3, "OFF") == 0 &&
                     keyword.find_first_not_of("STCN") == keyword.size() - 3;
  if (!off_keyword) throw InputProblem("does not start with an OFF header ('" + keyword + "')");
  if (header.size() != 4 || !is_count(header[1]) || !is_count(header[2]) || !is_count(header[3]))
    throw InputProblem("OFF header has no vertex, face and edge counts (truncated or corrupt)");
  scan.vertices = std::strtoull(header[1].c_str(), nullptr, 10);
  scan.faces = std::strtoull(header[2].c_str(), nullptr, 10);
  scan.normalised += keyword + "\n" + header[1] + " " + header[2] + " " + header[3] + "\n";
}

// One vertex a line: at least 3 finite numbers (more when the keyword adds
// normals, colours or UVs, which OpenMesh reads by the keyword).
void scan_off_vertices(OffWords& words, OffScan& scan) {
  std::vector<std::string> line;
  for (uint64_t v = 0; v < scan.vertices; ++v) {
    if (!words.line(line))
      throw InputProblem("ends after " + std::to_string(v) + " of " + std::to_string(scan.vertices) +
                         " vertices (truncated)");
    for (const std::string& token : line)
      if (!is_finite_number(token))
        throw InputProblem("line " + std::to_string(words.line_number()) + ": vertex coordinate '" + token +
                           "' is not a finite number");
    if (line.size() < 3)
      throw InputProblem("line " + std::to_string(words.line_number()) + ": vertex has fewer than 3 coordinates");
    for (size_t k = 0; k < line.size(); ++k) scan.normalised += (k ? " " : "") + line[k];
    scan.normalised += '\n';
  }
}

// A face is a count and that many indices (a face may run over lines); what
// follows the last index on its line is the face's colour: 1 to 4 numbers
// (RGB(A), or a colour-map index), dropped since aobox bakes no colour.
void scan_off_faces(OffWords& words, OffScan& scan) {
  std::string token;
  for (uint64_t f = 0; f < scan.faces; ++f) {
    long long n = 0, index = 0;
    if (!words.next(token))
      throw InputProblem("ends after " + std::to_string(f) + " of " + std::to_string(scan.faces) +
                         " faces (truncated)");
    if (!whole_number(token, n) || n < 0)
      throw InputProblem("face " + std::to_string(f) + " has vertex count '" + token + "', not a count");
    scan.normalised += token;
    for (long long k = 0; k < n; ++k) {
      if (!words.next(token))
        throw InputProblem("face " + std::to_string(f) + " claims " + std::to_string(n) +
                           " vertices, the file ends after " + std::to_string(k) + " (truncated)");
      if (!whole_number(token, index))
        throw InputProblem("face " + std::to_string(f) + " has vertex index '" + token + "', not a whole number");
      scan.normalised += ' ' + token;
    }
    scan.normalised += '\n';
    std::vector<std::string> colour = n > 0 ? words.rest_of_line() : std::vector<std::string>();
    if (colour.empty()) continue;
    // Anything else is not a colour: more words than RGBA, or not numbers,
    // is a face count the line does not match (ambiguous: refused).
    bool numbers = std::all_of(colour.begin(), colour.end(), [](const std::string& c) { return is_finite_number(c); });
    if (colour.size() > 4 || !numbers)
      throw InputProblem("line " + std::to_string(words.line_number()) + ": face " + std::to_string(f) + " has " +
                         std::to_string(colour.size()) + " words after its " + std::to_string(n) +
                         " vertex indices, not a colour (1 to 4 numbers); is its vertex count right?");
    ++scan.face_colours;
  }
}

}  // namespace

OffScan prescan_off(std::istream& in) {
  OffScan scan;
  OffWords words(in);
  scan_off_header(words, scan);
  scan_off_vertices(words, scan);
  scan_off_faces(words, scan);
  // More lines than the header declares faces: ignored, as OpenMesh and
  // geomview do, but said, since the header may be the part that is wrong.
  for (std::vector<std::string> line; words.line(line);) ++scan.extra_lines;
  return scan;
}

}  // namespace aobox
