// Options that do nothing for the output chosen (--half with a .png, --ascii
// with an .obj): given, they are named in one warning line each rather than
// ignored without a word.
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace aobox::cli {

struct IgnoredWhen {
  bool applies;                      // these options do nothing in this run
  std::vector<std::string> options;  // as the command spells them: "--half"
  std::string reason;                // completes "--half does nothing ..."
};

// One `aobox warning: OPTION does nothing REASON` line on stderr per option
// given on `cmd` whose rule applies (each option once), unless `quiet`.
void warn_ignored_options(const CLI::App& cmd, const std::vector<IgnoredWhen>& rules, bool quiet);

}  // namespace aobox::cli
