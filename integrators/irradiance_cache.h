// Ward irradiance caching (the paper's per-frame baseline, `ic`): direct
// light traced per pixel sample; indirect diffuse light interpolated from
// sparse records (irradiance + rotation and translation gradients) placed
// coarse-to-fine where no record covers a pixel; glossy lobes' indirect light
// traced. The cache is emptied at every frame start (per-frame mode).
//
// Transport: a record gathers, over its M x N hemisphere, the light reflected
// at each hit (direct light there plus further bounces by path continuation,
// up to /path/max_bounces counted from the camera); emission seen from the
// record is left out, because the pixel's direct light (traced, with MIS)
// already holds it. So `ic`'s indirect AOV estimates exactly the path tracer's.
#pragma once

#include <memory>

#include "cache/gbuffer.h"
#include "cache/hemisphere_gather.h"
#include "cache/placement.h"
#include "cache/record_store.h"
#include "integrators/path.h"

namespace trc {

struct IcParams {
  float a = 0.2f;  // spatial accuracy
  int spp = 4;     // direct-light samples per pixel
  bool splat = false;
  GatherParams gather;
  float min_radius_px = 1.5f, max_radius_px = 20.f;  // influence radius a R, in pixels
  bool debug_records = false;
  PathParams path;  // the transport: bounces, roulette, seed
};

void add_ic_settings(SettingsRegistry& reg);
IcParams ic_params(const Settings& s);

class IrradianceCacheIntegrator : public Integrator {
 public:
  explicit IrradianceCacheIntegrator(const IcParams& p);
  std::string name() const override { return "ic"; }
  int spp() const override { return p_.spp; }
  void prepare_frame(const FrameContext& ctx) override;
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;

  // A record at (p, n), gathered with the sample stream `key`; exposed for tests.
  IrradianceRecord compute_record(const FrameContext& ctx, const V3f& p, const V3f& n,
                                  const V3f& ng, float footprint, uint64_t key,
                                  uint64_t& rays) const;
  // The raw hemisphere of a record (tests, benchmarks).
  void gather(const FrameContext& ctx, const V3f& p, const V3f& n, const V3f& ng, uint64_t key,
              HemisphereSamples& out, uint64_t& rays) const;
  const RecordStore& store() const { return *store_; }
  const GBuffer& gbuffer() const { return gb_; }
  const IcParams& params() const { return p_; }

 private:
  void fill_gbuffer(const FrameContext& ctx);
  IcParams p_;
  PathIntegrator full_, direct_;  // the transport, and the same with direct light only
  GBuffer gb_;
  std::unique_ptr<RecordStore> store_;
  PlacementStats placement_;
  double gbuffer_seconds_ = 0, record_seconds_ = 0;
  uint64_t record_rays_ = 0;
};

}  // namespace trc
