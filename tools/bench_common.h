// Shared pieces of the speed-against-error benchmarks: one scene and session,
// frames rendered with any integrator and timed, RMSE against a reference.
#pragma once

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "integrators/registry.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

namespace trc::bench {

inline double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Run {
  std::vector<Film> films;
  double seconds = 0;  // per frame
  std::vector<FrameStats> stats;
  double stat(const std::string& name) const {  // per-frame mean of a numeric stat
    double s = 0;
    for (const FrameStats& f : stats)
      for (const auto& [k, v] : f.numbers)
        if (k == name) s += v;
    return stats.empty() ? 0 : s / double(stats.size());
  }
};

class Bench {
 public:
  Bench(const std::string& settings_file, int first, int count, int w, int h)
      : base(Settings::load(all_settings(), settings_file)), first_(first), count_(count) {
    base.set("/resolution", Json::array({w, h}), "bench");
    base.set("/frames/start", first, "bench");
    base.set("/frames/end", first + count - 1, "bench");
    job_ = Job::from(base);
    scene_ = load_scene(job_);
    session_ = std::make_unique<Session>(scene_, job_, base);
  }
  Run run(Integrator& in) {
    Run r;
    for (int f = first_; f < first_ + count_; ++f) {
      FrameContext ctx = session_->frame(f);
      FrameStats st;
      double t0 = now();
      r.films.push_back(session_->render(in, ctx, st));
      r.seconds += now() - t0;
      r.stats.push_back(st);
    }
    r.seconds /= count_;
    return r;
  }
  const Job& job() const { return job_; }
  Session& session() { return *session_; }
  Settings base;

 private:
  int first_, count_;
  Job job_;
  Scene scene_;
  std::unique_ptr<Session> session_;
};

// RMSE of the indirect AOV over pixels where mask is set (all when empty), mean over frames.
inline double rmse_indirect(const Run& run, const Run& ref, const std::vector<char>& mask = {}) {
  double total = 0;
  for (size_t f = 0; f < run.films.size(); ++f) {
    double s = 0;
    size_t n = 0;
    for (size_t i = 0; i < run.films[f].pixel_count(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      for (int c = 0; c < 3; ++c) s += std::pow(double(run.films[f].indirect[i][c]) - ref.films[f].indirect[i][c], 2);
      n += 3;
    }
    total += std::sqrt(s / double(std::max<size_t>(n, 1)));
  }
  return total / double(run.films.size());
}

inline double mean_indirect(const Run& ref, const std::vector<char>& mask = {}) {
  double s = 0;
  size_t n = 0;
  for (const Film& f : ref.films)
    for (size_t i = 0; i < f.pixel_count(); ++i) {
      if (!mask.empty() && !mask[i]) continue;
      s += (f.indirect[i].x + f.indirect[i].y + f.indirect[i].z) / 3;
      ++n;
    }
  return s / double(std::max<size_t>(n, 1));
}

}  // namespace trc::bench
