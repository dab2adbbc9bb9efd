// Ward irradiance caching (the paper's per-frame baseline, `ic`): direct
// light traced per pixel sample; indirect diffuse light interpolated from
// sparse records (irradiance + rotation and translation gradients) placed
// coarse-to-fine where no record covers a pixel; glossy lobes' indirect light
// traced. With radiance caching on (`rc`, Krivanek et al. 2005), glossy lobes
// of exponent <= 2 n^2 (n bands) take their indirect light from radiance
// records (HSH coefficients with translation gradients) instead; a material
// with both lobes uses both kinds of record; sharper lobes are traced. The
// caches are emptied at every frame start (per-frame mode).
//
// Transport: a record gathers, over its M x N hemisphere, the light reflected
// at each hit (direct light there plus further bounces by path continuation,
// up to /path/max_bounces counted from the camera); emission seen from the
// record is left out, because the pixel's direct light (traced, with MIS)
// already holds it. So `ic`'s indirect AOV estimates exactly the path tracer's.
// With /ic/further_bounces = "cache", a gather hit's direct light stays
// explicit and its further bounces come from a secondary irradiance cache
// (cache/secondary_cache.h; its glossy lobe, if any, still traces one path):
// the bias that adds is the secondary records' interpolation error, bounded
// by /ic/secondary_a as Ward's a bounds the primary records'.
#pragma once

#include <atomic>
#include <memory>

#include "cache/gbuffer.h"
#include "cache/gl_splat.h"
#include "cache/hemisphere_gather.h"
#include "cache/interpolation.h"
#include "cache/phong_hsh.h"
#include "cache/placement.h"
#include "cache/radiance_record.h"
#include "cache/record_store.h"
#include "cache/secondary_cache.h"
#include "cache/splat.h"
#include "integrators/hit_budget.h"
#include "integrators/path.h"

namespace trc {

struct IcParams {
  float a = 0.2f;                    // spatial accuracy
  bool splat = false;                // /ic/gather = "splat": the CPU splat
  bool gpu = false;                  // /ic/gather = "gpu": the GPU splat (cache/gl_splat.h)
  int light_samples = 1;             // direct-light samples per camera sample
  float adaptive_threshold = 0.03f;  // a pixel noisier than this is shaded again...
  int adaptive_factor = 32;          // ...with up to this many times its samples
  GatherParams gather;
  float min_radius_px = 1.5f, max_radius_px = 20.f;  // influence radius a R, in pixels
  bool debug_records = false;
  bool radiance = false;      // radiance records for glossy lobes (`rc`)
  float rc_a = 0.2f;          // their accuracy
  int rc_order = 4;           // HSH bands n: n^2 coefficients per channel
  PathParams path;            // the transport: bounces, roulette, seed
  SecondaryParams secondary;  // a gather hit's further bounces from a cache (else a path)
  bool lobe_records = true;   // /ic/lobe_further = "records": a traced glossy lobe's hit from them
};

void add_ic_settings(SettingsRegistry& reg);
void add_rc_settings(SettingsRegistry& reg);
IcParams ic_params(const Settings& s, bool radiance = false);

class IrradianceCacheIntegrator : public Integrator {
 public:
  explicit IrradianceCacheIntegrator(const IcParams& p);
  std::string name() const override { return p_.radiance ? "rc" : "ic"; }
  int spp() const override { return p_.path.spp; }
  uint64_t working_bytes(const Job& job) const override;
  void set_memory_budget(uint64_t bytes, const std::string& origin) override {
    hit_budget_.set_limit(bytes, origin);
  }
  void prepare_frame(const FrameContext& ctx) override;
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;

  // A record at (p, n), gathered with the sample stream `key`; exposed for tests.
  // With `keep`, the gathered hemisphere (with its hits) is returned there,
  // and with `reuse` also its paths, or cells taken from an earlier gather.
  IrradianceRecord compute_record(const FrameContext& ctx, const V3f& p, const V3f& n,
                                  const V3f& ng, float footprint, uint64_t key, uint64_t& rays,
                                  HemisphereSamples* keep = nullptr,
                                  const CellReuse* reuse = nullptr) const;
  // A radiance record at (p, n).
  RadianceRecord compute_radiance_record(const FrameContext& ctx, const V3f& p, const V3f& n,
                                         const V3f& ng, float footprint, uint64_t key,
                                         uint64_t& rays, HemisphereSamples* keep = nullptr) const;
  // The raw hemisphere of a record (tests, benchmarks).
  void gather(const FrameContext& ctx, const V3f& p, const V3f& n, const V3f& ng, uint64_t key,
              HemisphereSamples& out, uint64_t& rays, bool keep_hits = false,
              const CellReuse* reuse = nullptr) const;
  const RecordStore& store() const { return *store_; }
  const RadianceStore* radiance_store() const { return rstore_.get(); }
  // The BRDF table of a cached exponent, or null.
  const PhongHshTable* table(float exponent) const;
  const GBuffer& gbuffer() const { return gb_; }
  const IcParams& params() const { return p_; }

