#include "ignored_options.h"

#include <fmt/core.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <set>

namespace aobox::cli {

void warn_ignored_options(const CLI::App& cmd, const std::vector<IgnoredWhen>& rules, bool quiet) {
  if (quiet) return;
  std::set<std::string> warned;
  for (const IgnoredWhen& rule : rules) {
    if (!rule.applies) continue;
    for (const std::string& option : rule.options)
      if (cmd.count(option) > 0 && warned.insert(option).second)
        fmt::print(stderr, "aobox warning: {} does nothing {}; ignored\n", option, rule.reason);
  }
}

}  // namespace aobox::cli
