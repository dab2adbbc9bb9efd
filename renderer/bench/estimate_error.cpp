#include "renderer/bench/estimate_error.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "cache/hemisphere.h"
#include "integrators/temporal_cache.h"

namespace trc {
namespace {
double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

EstimateErrors estimate_errors(const Settings& settings, Session& session, int first, int count) {
  Settings s = settings;
  s.set("/trc/gradients", "extrapolated", "bench");
  Job job = Job::from(s);
  TemporalCacheIntegrator trc(ic_params(s), trc_params(s, job));
  EstimateErrors out;
  std::vector<double> truths;
  for (int f = first; f < first + count - 1; ++f) {
    FrameContext c0 = session.frame(f);
    double t0 = now();
    trc.prepare_frame(c0);
    std::vector<TemporalCacheIntegrator::Life> lives = trc.lives();
    out.record_seconds += now() - t0;
    FrameContext c1 = session.frame(f + 1);
    FrameChange change = trc.change_to(c1);
    for (const auto& l : lives) {
      if (l.born != f || l.hits.hit_instance.empty()) continue;
      ++out.created;
      double te = now();
      // Timed as trc runs it: E(t+1) and E(t) on the coarse grid (what tau
      // needs); the prediction of E(t+1) is E(t) times their ratio.
      HemisphereSamples coarse = coarse_grid(l.hits);
      Color next = trc.next_irradiance(c1, l.base, coarse, l.key, change);
      Color was = hemisphere_irradiance(coarse);
      Color e0 = hemisphere_irradiance(l.hits), est = e0;
      for (int c = 0; c < 3; ++c)
        if (was[c] > 0.f) est[c] = e0[c] * next[c] / was[c];
      out.estimate_seconds += now() - te;
      ++out.estimated;
      double tg = now();
      HemisphereIntegral truth =
          integrate_hemisphere(trc.gather_kept(c1, l.base.p, l.base.n, l.ng, l.key));
      out.gather_seconds += now() - tg;
      double t = luminance(truth.E);
      truths.push_back(t);
      out.reprojection.push_back(std::abs(luminance(est) - t));
      out.constant.push_back(std::abs(luminance(e0) - t));
    }
    session.frame(f);  // back to f: the next prepare_frame continues the sequence
    Film film(job.width, job.height);
    FrameStats st;
    trc.render_frame(c0, film, st, [](double) {});  // coverage for the next frame's decisions
  }
  std::vector<double> sorted = truths;
  std::sort(sorted.begin(), sorted.end());
  double floor = sorted.empty() ? 1 : 0.05 * sorted[sorted.size() / 2];
  for (size_t i = 0; i < truths.size(); ++i) {
    out.reprojection[i] /= std::max(truths[i], floor);
    out.constant[i] /= std::max(truths[i], floor);
  }
  return out;
}

ErrorSummary summarize(std::vector<double> v) {
  ErrorSummary s;
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  s.min = v.front();
  s.max = v.back();
  for (double x : v) s.mean += x / double(v.size());
  s.median = v[v.size() / 2];
  return s;
}

}  // namespace trc
