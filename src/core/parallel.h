// Threading adapter (oneTBB). Work is split over indices; every index's
// result depends only on the index, so the thread count never changes output.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace aobox {

// Limits the worker threads for as long as it lives. 0 = all hardware threads.
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  int threads() const { return threads_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int threads_;
};

int hardware_threads();

// Calls body(begin, end) on disjoint chunks covering [0, count).
void parallel_for(size_t count, size_t grain, const std::function<void(size_t, size_t)>& body);

}  // namespace aobox
