// Direct lighting at a surface point: every punctual light with one shadow
// ray each, plus one emitter sample weighted by MIS (power heuristic)
// against BSDF sampling. Integrators that trace BSDF rays add the other half
// with emitter_mis_weight(). Shared by the path tracer and the caches, so
// both see the same transport.
#pragma once

#include <cstdint>

#include "renderer/core/sampler.h"
#include "renderer/core/warp.h"
#include "renderer/render/lights.h"
#include "renderer/render/surface.h"

namespace trc {

struct RayCount {
  uint64_t rays = 0;
};

// Uses one pair of sampler values (the next whole pair): it picks the
// environment (environment_fraction) or an emitter, and places the sample.
// `mis` = false takes the light sample alone (for callers that do not add
// BSDF-sampled emission). With `emitter_point`, where the emitter sample
// landed (left as it was when none was drawn; inf for an environment
// sample, whose shadow ray has no end): with the punctual lights, every
// place a shadow ray of this call may end. `with_env` = false leaves the
// environment out (a cache's pixel: its records carry the sky's light).
Color direct_light(const Accel& accel, const FrameLights& lights, const SurfacePoint& sp,
                   const Bsdf& bsdf, const V3f& wo, Sampler& sampler, RayCount& count,
                   bool mis = true, V3f* emitter_point = nullptr, bool with_env = true);

// Both halves of the MIS pair in one call, from one sampler (three pairs):
// direct_light() with MIS, plus one BSDF sample whose ray, if it meets an
// emitter, adds that emission with the other weight. For an estimate that
// must repeat on its own (trc's kept glossy hits, where light sampling alone
// is far noisier). Does not report an emitter point: its BSDF ray may end anywhere.
Color direct_light_pair(const Scene& scene, const Accel& accel, const FrameLights& lights,
                        const SurfacePoint& sp, const Bsdf& bsdf, const V3f& wo, Sampler& sampler,
                        RayCount& count);

// The direct light of a temporal record's kept gather hit, the estimator
// that both takes it and re-estimates it next frame: light sampling alone on
// diffuse surfaces (with where its emitter sample landed, so a mover far from
// that shadow ray cannot have changed it), the MIS pair on glossy ones
// (emitter point then not known: inf). Measured on japanese_interior's glossy
// floor border, table and bowls: light sampling alone there made the indirect
// RMSE 45 % worse than ic's MIS.
Color kept_hit_direct(const Scene& scene, const Accel& accel, const FrameLights& lights,
                      const SurfacePoint& sp, const V3f& wo, Sampler& sampler, RayCount& count,
                      V3f* emitter_point);

// Where a BSDF sample left from: the shading point and its geometric normal
// (the light pick depends on both).
struct ShadingOrigin {
  V3f p, ng;
};

// Solid-angle pdf with which direct_light() at `from` (with `with_env` as
// given) would have sampled the emitter point `hit` (distance t along unit
// direction wi from the shading point).
float emitter_pdf(const FrameLights& lights, const ShadingOrigin& from, const SurfacePoint& hit,
                  float t, const V3f& wi, bool with_env = true);

// MIS weight of emission at `hit` found by a BSDF sample of solid-angle pdf
// `bsdf_pdf` (distance t along unit wi): the other half of direct_light()'s.
inline float emitter_mis_weight(const FrameLights& lights, const ShadingOrigin& from,
                                const SurfacePoint& hit, float t, const V3f& wi, float bsdf_pdf,
                                bool with_env = true) {
  return warp::power_heuristic(bsdf_pdf, emitter_pdf(lights, from, hit, t, wi, with_env));
}

// The light a BSDF ray from `from` (solid-angle pdf `pdf`) gathers at its
// first hit where that hit only gathers emission (a path's last event, the
// BSDF half of an MIS pair): the emission there, or the sky where the ray
// escapes and `sky_sampled` (the light sample at `from` could pick it),
// unweighted, with its MIS weight against that light sample in `weight`
// (black and 0 where nothing is found). With the accel's emitter scene
// (/lights/emitter_scene), the first emitter along the ray and one shadow
// ray up to it, else a closest hit in the whole scene: the same light
// (except between coincident surfaces).
Color emission_along(const Scene& scene, const Accel& accel, const FrameLights& lights,
                     const Ray& ray, const ShadingOrigin& from, float pdf, bool sky_sampled,
                     RayCount& count, float& weight);

// MIS weight of the environment's radiance along unit wi, found by a BSDF
// sample of pdf `bsdf_pdf` from a surface of geometric normal ng.
inline float environment_mis_weight(const FrameLights& lights, const V3f& ng, const V3f& wi,
                                    float bsdf_pdf) {
  const Environment* env = lights.environment();
  if (!env) return 0.f;
  return warp::power_heuristic(bsdf_pdf, lights.environment_fraction() * env->pdf(ng, wi));
}

}  // namespace trc
