// Reference path tracer: unbiased, next-event estimation for every light,
// MIS (power heuristic) between emitter and BSDF sampling, Russian roulette
// after rr_start bounces, at most max_bounces indirect bounces. Samples are
// keyed by (frame, pixel, sample, dimension). The ground truth for the caches.
#pragma once

#include "renderer/core/sampler.h"
#include "renderer/render/integrator.h"
#include "renderer/render/settings.h"

namespace trc {

struct PathParams {
  int spp = 16;
  int max_bounces = 4;  // 0: direct light only
  int rr_start = 3;     // bounces before Russian roulette may end a path
  uint64_t seed = 0;
};

void add_path_settings(SettingsRegistry& reg);
PathParams path_params(const Settings& s);

// One camera path's radiance split as the film's AOVs.
struct PathSample {
  Color direct{0}, indirect{0};
  Color albedo{0};
  V3f normal{0, 0, 0};
  float depth = 0;
};

class PathIntegrator : public Integrator {
 public:
  explicit PathIntegrator(const PathParams& p) : p_(p) {}
  std::string name() const override { return "path"; }
  int spp() const override { return p_.spp; }
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;
  // Traces one path from the camera ray; exposed for tests.
  PathSample trace(const FrameContext& ctx, const Ray& ray, Sampler& sampler,
                   uint64_t& rays) const;

 private:
  PathParams p_;
};

}  // namespace trc
