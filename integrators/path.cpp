#include "integrators/path.h"

#include <atomic>
#include <cmath>

#include "renderer/core/parallel.h"
#include "renderer/core/warp.h"
#include "renderer/render/direct.h"
#include "renderer/render/surface.h"

namespace trc {

void add_path_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/path/max_bounces", T::Int, 4,
           "path tracer: indirect bounces (0 = direct light only); caches use the same count", 0,
           1024});
  reg.add({"/path/rr_start", T::Int, 3,
           "path tracer: bounces before Russian roulette may end a path", 0, 1024});
  reg.add({"/path/packets", T::Bool, true,
           "path tracer: trace each pixel's camera rays as 16-wide Embree packets (the same hits "
           "as one ray at a time, except between coincident surfaces)"});
}

PathParams path_params(const Settings& s) {
  PathParams p;
  p.spp = s.get_int("/spp");
  p.max_bounces = s.get_int("/path/max_bounces");
  p.rr_start = s.get_int("/path/rr_start");
  p.packets = s.get_bool("/path/packets");
  p.seed = uint64_t(s.get_int("/seed"));
  p.same_samples_every_frame = s.get_bool("/sampler/same_every_frame");
  p.sampler = s.get_string("/sampler/kind") == "random" ? SamplerKind::Random : SamplerKind::Sobol;
  return p;
}

namespace {
constexpr int kTile = 16;
bool finite(const Color& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}
}  // namespace

PathRadiance PathIntegrator::radiance(const FrameContext& ctx, const Ray& first_ray,
                                      int first_bounce, float prev_pdf, Sampler& sampler,
                                      uint64_t& rays, const Hit* first_hit,
                                      FirstHitLight* first_light,
                                      const SurfacePoint* first_surface) const {
  PathRadiance out;
  RayCount count;
  Ray ray = first_ray;
  Color beta(1);
  ShadingOrigin prev{ray.o, V3f(0, 0, 1)};  // where the ray was sampled (with prev_pdf > 0)
  // Whether the direct light at scattering event b sampled the environment.
  auto env_sampled_at = [&](int b) { return p_.environment_at_first_hit || b != first_bounce; };
  for (int bounce = first_bounce;; ++bounce) {
    Hit hit;
    if (bounce == first_bounce && first_hit) {
      hit = *first_hit;  // already traced by the caller (a packet)
    } else {
      hit = ctx.accel->intersect(ray);
      ++count.rays;
    }
    bool light_sampled_all = first_light && bounce == first_bounce + 1;  // see FirstHitLight
    Color& sink = bounce == first_bounce       ? out.emitted
                  : bounce == first_bounce + 1 ? out.one_bounce
                                               : out.multi;
    if (!hit.valid()) {  // escaped: the environment's light, if any
      const Environment* env = ctx.lights.environment();
      if (!env) break;
      if (bounce == 0) {
        if (env->visible()) sink += mul(beta, env->radiance(ray.d));
      } else if (bounce > first_bounce && !light_sampled_all && env_sampled_at(bounce - 1)) {
        float w =
            prev_pdf > 0.f ? environment_mis_weight(ctx.lights, prev.ng, ray.d, prev_pdf) : 1.f;
        sink += mul(beta, env->radiance(ray.d)) * w;
      }
      break;
    }
    SurfacePoint sp = bounce == first_bounce && first_hit && first_surface
                          ? *first_surface
                          : make_surface(*ctx.scene, *ctx.accel, ray, hit);
    if (bounce == first_bounce) {
      out.hit = hit;
      out.first = sp;
    }
    Color le = sp.emission();
    if (!is_black(le) && !light_sampled_all) {
      float w = 1.f;
      if (prev_pdf > 0.f)  // found by BSDF sampling: the other half of direct_light()'s MIS
        w = emitter_mis_weight(ctx.lights, prev, sp, hit.t, ray.d, prev_pdf,
                               bounce > first_bounce ? env_sampled_at(bounce - 1) : true);
      sink += mul(beta, le) * w;
    }
    // A first hit past the last event (a glossy lobe's at /path/max_bounces
    // 0) only gathers emission; later hits never get here (emission_along).
    if (bounce >= p_.max_bounces + 1) break;
    sampler.set_dimension(bounce_dimension(bounce));
    V3f wo = -ray.d;
    Bsdf bsdf = sp.bsdf();
    Color ld = first_light && bounce == first_bounce
                   ? kept_hit_direct(*ctx.scene, *ctx.accel, ctx.lights, sp, wo,
                                     *first_light->sampler, count, &first_light->emitter_point)
                   : direct_light(*ctx.accel, ctx.lights, sp, bsdf, wo, sampler, count, true,
                                  nullptr, env_sampled_at(bounce));
    (bounce == first_bounce ? out.one_bounce : out.multi) += mul(beta, ld);
    // Kept hits took all their direct light above (FirstHitLight): at the
    // last event a BSDF ray has nothing left to find.
    if (first_light && bounce == first_bounce && bounce >= p_.max_bounces) break;
    // Pairs: (lobe, roulette), then the direction's two values.
    float u0 = sampler.next(), u_rr = sampler.next();
    float u1 = sampler.next(), u2 = sampler.next();
    BsdfSample bs = bsdf.sample(wo, u0, u1, u2);
    if (bs.pdf <= 0.f || is_black(bs.f)) break;
    if (bs.wi.dot(sp.ng) <= 0.f) break;  // below the true surface
    beta = mul(beta, bs.f) * (std::abs(bs.wi.dot(sp.ns)) / bs.pdf);
    if (bounce + 1 >= p_.rr_start) {
      float q = std::min(1.f, max_component(beta));
      if (u_rr >= q) break;
      beta /= q;
    }
    if (bounce >= p_.max_bounces) {
      // The next hit only gathers emission (or the environment where this
      // light sampled it): with neither in the scene the ray finds nothing.
      const Environment* env = ctx.lights.environment();
      const bool sky = env && env_sampled_at(bounce);
      if (ctx.lights.emitters().empty() && !sky) break;
      Color& next = bounce == first_bounce ? out.one_bounce : out.multi;
      float w = 0.f;
      Color le = emission_along(*ctx.scene, *ctx.accel, ctx.lights, spawn_ray(sp.p, sp.ng, bs.wi),
                                {sp.p, sp.ng}, bs.pdf, sky, count, w);
      if (!is_black(le)) next += mul(beta, le) * w;
      break;
    }
    ray = spawn_ray(sp.p, sp.ng, bs.wi);
    prev_pdf = bs.pdf;
    prev = {sp.p, sp.ng};
  }
  rays += count.rays;
  return out;
}

