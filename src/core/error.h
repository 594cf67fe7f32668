// aobox's own error type. Every failure that reaches a user is one of these:
// a code that maps to a documented exit status and a one-line message that
// names the file (when there is one) and the problem.
#pragma once

#include <stdexcept>
#include <string>

namespace aobox {

// Exit statuses of the CLI (documented in README.md). Values are stable.
enum class ErrorCode : int {
  usage = 1,          // bad command line or option value
  io = 2,             // a file could not be found, read or written
  invalid_input = 3,  // the file was read but its content is unusable
  internal = 4,       // a library or resource failure inside aobox
};

const char* to_string(ErrorCode code);

class Error : public std::runtime_error {
 public:
  Error(ErrorCode code, const std::string& message) : std::runtime_error(message), code_(code) {}
  ErrorCode code() const { return code_; }

 private:
  ErrorCode code_;
};

// "path: problem", the one form every file-related message takes. The
// problem passes through printable(): it may quote the file's bytes.
Error file_error(ErrorCode code, const std::string& path, const std::string& problem);

// `text` safe to print on a terminal: control bytes, bytes that are not
// UTF-8 and C1 controls as \xNN (a quoted token of a binary file would
// otherwise reach the terminal raw, escape sequences and all), and at most
// kMaxPrintableBytes of it (then "..."). Valid UTF-8 (a path with an umlaut)
// stays as it is; printable(printable(t)) == printable(t).
std::string printable(const std::string& text);

}  // namespace aobox
