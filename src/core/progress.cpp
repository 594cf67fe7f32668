#include "core/progress.h"

#include <chrono>
#include <cstdio>
#include <memory>

namespace aobox {

namespace {
long long now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}
}  // namespace

ProgressCounter::ProgressCounter(const ProgressCallback& callback, std::string phase, size_t total)
    : callback_(callback), phase_(std::move(phase)), total_(total) {
  last_report_ns_ = now_ns();
  if (callback_) callback_(phase_, 0, total_);
}

ProgressCounter::~ProgressCounter() {
  if (callback_) callback_(phase_, total_, total_);
}

void ProgressCounter::add(size_t n) {
  size_t done = done_.fetch_add(n, std::memory_order_relaxed) + n;
  if (!callback_) return;
  long long now = now_ns();
  long long last = last_report_ns_.load(std::memory_order_relaxed);
  if (now - last < 100'000'000) return;
  bool expected = false;
  if (!reporting_.compare_exchange_strong(expected, true)) return;  // another thread reports
  last_report_ns_.store(now, std::memory_order_relaxed);
  callback_(phase_, done, total_);
  reporting_.store(false);
}

ProgressCallback make_terminal_progress_bar(double delay_seconds) {
  struct State {
    std::string phase;
    long long start_ns = 0;
    bool drawn = false;
  };
  auto state = std::make_shared<State>();
  return [state, delay_seconds](const std::string& phase, size_t done, size_t total) {
    long long now = now_ns();
    if (phase != state->phase) {
      if (state->drawn) std::fputc('\n', stderr);
      state->phase = phase;
      state->start_ns = now;
      state->drawn = false;
    }
    double elapsed = double(now - state->start_ns) * 1e-9;
    bool finished = done >= total;
    if (!state->drawn && (finished || elapsed < delay_seconds)) return;
    double fraction = total ? double(done) / double(total) : 1.0;
    const int width = 40;
    int filled = int(fraction * width + 0.5);
    std::string bar(size_t(filled), '#');
    bar.append(size_t(width - filled), '.');
    double eta = fraction > 0 ? elapsed * (1.0 - fraction) / fraction : 0.0;
    std::fprintf(stderr, "\r%-10s [%s] %5.1f%%  %6.1fs left ", phase.c_str(), bar.c_str(), 100.0 * fraction,
                 eta);
    state->drawn = true;
    if (finished) {
      std::fputc('\n', stderr);
      state->drawn = false;
      state->phase.clear();
    }
    std::fflush(stderr);
  };
}

}  // namespace aobox