void CameraPacket::trace(const FrameContext& ctx, const PathParams& p, size_t pixel, int x, int y,
                         int first, int n, int per_sample, int skip, bool packets) {
  for (int k = 0; k < n; ++k) {
    sampler[k] = camera_sampler(p, ctx.frame, pixel, first + k, per_sample, skip);
    float jx = sampler[k].next(), jy = sampler[k].next();
    ray[k] = ctx.camera.generate(float(x) + jx, float(y) + jy);
  }
  if (packets) {
    ctx.accel->intersect16(ray, n, hit);
  } else {
    for (int k = 0; k < n; ++k) hit[k] = ctx.accel->intersect(ray[k]);
  }
}

PathSample PathIntegrator::trace(const FrameContext& ctx, const Ray& camera_ray, Sampler& sampler,
                                 uint64_t& rays, const Hit* first_hit) const {
  PathRadiance r = radiance(ctx, camera_ray, 0, 0.f, sampler, rays, first_hit);
  PathSample out;
  out.direct = r.emitted;  // the visible environment where the camera ray escapes
  if (!r.hit.valid()) return out;
  out.direct = r.emitted + r.one_bounce;
  out.indirect = r.multi;
  out.albedo = r.first.kd + r.first.ks;
  out.normal = r.first.ns;
  out.depth = r.hit.t * camera_ray.d.length();
  return out;
}

void PathIntegrator::render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                                  const ProgressFn& progress) {
  int tx = (film.width + kTile - 1) / kTile, ty = (film.height + kTile - 1) / kTile;
  size_t tiles = size_t(tx) * size_t(ty);
  std::atomic<uint64_t> rays{0}, dropped{0};
  std::atomic<size_t> done{0};
  parallel_for(tiles, [&](size_t tile) {
    int x0 = int(tile % size_t(tx)) * kTile, y0 = int(tile / size_t(tx)) * kTile;
    uint64_t local_rays = 0, local_dropped = 0;
    CameraPacket packet;
    for (int y = y0; y < std::min(y0 + kTile, film.height); ++y)
      for (int x = x0; x < std::min(x0 + kTile, film.width); ++x) {
        size_t pix = film.index(x, y);
        Color d(0), ind(0), alb(0);
        V3f nrm(0);
        float depth = 0;
        int kept = 0;
        for (int start = 0; start < p_.spp; start += CameraPacket::kSize) {
          const int m = std::min(CameraPacket::kSize, p_.spp - start);
          packet.trace(ctx, p_, pix, x, y, start, m, 1, 0, p_.packets);
          local_rays += uint64_t(m);
          for (int k = 0; k < m; ++k) {
            PathSample ps =
                trace(ctx, packet.ray[k], packet.sampler[k], local_rays, &packet.hit[k]);
            if (!finite(ps.direct) || !finite(ps.indirect)) {
              ++local_dropped;  // never let one NaN sample poison a pixel; counted, reported
              continue;
            }
            d += ps.direct;
            ind += ps.indirect;
            alb += ps.albedo;
            nrm += ps.normal;
            depth += ps.depth;
            ++kept;
          }
        }
        float inv = kept ? 1.f / float(kept) : 0.f;
        film.direct[pix] = d * inv;
        film.indirect[pix] = ind * inv;
        film.beauty[pix] = (d + ind) * inv;
        film.albedo[pix] = alb * inv;
        film.normal[pix] = normalize_or(nrm, V3f(0));
        film.depth[pix] = depth * inv;
      }
    rays += local_rays;
    dropped += local_dropped;
    progress(double(++done) / double(tiles));
  });
  stats.rays += rays;
  stats.dropped_samples += dropped;
}

}  // namespace trc
