// The one place that includes oneTBB. Work is split into index ranges; the
// result of a job never depends on how the range is split.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace trc {

// Limits worker threads for its lifetime (0 = all cores).
class ThreadLimit {
 public:
  explicit ThreadLimit(int threads);
  ~ThreadLimit();
  static int hardware_threads();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Calls fn(i) for i in [0, n), in parallel, grain one item.
void parallel_for(size_t n, const std::function<void(size_t)>& fn);

}  // namespace trc
