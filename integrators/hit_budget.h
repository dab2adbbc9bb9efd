// The memory trc's kept gather hits may take. A record keeps its gather's
// hits (cell directions, hit points, instances, direct light) until the next
// frame estimates E(t+1) from them: about 340 KB a record at 64 x 64 cells,
// 2.8 GB on frame 0 of cube_in_a_box at 640x480, which the job's estimate
// up front cannot count (the number of records is known only as they are
// placed). Each record that will keep hits reserves its grid's bytes before
// it is gathered; one that would pass the budget (/limits/memory_gb less the
// frame's own estimate) stops the job with an error that names the setting,
// before the allocation. Frames already written stay written.
#pragma once

#include <atomic>
#include <cstdint>
#include <sstream>
#include <string>

#include "renderer/core/error.h"

namespace trc {

class HitBudget {
 public:
  // Bytes the hits may hold (UINT64_MAX: no limit), and where the limit is set.
  void set_limit(uint64_t bytes, std::string origin) {
    limit_ = bytes;
    origin_ = std::move(origin);
  }
  uint64_t limit() const { return limit_; }
  // What the kept hits hold now (at a frame's start, once last frame's were dropped).
  void set_held(uint64_t bytes) { held_ = bytes; }
  // For what a record may keep or not (its paths): takes `bytes` only while
  // what is held stays within `share` of the limit; safe from worker threads.
  bool try_reserve(uint64_t bytes, double share) {
    const uint64_t cap = limit_ == UINT64_MAX ? UINT64_MAX : uint64_t(double(limit_) * share);
    uint64_t now = held_.load();
    do {
      if (now + bytes > cap) return false;
    } while (!held_.compare_exchange_weak(now, now + bytes));
    return true;
  }
  // Bytes given back (what a caller freed of what it held).
  void release(uint64_t bytes) { held_.fetch_sub(bytes); }
  uint64_t held() const { return held_.load(); }
  // Before gathering a record whose hits take `bytes`; safe from worker threads.
  void reserve(uint64_t bytes, int frame) {
    uint64_t now = held_.fetch_add(bytes) + bytes;
    if (now <= limit_) return;
    std::ostringstream o;
    o.precision(3);
    o << "frame " << frame << ": trc keeps each record's gather hits until the next frame ("
      << double(bytes) / 1024.0 << " KiB a record), and this frame's records need more than the "
      << double(limit_) / double(uint64_t(1) << 30)
      << " GiB the limit leaves after the frame's own estimate; lower /resolution or "
         "/ic/hemisphere_m and /ic/hemisphere_n, set /trc/reuse_paths false (its paths take "
         "up to half), or raise /limits/memory_gb";
    throw InputError(origin_, "/limits/memory_gb", o.str());
  }

 private:
  uint64_t limit_ = UINT64_MAX;
  std::atomic<uint64_t> held_{0};
  std::string origin_;
};

}  // namespace trc
