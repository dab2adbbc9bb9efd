#include "renderer/core/progress.h"

#include <unistd.h>

#include <cstdio>
#include <mutex>

namespace trc {
namespace {
std::mutex g_draw;
}  // namespace

std::string format_duration(double s) {
  char buf[32];
  double r = s + 0.5;
  if (r >= 86400.0 * 1e6) return ">1e6 days";
  long t = long(r);
  if (t >= 86400)
    std::snprintf(buf, sizeof buf, "%ldd%02ldh", t / 86400, (t / 3600) % 24);
  else if (t >= 3600)
    std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60)
    std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else
    std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

Progress::Progress(int total_frames, bool force_plain)
    : total_(total_frames), tty_(!force_plain && isatty(2)) {
  start_ = last_draw_ = std::chrono::steady_clock::now();
}

void Progress::frame_progress(int frame, double fraction) {
  auto now = std::chrono::steady_clock::now();
  if (!tty_) {
    // Farm logs: one estimate up front, once the first frame has run long
    // enough to tell (a render that takes days says so in its first minute).
    if (eta_logged_ || fraction <= 0 || now - start_ < std::chrono::seconds(10)) return;
    std::unique_lock<std::mutex> lock(g_draw, std::try_to_lock);
    if (!lock.owns_lock() || eta_logged_) return;
    eta_logged_ = true;
    double elapsed = std::chrono::duration<double>(now - start_).count();
    double done = done_ + fraction;
    std::fprintf(stderr, "trc: estimated %s for the %d frames (frame %d %.0f%% done)\n",
                 format_duration(elapsed * total_ / done).c_str(), total_, frame, fraction * 100);
    return;
  }
  std::unique_lock<std::mutex> lock(g_draw, std::try_to_lock);
  if (!lock.owns_lock() || now - last_draw_ < std::chrono::milliseconds(200)) return;
  last_draw_ = now;
  draw(frame, fraction);
}

void Progress::draw(int frame, double fraction) {
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  double done = done_ + fraction;
  double eta = done > 0 ? elapsed * (total_ - done) / done : 0;
  const int width = 30;
  int filled = total_ > 0 ? int(width * done / total_) : width;
  std::string bar(size_t(std::min(filled, width)), '#');
  bar.resize(width, '.');
  double mrays = busy_seconds_ > 0 ? rays_ / busy_seconds_ * 1e-6 : 0;
  std::fprintf(stderr, "\r[%s] %d/%d frames (frame %d %3.0f%%)  ETA %s  %.2f Mrays/s   ",
               bar.c_str(), done_, total_, frame, fraction * 100, format_duration(eta).c_str(),
               mrays);
  std::fflush(stderr);
}

void Progress::frame_done(int frame, double seconds, uint64_t rays, const std::string& extra) {
  std::lock_guard<std::mutex> lock(g_draw);
  ++done_;
  rays_ += rays;
  busy_seconds_ += seconds;
  double mrays = seconds > 0 ? rays / seconds * 1e-6 : 0;
  if (tty_) {
    std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "trc: frame %d done in %.2f s, %.2f Mrays/s%s\n", frame, seconds, mrays,
                 extra.c_str());
    draw(frame, 0);
  } else {
    std::fprintf(stderr, "trc: frame %d (%d/%d) done in %.2f s, %.2f Mrays/s%s\n", frame, done_,
                 total_, seconds, mrays, extra.c_str());
  }
}

void Progress::frame_skipped(int frame, const std::string& why) {
  std::lock_guard<std::mutex> lock(g_draw);
  ++done_;
  if (tty_) std::fprintf(stderr, "\r\033[K");
  std::fprintf(stderr, "trc: frame %d skipped: %s\n", frame, why.c_str());
}

void Progress::finish() {
  if (tty_) std::fprintf(stderr, "\r\033[K");
  double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "trc: %d frames in %s\n", done_, format_duration(elapsed).c_str());
}

}  // namespace trc
