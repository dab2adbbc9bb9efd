// Progress for a frame sequence: a redrawn bar with ETA and rays/s on a
// terminal, one plain log line per frame otherwise (farm logs), plus one
// estimate of the whole run's time after its first ten seconds. Durations
// past a day read as days (3d04h).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <string>

namespace trc {

// "45s", "12m05s", "3h20m", "3d04h" (">1e6 days" beyond).
std::string format_duration(double seconds);

class Progress {
 public:
  Progress(int total_frames, bool force_plain = false);
  // Fraction of the current frame done, in [0, 1]; cheap, callable from any thread.
  void frame_progress(int frame, double fraction);
  void frame_done(int frame, double seconds, uint64_t rays, const std::string& extra);
  void frame_skipped(int frame, const std::string& why);
  void finish();

 private:
  void draw(int frame, double fraction);
  int total_, done_ = 0;
  bool tty_;
  std::atomic<bool> eta_logged_{false};
  uint64_t rays_ = 0;
  double busy_seconds_ = 0;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace trc