 protected:
  void fill_gbuffer(const FrameContext& ctx);
  // The frame in a new record's sample stream. With the same samples every
  // frame, per-frame caching draws a pixel's record with the same stream in
  // every frame, so where nothing changed its record is the same and does not
  // flicker (cube_in_a_box's quick bench: flicker 5 times lower). `trc`
  // overrides it: its records carry their stream through their lives, and a
  // new one keyed by its frame never shares a live one's.
  virtual uint64_t key_frame(const FrameContext& ctx) const;
  // The sample stream of the record a frame places at a pixel.
  uint64_t record_key(const FrameContext& ctx, size_t pixel) const;
  uint64_t radiance_record_key(const FrameContext& ctx,
                               size_t pixel) const;  // likewise, radiance records
  void prepare_tables(const Scene& scene);
  IcParams p_;
  std::vector<std::pair<float, std::unique_ptr<PhongHshTable>>> tables_;  // per cached exponent
  std::unique_ptr<RadianceStore> rstore_;
  PlacementStats rplacement_;
  double rrecord_seconds_ = 0;
  mutable std::atomic<uint64_t> dropped_cells_{
      0};                         // non-finite gather cells since the last frame's stats
  PathIntegrator full_, direct_;  // the transport, and the same with direct light only
  GBuffer gb_;
  std::unique_ptr<RecordStore> store_;
  PlacementStats placement_;
  double gbuffer_seconds_ = 0, record_seconds_ = 0;
  uint64_t record_rays_ = 0;
  // Whether the next frame reads the records' coverage from this frame's
  // shading (trc keeping its records frame by frame: deletion). ic makes a
  // new cache each frame, and trc's shading pass rebuilds its records from
  // versions: they skip the count.
  bool coverage_after_shading_ = false;
  // With IcParams::secondary.on: emptied each frame (trc carries it over);
  // commit() after each parallel batch of records (cache/secondary_cache.h).
  mutable SecondaryCache secondary_;
  // trc's kept gather hits against the memory limit (hit_budget.h): its
  // records reserve there, and so do secondary records that keep hits.
  mutable HitBudget hit_budget_;
  void reset_secondary(const FrameContext& ctx, bool keep_hits = false);
  static Imath::Box3f scene_bounds(const FrameContext& ctx);
  // A gather hit (scattering event `bounce`) shaded by path continuation;
  // `kept`: its direct light from the stream of cell `cell` of record `key`.
  GatherSample path_gather_sample(const FrameContext& ctx, const Ray& ray, const Hit& hit,
                                  int bounce, uint64_t key, size_t cell, bool kept, Sampler& s,
                                  uint64_t& rays) const;
  // parallel_for in batches of 32 with the secondary cache's merge between
  // them, for record computations outside placement (trc's replacements).
  void in_batches(size_t n, const std::function<void(size_t)>& f);
  // A secondary record at a gather hit (p, n), from the stream `key`.
  IrradianceRecord secondary_record(const FrameContext& ctx, const V3f& p, const V3f& n,
                                    const V3f& ng, uint64_t key, uint64_t& rays,
                                    HemisphereSamples* keep = nullptr) const;
  // The light a traced glossy lobe sample (a camera sample's) finds: what its
  // hit reflects toward it, without the hit's emission (the pixel's direct
  // light took that); with `lobe_records`, from the irradiance records where
  // they cover a diffuse hit (counted in from_records), else by a path.
  Color lobe_light(const FrameContext& ctx, const Ray& ray, Sampler& s, uint64_t& rays,
                   uint64_t& from_records, std::vector<std::pair<uint32_t, float>>& scratch) const;
  // A gather hit's light beyond its direct light, by the secondary cache.
  Color further_bounces(const FrameContext& ctx, const SurfacePoint& sp, const V3f& wo,
                        SecondaryCache::View& view, size_t cell, Sampler& s, uint64_t& rays) const;
  std::vector<uint32_t> strongest_;  // per pixel, the heaviest irradiance record (debug views)
  std::unique_ptr<GlSplat> gpu_;     // with /ic/gather = "gpu"
  // Placement's coverage function of a store kind, by the chosen gather.
  template <class Store>
  std::function<std::vector<char>(const Store&, const std::vector<size_t>&)> coverage_fn(
      const FrameContext& ctx, const std::vector<uint8_t>& mask) {
    if (gpu_) return gl_splat_coverage<Store>(*gpu_, ctx.camera, gb_, mask);
    if (p_.splat) return splat_coverage<Store>(ctx.camera, gb_, mask);
    return Placement<Store>::octree_coverage(gb_);
  }
  // Each record's coverage on the pixel-centre G-buffer, by the chosen gather.
  template <class Store>
  void count_record_coverage(const FrameContext& ctx, Store& store,
                             const std::vector<uint8_t>& mask) {
    if (gpu_)
      gl_count_coverage(*gpu_, store, ctx.camera, gb_, mask);
    else
      count_coverage_by_weight(store, gb_, mask);
  }
};

}  // namespace trc
