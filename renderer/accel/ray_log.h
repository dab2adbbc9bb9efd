// The rays one thread traces while a RayLog is open on it. A temporal record
// keeps each gather cell's rays (its path's, and their shadow rays): at a
// later frame the cell's path is the same one, ray for ray, when nothing
// that moved came near any of them (cache/path_reuse.h).
#pragma once

#include <vector>

#include "renderer/accel/ray.h"

namespace trc {

namespace detail {
inline thread_local std::vector<RaySegment>* g_ray_log = nullptr;
}

// Open for its scope on the calling thread; nested logs restore the outer
// one. A task that another thread's scheduler runs meanwhile on this thread
// only adds rays (more segments, so fewer cells kept: never a wrong one).
class RayLog {
 public:
  explicit RayLog(std::vector<RaySegment>& sink) : outer_(detail::g_ray_log) {
    detail::g_ray_log = &sink;
  }
  ~RayLog() { detail::g_ray_log = outer_; }
  RayLog(const RayLog&) = delete;
  RayLog& operator=(const RayLog&) = delete;

  static bool open() { return detail::g_ray_log != nullptr; }
  // The accel's calls: a ray and how far it went (its hit, or its tfar).
  static void add(const Ray& r, float t) {
    if (std::vector<RaySegment>* s = detail::g_ray_log) s->push_back({r.o, r.d, t});
  }

 private:
  std::vector<RaySegment>* outer_;
};

}  // namespace trc
