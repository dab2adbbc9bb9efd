#include "renderer/render/direct.h"

#include "renderer/core/spherical_triangle.h"
#include "renderer/core/warp.h"

namespace trc {

namespace {

// The solid angle emitter em fills at p when direct light samples it by
// solid angle there, else 0 (sampled by area). Both sides of the MIS pair
// ask this with the same point, so they make the same choice.
float spherical_solid_angle(const FrameLights& lights, const Emitter& em, const V3f& p) {
  if (lights.sampling() != EmitterSampling::SolidAngle) return 0.f;
  // A one-sided triangle's back sends nothing: the area sample finds that
  // as before (and reports its point).
  if (!em.two_sided && !((p - em.p0).dot(em.n) > 0.f)) return 0.f;
  // Far from the triangle against its size, its area pdf hardly varies over
  // it, and sampling by area costs less (by solid angle everywhere: path
  // tracing cube_in_a_box a third slower at the same error): only points
  // within two reaches of its bounding sphere take the solid angle (a
  // squared distance: no square root for the far points, the most).
  if ((p - em.centre).length2() > em.solid_angle_gate2) return 0.f;
  float omega = spherical_triangle_solid_angle(p, em.p0, em.p0 + em.e1, em.p0 + em.e2);
  return omega >= kMinSphericalSolidAngle && omega <= kMaxSphericalSolidAngle ? omega : 0.f;
}

// Barycentrics (of e1, e2) where the ray from p along unit w meets emitter
// em's plane (Moller-Trumbore), pulled into the triangle: w came from its
// solid angle, so only rounding puts it outside.
V2f plane_barycentrics(const Emitter& em, const V3f& p, const V3f& w) {
  V3f pv = w.cross(em.e2);
  float det = em.e1.dot(pv);
  if (det == 0.f) return V2f(1.f / 3.f);
  V3f tv = p - em.p0;
  float b1 = tv.dot(pv) / det;
  float b2 = w.dot(tv.cross(em.e1)) / det;
  if (!std::isfinite(b1) || !std::isfinite(b2)) return V2f(1.f / 3.f);
  b1 = std::max(b1, 0.f);
  b2 = std::max(b2, 0.f);
  float sum = b1 + b2;
  if (sum > 1.f) {
    b1 /= sum;
    b2 /= sum;
  }
  return V2f(b1, b2);
}

}  // namespace

Color direct_light(const Accel& accel, const FrameLights& lights, const SurfacePoint& sp,
                   const Bsdf& bsdf, const V3f& wo, Sampler& sampler, RayCount& count, bool mis,
                   V3f* emitter_point, bool with_env) {
  Color L(0);
  sampler.align_pair();
  if (bsdf.is_black()) {
    sampler.set_dimension(sampler.dimension() + 2);
    return L;
  }
  for (const WorldLight& l : lights.punctual()) {
    V3f wi;
    Color arriving;
    Ray shadow;
    if (l.type == LightType::Directional) {
      wi = -l.direction;
      arriving = l.intensity;
      shadow = spawn_ray(sp.p, sp.ng, wi);
    } else {
      V3f d = l.position - sp.p;
      float dist2 = d.length2();
      if (dist2 <= 0.f) continue;
      wi = d / std::sqrt(dist2);
      arriving = l.intensity / dist2;
      if (l.type == LightType::Spot)
        arriving *= spot_falloff((-wi).dot(l.direction), l.cos_inner, l.cos_outer);
      shadow = spawn_ray(sp.p, sp.ng, wi);
      shadow.tfar = (l.position - shadow.o).length();
    }
    if (wi.dot(sp.ng) <= 0.f || is_black(arriving)) continue;
    Color f = bsdf.eval(wo, wi);
    if (is_black(f)) continue;
    ++count.rays;
    if (accel.occluded(shadow)) continue;
    L += mul(f, arriving) * wi.dot(bsdf.normal());
  }

  // One 2D pair for the environment and the whole emitter set: the first
  // value picks one and, rescaled within its slot, places the point with the
  // second, so a pixel's stratified pairs stay stratified over the lamp (its
  // area, or its solid angle: both maps are continuous).
  float u1 = sampler.next(), u2 = sampler.next();
  float pe = lights.environment_fraction(with_env);
  if (u1 < pe) {
    u1 = std::min(u1 / pe, 0x1.fffffep-1f);
    if (emitter_point) *emitter_point = V3f(INFINITY);
    EnvironmentSample es = lights.environment()->sample(sp.ng, u1, u2);
    if (!(es.pdf > 0.f) || is_black(es.L) || es.wi.dot(sp.ng) <= 0.f) return L;
    Color f = bsdf.eval(wo, es.wi);
    if (is_black(f)) return L;
    ++count.rays;
    if (accel.occluded(spawn_ray(sp.p, sp.ng, es.wi))) return L;
    float pdf = pe * es.pdf;
    float w = mis ? warp::power_heuristic(pdf, bsdf.pdf(wo, es.wi)) : 1.f;
    return L + mul(f, es.L) * (es.wi.dot(bsdf.normal()) * w / pdf);
  }
  if (pe > 0.f) u1 = std::min((u1 - pe) / (1.f - pe), 0x1.fffffep-1f);
  float pmf;
  int e = lights.pick(u1, sp.p, sp.ng, pmf, &u1);
  pmf *= 1.f - pe;
  if (e < 0 || pmf <= 0.f) return L;
  const Emitter& em = lights.emitters()[size_t(e)];
  float omega = spherical_solid_angle(lights, em, sp.p);
  V2f b;
  if (omega > 0.f) {
    b = plane_barycentrics(
        em, sp.p,
        sample_spherical_triangle(sp.p, em.p0, em.p0 + em.e1, em.p0 + em.e2, omega, u1, u2));
  } else {
    b = warp::uniform_triangle(u1, u2);
  }
  V3f q = em.p0 + b.x * em.e1 + b.y * em.e2;
  if (emitter_point) *emitter_point = q;
  V3f d = q - sp.p;
  float dist2 = d.length2();
  if (dist2 <= 0.f) return L;
  float dist = std::sqrt(dist2);
  V3f wi = d / dist;
  float cos_l = -wi.dot(em.n);
  if (em.two_sided) cos_l = std::abs(cos_l);
  if (cos_l <= 0.f || wi.dot(sp.ng) <= 0.f) return L;
  Color f = bsdf.eval(wo, wi);
  if (is_black(f)) return L;
  float pdf = omega > 0.f ? pmf / omega : pmf / em.area * dist2 / cos_l;
  // The emitter's side of the shadow ray: offset along its normal toward p.
  V3f nq = em.n.dot(-wi) >= 0.f ? em.n : -em.n;
  ++count.rays;
  Ray shadow = spawn_shadow_ray(sp.p, sp.ng, q + surface_epsilon(q) * nq);
  if (accel.occluded(shadow)) return L;
  float w = mis ? warp::power_heuristic(pdf, bsdf.pdf(wo, wi)) : 1.f;
  L += mul(f, lights.radiance(em, b)) * (wi.dot(bsdf.normal()) * w / pdf);
  return L;
}

Color direct_light_pair(const Scene& scene, const Accel& accel, const FrameLights& lights,
                        const SurfacePoint& sp, const Bsdf& bsdf, const V3f& wo, Sampler& sampler,
                        RayCount& count) {
  Color L = direct_light(accel, lights, sp, bsdf, wo, sampler, count, true);
  if (bsdf.is_black() || (lights.emitters().empty() && !lights.environment())) return L;
  float u0 = sampler.next();
  sampler.next();  // the lobe's pair partner (the path's roulette slot)
  float u1 = sampler.next(), u2 = sampler.next();
  BsdfSample bs = bsdf.sample(wo, u0, u1, u2);
  if (bs.pdf <= 0.f || is_black(bs.f) || bs.wi.dot(sp.ng) <= 0.f) return L;
  float w = 0.f;
  Color le = emission_along(scene, accel, lights, spawn_ray(sp.p, sp.ng, bs.wi), {sp.p, sp.ng},
                            bs.pdf, true, count, w);
  if (is_black(le)) return L;
  return L + mul(bs.f, le) * (std::abs(bs.wi.dot(sp.ns)) * w / bs.pdf);
}

Color emission_along(const Scene& scene, const Accel& accel, const FrameLights& lights,
                     const Ray& ray, const ShadingOrigin& from, float pdf, bool sky_sampled,
                     RayCount& count, float& weight) {
  // With the emitter scene, the first emitter along the ray is its first hit
  // when nothing stands before it: a traversal of the emitters alone, then a
  // shadow ray (any hit) only where one was met, cost less than a closest hit
  // in the whole scene. Without emitters (a sky-lit scene) only the shadow
  // ray to the sky is left.
  const bool own = accel.emitter_scene();
  weight = 0.f;
  Hit hit;
  if (own) {
    if (accel.has_emitters()) ++count.rays;
    hit = accel.intersect_emitters(ray);
  } else {
    ++count.rays;
    hit = accel.intersect(ray);
    if (hit.valid() && !may_emit(scene, hit)) return Color(0);
  }
  if (hit.valid()) {
    SurfacePoint e = make_surface(scene, accel, ray, hit);
    Color le = e.emission();  // an emitter's back stops the ray too, and sends nothing
    if (is_black(le)) return Color(0);
    if (own) {
      Ray vis = ray;
      vis.tfar = std::max(ray.tnear, hit.t - 2.f * surface_epsilon(e.p));
      ++count.rays;
      if (accel.occluded(vis)) return Color(0);
    }
    weight = emitter_mis_weight(lights, from, e, hit.t, ray.d, pdf, sky_sampled);
    return le;
  }
  const Environment* env = lights.environment();
  if (!env || !sky_sampled) return Color(0);
  if (own) {
    ++count.rays;
    if (accel.occluded(ray)) return Color(0);
  }
  weight = environment_mis_weight(lights, from.ng, ray.d, pdf);
  return env->radiance(ray.d);
}

Color kept_hit_direct(const Scene& scene, const Accel& accel, const FrameLights& lights,
                      const SurfacePoint& sp, const V3f& wo, Sampler& sampler, RayCount& count,
                      V3f* emitter_point) {
  if (is_black(sp.ks))
    return direct_light(accel, lights, sp, sp.bsdf(), wo, sampler, count, false, emitter_point);
  *emitter_point = V3f(INFINITY);
  return direct_light_pair(scene, accel, lights, sp, sp.bsdf(), wo, sampler, count);
}

float emitter_pdf(const FrameLights& lights, const ShadingOrigin& from, const SurfacePoint& hit,
                  float t, const V3f& wi, bool with_env) {
  int e = lights.emitter_of(hit.instance, hit.prim);
  if (e < 0) return 0.f;
  const Emitter& em = lights.emitters()[size_t(e)];
  float cos_l = std::abs(wi.dot(em.n));
  if (cos_l <= 0.f || em.area <= 0.f) return 0.f;
  float pmf = lights.pmf(e, from.p, from.ng) * (1.f - lights.environment_fraction(with_env));
  if (!(pmf > 0.f)) return 0.f;
  float omega = spherical_solid_angle(lights, em, from.p);
  return omega > 0.f ? pmf / omega : pmf / em.area * t * t / cos_l;
}

}  // namespace trc
