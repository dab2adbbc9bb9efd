// A job for integration tests: settings from a file with overrides, the
// scene, and renders of one frame or of the whole range.
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/core/sampler.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

namespace trc::test {

struct TestJob {
  Settings settings;
  Job job;
  Scene scene;
  TestJob(const std::string& file, const std::vector<std::pair<std::string, Json>>& sets)
      : settings(Settings::load(all_settings(), file)) {
    for (auto& [k, v] : sets) settings.set(k, v, "test");
    job = Job::from(settings);
    scene = load_scene(job);
  }
  // The first frame, with a fresh integrator and session, on `threads` threads (0: all).
  Film render(FrameStats* out_stats = nullptr, int threads = 0) {
    ThreadLimit limit(threads);
    auto integrator = create_integrator(settings);
    Session session(scene, job, settings);
    FrameStats stats;
    Film f = session.render(*integrator, session.frame(job.frame_start), stats);
    if (out_stats) *out_stats = stats;
    return f;
  }
  // Every frame of the job through the frame-loop hooks (begin_sequence first).
  std::vector<Film> render_all(Integrator& in) {
    Session session(scene, job, settings);
    std::vector<int> frames;
    for (int f = job.frame_start; f <= job.frame_end; ++f) frames.push_back(f);
    in.begin_sequence(frames, [&](int f) { return session.frame(f); });
    std::vector<Film> out;
    for (int f : frames) {
      FrameStats st;
      out.push_back(session.render(in, session.frame(f), st));
    }
    return out;
  }
};

// The loader's error message for `path`, failing the test when it loads.
inline std::string load_error(const std::string& path) {
  try {
    load_gltf(path);
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no error for " << path;
  return "";
}

// A per-frame number an integrator reported; -1 when absent.
inline double stat(const FrameStats& s, const std::string& name) {
  for (const auto& [k, v] : s.numbers)
    if (k == name) return v;
  return -1;
}

// The mean of a film's beauty luminance, and its RMSE against another's.
inline double mean_luminance(const Film& f) {
  double s = 0;
  for (size_t i = 0; i < f.pixel_count(); ++i) s += luminance(f.beauty[i]);
  return s / double(f.pixel_count());
}
inline double rmse_luminance(const Film& a, const Film& ref) {
  double s = 0;
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    double d = luminance(a.beauty[i]) - luminance(ref.beauty[i]);
    s += d * d;
  }
  return std::sqrt(s / double(a.pixel_count()));
}

// A uniform direction on the unit sphere from two of s's numbers.
inline V3f random_unit(Sampler& s) {
  float z = 1.f - 2.f * s.next(), phi = 2.f * kPi * s.next();
  float r = std::sqrt(std::max(0.f, 1.f - z * z));
  return V3f(r * std::cos(phi), r * std::sin(phi), z);
}

// Pixels away from silhouettes: depth's second differences vanish (planes),
// both ways and diagonally. The caches interpolate at pixel centres and the
// path tracer averages over the pixel, so comparisons of the two use these.
inline std::vector<size_t> smooth_pixels(const Film& r) {
  std::vector<size_t> out;
  for (int y = 1; y + 1 < r.height; ++y)
    for (int x = 1; x + 1 < r.width; ++x) {
      auto D = [&](int dx, int dy) { return r.depth[r.index(x + dx, y + dy)]; };
      float d = D(0, 0);
      bool ok = d > 0;
      for (auto [dx, dy] : {std::pair{1, 0}, {0, 1}, {1, 1}, {1, -1}})
        ok = ok && std::abs(D(dx, dy) + D(-dx, -dy) - 2 * d) < 0.02f * d;
      if (ok) out.push_back(r.index(x, y));
    }
  return out;
}

// A job kept open across frames: one integrator and session, so a cache
// integrator's records persist from frame to frame as in a render.
struct Seq {
  Settings settings;
  Job job;
  Scene scene;
  std::unique_ptr<Integrator> integrator;
  std::unique_ptr<Session> session;
  Seq(const std::string& file, const std::vector<std::pair<std::string, Json>>& sets)
      : settings(Settings::load(all_settings(), file)) {
    for (auto& [k, v] : sets) settings.set(k, v, "test");
    job = Job::from(settings);
    scene = load_scene(job);
    integrator = create_integrator(settings);
    session = std::make_unique<Session>(scene, job, settings);
  }
  Film frame(int f, FrameStats* st = nullptr) {
    FrameStats s;
    Film film = session->render(*integrator, session->frame(f), s);
    if (st) *st = s;
    return film;
  }
};

}  // namespace trc::test
