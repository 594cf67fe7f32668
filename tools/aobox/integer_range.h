// A CLI11 check for integer options: the value must be written as an integer
// ("1e3" and "1.5" are not, though CLI11 would round or reject them with a
// "not in range" message) and lie in [lo, hi]. Also for the 64-bit seeds, whose
// "-1" and "99999999999999999999" CLI11 turns into 2^64 - 1.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>

namespace aobox::cli {

class IntegerRange : public CLI::Validator {
 public:
  IntegerRange(int64_t lo, uint64_t hi);
};

}  // namespace aobox::cli
