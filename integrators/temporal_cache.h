// Temporal radiance caching (Gautron et al. 2007), irradiance records: the
// `trc` integrator. Records live across frames in a persistent store: a
// record created at t_K is used while its temporal weight allows
// (w^t > 1/a_t) and t - t_K < delta_max. Its E(t_K + 1) is estimated by
// reprojecting its gather's hit points into the next frame (cache/reprojection.h),
// which gives tau, the lifespan and, in `extrapolated` mode, the temporal
// gradients (paper eqs. 15-17). When a record that contributed to the last
// frame ends its life, a new record replaces it at the same location; when it
// covered no pixel, it is deleted. delta_max = 1 is per-frame caching: the
// store is emptied every frame and the records are exactly `ic`'s.
//
// Not here yet: interpolated temporal gradients (they need a record pass over
// the frame range and a cache file), radiance records across time.
#pragma once

#include "cache/temporal.h"
#include "integrators/irradiance_cache.h"

namespace trc {

enum class TemporalGradients { None, Extrapolated };

struct TemporalParams {
  float a_t = 0.05f;
  int delta_max = 20;
  TemporalGradients gradients = TemporalGradients::Extrapolated;
};

void add_trc_settings(SettingsRegistry& reg);
TemporalParams trc_params(const Settings& s);

class TemporalCacheIntegrator : public IrradianceCacheIntegrator {
 public:
  TemporalCacheIntegrator(const IcParams& ic, const TemporalParams& t);
  std::string name() const override { return "trc"; }
  void prepare_frame(const FrameContext& ctx) override;
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;

  // What a record knows about time; per id, alongside the store.
  struct Life {
    int32_t born = 0;       // t_K
    int lifespan = 1;       // frames it is used, its creation frame included
    float tau = 1;
    bool estimated = false; // E(t_K + 1) known
    IrradianceRecord base;  // the record at t_K (the store holds it extrapolated to the frame)
    Color gE{0};
    V3f g_r[3] = {V3f(0), V3f(0), V3f(0)};  // temporal gradients (per frame)
    V3f g_p[3] = {V3f(0), V3f(0), V3f(0)};
    V3f ng{0, 0, 1};

    float footprint = 0;
    uint64_t key = 0;       // the record's sample stream
    HemisphereSamples hits; // transient: until E(t_K + 1) is estimated
  };
  const std::vector<Life>& lives() const { return life_; }

  // E(t_K + 1) of a record from its kept hits, with the accel at frame t_K + 1
  // (exposed for tests: the reprojection's accuracy).
  HemisphereIntegral estimate_next(const FrameContext& next, const IrradianceRecord& r, const V3f& ng,
                                   const HemisphereSamples& hits, uint64_t key) const;
  // A record's grid gathered afresh at ctx, with its direct parts estimated as
  // the reprojection does (tests: the true E(t+1) on the same estimator).
  HemisphereSamples gather_restated(const FrameContext& ctx, const V3f& p, const V3f& n, const V3f& ng,
                                    uint64_t key) const;

 private:
  void reset(const FrameContext& ctx);
  static uint64_t record_key_of(const Life& l) { return l.key; }
  TemporalParams t_;
  std::vector<Life> life_;
  int last_frame_ = -1;
  struct {
    int created = 0, replaced = 0, deleted = 0, reused = 0, estimated = 0;
    size_t hit_bytes_peak = 0;
    double estimate_seconds = 0;
  } frame_stats_;
};

}  // namespace trc
