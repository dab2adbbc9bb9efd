// Reference path tracer: unbiased, next-event estimation for every light,
// MIS (power heuristic) between emitter and BSDF sampling, Russian roulette
// after rr_start bounces, at most max_bounces indirect bounces. Samples are
// keyed by (frame, pixel, sample, dimension). The ground truth for the caches.
#pragma once

#include "renderer/core/sampler.h"
#include "renderer/render/integrator.h"
#include "renderer/render/settings.h"
#include "renderer/render/surface.h"

namespace trc {

struct PathParams {
  int spp = 16;         // /spp: camera samples per pixel
  int max_bounces = 4;  // 0: direct light only
  int rr_start = 3;     // bounces before Russian roulette may end a path
  uint64_t seed = 0;
  bool same_samples_every_frame =
      true;  // one sample sequence per pixel for every frame (no noise flicker)
  SamplerKind sampler = SamplerKind::Sobol;
  // false: the environment's light arriving straight at the first hit (its
  // light sample, and BSDF rays from there that escape) is left out: a
  // cache's pixel, whose records carry the sky's light.
  bool environment_at_first_hit = true;
  bool packets = true;  // /path/packets: a pixel's camera rays as 16-wide Embree packets
};

// Dimensions a path's scattering event takes from its sampler: pairs for the
// light (pick + point), (lobe, roulette), the direction, and a spare.
constexpr uint32_t kDimsPerBounce = 8;
// Where event b's first pair (its light sample's) starts.
constexpr uint32_t bounce_dimension(int b) {
  return 2 + kDimsPerBounce * uint32_t(b);
}

// The stream of camera sample s of a pixel (every integrator's): dimensions
// 1-2 jitter the pixel, then each bounce b takes pairs from
// bounce_dimension(b) on.
// With `per_sample` > 1, stream s of the pixel's spp * per_sample (several
// light samples per camera sample, one stratified set). With `skip` > 0,
// stream s of those that follow the pixel's first `skip` (a noisy pixel's
// added samples, which join the ones it has as one sequence).
inline Sampler camera_sampler(const PathParams& p, int frame, size_t pixel, int s,
                              int per_sample = 1, int skip = 0) {
  return Sampler::camera(p.sampler, p.seed, p.same_samples_every_frame ? 0u : uint32_t(frame),
                         pixel, uint32_t(s), uint32_t(p.spp * per_sample), uint32_t(skip));
}

void add_path_settings(SettingsRegistry& reg);
PathParams path_params(const Settings& s);

// Up to 16 camera samples of one pixel traced together. They share an origin
// and nearly a direction, so an Embree packet traces them for less than one
// ray at a time, and hits the same (except between coincident surfaces,
// where Embree's traversals may report either).
struct CameraPacket {
  static constexpr int kSize = 16;
  Sampler sampler[kSize] = {Sampler(0), Sampler(0), Sampler(0), Sampler(0), Sampler(0), Sampler(0),
                            Sampler(0), Sampler(0), Sampler(0), Sampler(0), Sampler(0), Sampler(0),
                            Sampler(0), Sampler(0), Sampler(0), Sampler(0)};  // set by trace()
  Ray ray[kSize];
  Hit hit[kSize];
  // Streams first..first+n-1 (n <= kSize) of pixel `pixel` at (x, y), as
  // camera_sampler(p, frame, pixel, s, per_sample, skip) gives them: each
  // one's ray and hit, its sampler left past the pixel jitter; as a packet
  // or one ray at a time.
  void trace(const FrameContext& ctx, const PathParams& p, size_t pixel, int x, int y, int first,
             int n, int per_sample, int skip, bool packets);
};

// One camera path's radiance split as the film's AOVs.
struct PathSample {
  Color direct{0}, indirect{0};
  Color albedo{0};
  V3f normal{0, 0, 0};
  float depth = 0;
};

// Radiance along a ray, split by how many times it was reflected after
// leaving its first hit: what the AOVs and the caches need.
struct PathRadiance {
  Color emitted{0};     // emission at the first hit (MIS-weighted when prev_pdf > 0), or the
                        // visible environment where a camera ray escapes
  Color one_bounce{0};  // emitters' light reflected once at the first hit
  Color multi{0};       // light reflected more than once
  Hit hit;              // the first hit (invalid: the ray escaped)
  SurfacePoint first;   // valid when hit is
  Color reflected() const { return one_bounce + multi; }
};

// Where a caller wants the first hit's direct light by kept_hit_direct()
// (direct.h), from a stream of its own: trc's kept gather hits, whose direct
// light the next frame re-estimates with that very estimator and stream, so
// the two agree where nothing changed. Emission that the path's own BSDF
// sample finds at the next hit is then not counted (that estimator took all
// of the direct light).
struct FirstHitLight {
  Sampler* sampler = nullptr;
  V3f emitter_point{NAN, NAN,
                    NAN};  // where its emitter sample landed (NaN: none drawn; inf: not known)
};

class PathIntegrator : public Integrator {
 public:
  explicit PathIntegrator(const PathParams& p) : p_(p) {}
  std::string name() const override { return "path"; }
  int spp() const override { return p_.spp; }
  const PathParams& params() const { return p_; }
  void render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                    const ProgressFn& progress) override;
  // Traces one path from the camera ray; exposed for tests. With `first_hit`,
  // the ray's hit, already traced (a packet) and not counted again.
  PathSample trace(const FrameContext& ctx, const Ray& ray, Sampler& sampler, uint64_t& rays,
                   const Hit* first_hit = nullptr) const;
  // Radiance arriving along `ray`, whose first hit is scattering event number
  // `bounce` of the path (0: a camera ray's hit). `prev_pdf` is the solid-angle
  // pdf of the BSDF sample that made the ray (0: not a BSDF sample, emission
  // unweighted). Bounce limits and roulette follow max_bounces and rr_start,
  // counted from the camera; sampler dimensions from bounce_dimension(). With
  // `first_light`, the first hit's direct light is taken as it says. With
  // `first_surface`, first_hit's surface, already made by the caller.
  PathRadiance radiance(const FrameContext& ctx, const Ray& ray, int bounce, float prev_pdf,
                        Sampler& sampler, uint64_t& rays, const Hit* first_hit = nullptr,
                        FirstHitLight* first_light = nullptr,
                        const SurfacePoint* first_surface = nullptr) const;

 private:
  PathParams p_;
};

}  // namespace trc
