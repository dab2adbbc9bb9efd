// Direct lighting at a surface point: every punctual light with one shadow
// ray each, plus one emitter sample weighted by MIS (power heuristic)
// against BSDF sampling. Integrators that trace BSDF rays add the other half
// with emitter_mis_weight(). Shared by the path tracer and the caches, so
// both see the same transport.
#pragma once

#include <cstdint>

#include "renderer/core/sampler.h"
#include "renderer/render/lights.h"
#include "renderer/render/surface.h"

namespace trc {

struct RayCount {
  uint64_t rays = 0;
};

// Uses three sampler values. `mis` = false takes the emitter sample alone
// (for callers that do not add BSDF-sampled emission). With `emitter_point`,
// where the emitter sample landed (left as it was when none was drawn): with
// the punctual lights, every place a shadow ray of this call may end.
Color direct_light(const Accel& accel, const FrameLights& lights, const SurfacePoint& sp,
                   const Bsdf& bsdf, const V3f& wo, Sampler& sampler, RayCount& count,
                   bool mis = true, V3f* emitter_point = nullptr);

// Solid-angle pdf with which direct_light() would have sampled the emitter
// point `hit` (distance t along unit direction wi from the shading point).
float emitter_pdf(const FrameLights& lights, const SurfacePoint& hit, float t, const V3f& wi);

}  // namespace trc
