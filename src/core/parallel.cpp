#include "core/parallel.h"

#include <tbb/blocked_range.h>
#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

namespace aobox {

struct ThreadLimit::Impl {
  std::unique_ptr<tbb::global_control> control;
};

int hardware_threads() { return tbb::info::default_concurrency(); }

ThreadLimit::ThreadLimit(int threads) : impl_(std::make_unique<Impl>()) {
  threads_ = threads > 0 ? threads : hardware_threads();
  impl_->control = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                         size_t(threads_));
}

ThreadLimit::~ThreadLimit() = default;

void parallel_for(size_t count, size_t grain, const std::function<void(size_t, size_t)>& body) {
  if (count == 0) return;
  tbb::parallel_for(tbb::blocked_range<size_t>(0, count, grain > 0 ? grain : 1),
                    [&](const tbb::blocked_range<size_t>& r) { body(r.begin(), r.end()); });
}

}  // namespace aobox
