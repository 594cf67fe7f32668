// Helpers for tests that run the real aobox binary and read its files.
#pragma once

#include <string>

namespace aobox::test {

struct CliRun {
  int exit_code = -1;  // -1 when the process did not exit normally
  std::string out, err;
};

// Runs `AOBOX_BIN args` with no standard input, capturing stdout and stderr
// through files in `dir`.
CliRun run_aobox(const std::string& binary, const std::string& dir, const std::string& args);

std::string slurp(const std::string& path);
bool file_exists(const std::string& path);

}  // namespace aobox::test
