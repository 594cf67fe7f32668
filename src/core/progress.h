// Progress reporting for long phases. The library only counts work done; the
// CLI decides whether to draw a bar (stderr is a terminal, not --quiet).
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <string>

namespace aobox {

// Called now and then from one thread with (done, total). May be empty.
using ProgressCallback = std::function<void(const std::string& phase, size_t done, size_t total)>;

// Thread-safe counter that forwards to a ProgressCallback at most every
// ~100 ms, so reporting never costs measurable time in the hot loops.
class ProgressCounter {
 public:
  ProgressCounter(const ProgressCallback& callback, std::string phase, size_t total);
  ~ProgressCounter();
  void add(size_t n);

 private:
  const ProgressCallback& callback_;
  std::string phase_;
  size_t total_;
  std::atomic<size_t> done_{0};
  std::atomic<long long> last_report_ns_{0};
  std::atomic<bool> reporting_{false};
};

// A terminal progress bar drawn on stderr; shown only after `delay_seconds`
// so that quick runs print nothing.
ProgressCallback make_terminal_progress_bar(double delay_seconds = 0.5);

}  // namespace aobox
