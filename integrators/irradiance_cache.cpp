#include "integrators/irradiance_cache.h"

#include <atomic>
#include <chrono>

#include "cache/hemisphere.h"
#include "cache/interpolation.h"
#include "cache/radius.h"
#include "cache/splat.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/core/warp.h"

namespace trc {

void add_ic_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/ic/a", T::Number, 0.2, "irradiance cache: accuracy a; records are used where Ward's error < a",
           1e-6, 10});
  reg.add({"/ic/spp", T::Int, 4, "irradiance cache: direct-light samples per pixel", 1, 1 << 16});
  reg.add({"/ic/gather", T::String, "octree",
           "irradiance cache: how pixels gather records (same image either way)", -INFINITY, INFINITY,
           {"octree", "splat"}});
  reg.add({"/ic/hemisphere_m", T::Int, 64, "irradiance cache: hemisphere cells in elevation (M)", 2, 1024});
  reg.add({"/ic/hemisphere_n", T::Int, 64, "irradiance cache: hemisphere cells in azimuth (N)", 2, 1024});
  reg.add({"/ic/min_radius_px", T::Number, 1.5,
           "irradiance cache: smallest influence radius a R, in pixels (corners)", 1e-3, 1e4});
  reg.add({"/ic/max_radius_px", T::Number, 20,
           "irradiance cache: largest influence radius a R, in pixels (>= min_radius_px)", 1e-3, 1e4});
  reg.add({"/ic/packets", T::Bool, true,
           "irradiance cache: trace gather rays as 16-wide Embree packets"});
  reg.add({"/ic/debug_records", T::Bool, false,
           "irradiance cache: add a 'records' AOV (each pixel's strongest record, centres in white)"});
}

IcParams ic_params(const Settings& s) {
  IcParams p;
  p.a = float(s.get_number("/ic/a"));
  p.spp = s.get_int("/ic/spp");
  p.splat = s.get_string("/ic/gather") == "splat";
  p.gather.M = s.get_int("/ic/hemisphere_m");
  p.gather.N = s.get_int("/ic/hemisphere_n");
  p.gather.packets = s.get_bool("/ic/packets");
  p.min_radius_px = float(s.get_number("/ic/min_radius_px"));
  p.max_radius_px = float(s.get_number("/ic/max_radius_px"));
  if (p.min_radius_px > p.max_radius_px)
    throw InputError(s.file(), "/ic/min_radius_px",
                     "radius clamps inverted: min_radius_px " + std::to_string(p.min_radius_px) +
                         " > max_radius_px " + std::to_string(p.max_radius_px));
  p.debug_records = s.get_bool("/ic/debug_records");
  p.path = path_params(s);
  return p;
}

namespace {
PathParams direct_only(PathParams p) {
  p.max_bounces = 0;
  return p;
}
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
constexpr uint64_t kRecordStream = 0x7265636f7264ull;  // "record"
}  // namespace

IrradianceCacheIntegrator::IrradianceCacheIntegrator(const IcParams& p)
    : p_(p), full_(p.path), direct_(direct_only(p.path)) {}

void IrradianceCacheIntegrator::gather(const FrameContext& ctx, const V3f& p, const V3f& n,
                                       const V3f& ng, uint64_t key, HemisphereSamples& out,
                                       uint64_t& rays) const {
  uint64_t shade_rays = 0;
  GatherShader shade = [&](const Ray& ray, const Hit& hit, Sampler& s) {
    // The hit is the path's first bounce; its emission belongs to the pixel's direct light.
    return full_.radiance(ctx, ray, 1, 0.f, s, shade_rays, &hit).reflected();
  };
  gather_hemisphere(*ctx.accel, p, n, ng, p_.gather, key, shade, out, rays);
  rays += shade_rays;
}

IrradianceRecord IrradianceCacheIntegrator::compute_record(const FrameContext& ctx, const V3f& p,
                                                           const V3f& n, const V3f& ng,
                                                           float footprint, uint64_t key,
                                                           uint64_t& rays) const {
  HemisphereSamples hs;
  gather(ctx, p, n, ng, key, hs, rays);
  HemisphereIntegral hi = integrate_hemisphere(hs);
  Frame frame(n);
  IrradianceRecord r;
  r.p = p;
  r.n = n;
  r.E = hi.E;
  r.frame = ctx.frame;
  float R_min, R_max;
  screen_radius_limits(footprint, p_.a, p_.min_radius_px, p_.max_radius_px, R_min, R_max);
  RadiusResult rr = limit_radius(hi.harmonic_distance, hi.E, hi.grad_p, R_min, R_max);
  r.R = rr.R;
  for (int c = 0; c < 3; ++c) {
    r.grad_r[c] = frame.to_world(hi.grad_r[c]);
    r.grad_p[c] = frame.to_world(hi.grad_p[c]) * rr.gradient_scale;
  }
  return r;
}

void IrradianceCacheIntegrator::fill_gbuffer(const FrameContext& ctx) {
  gb_.resize(ctx.camera.width(), ctx.camera.height());
  parallel_for(size_t(gb_.height), [&](size_t y) {
    for (int x = 0; x < gb_.width; ++x) {
      size_t i = size_t(y) * size_t(gb_.width) + size_t(x);
      Ray r = ctx.camera.generate(float(x) + 0.5f, float(y) + 0.5f);
      Hit h = ctx.accel->intersect(r);
      if (!h.valid()) continue;
      SurfacePoint sp = make_surface(*ctx.scene, *ctx.accel, r, h);
      gb_.p[i] = sp.p;
      gb_.n[i] = sp.ns;
      gb_.ng[i] = sp.ng;
      gb_.footprint[i] = ctx.camera.pixel_footprint(h.t);
      gb_.kd[i] = sp.kd;
      gb_.diffuse[i] = !is_black(sp.kd);
    }
  });
}

void IrradianceCacheIntegrator::prepare_frame(const FrameContext& ctx) {
  auto t0 = std::chrono::steady_clock::now();
  fill_gbuffer(ctx);
  gbuffer_seconds_ = since(t0);
  // Per-frame mode: a new, empty cache over this frame's geometry.
  Imath::Box3f bounds;
  for (size_t i = 0; i < gb_.size(); ++i)
    if (gb_.diffuse[i]) bounds.extendBy(gb_.p[i]);
  store_ = std::make_unique<RecordStore>(bounds, p_.a);
  t0 = std::chrono::steady_clock::now();
  std::atomic<uint64_t> rays{0};
  uint64_t frame_key = hash_key(hash_key(p_.path.seed ^ kRecordStream, uint64_t(ctx.frame)), 0);
  using P = Placement<RecordStore>;
  P::Make make = [&](size_t pixel, IrradianceRecord& out) {
    uint64_t local = 0;
    out = compute_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel], gb_.footprint[pixel],
                         hash_key(frame_key, pixel), local);
    rays += local;
    return true;
  };
  P::Coverage coverage = P::octree_coverage(gb_);
  if (p_.splat)  // the paper's way: pixels the splat leaves at zero weight
    coverage = [&](const RecordStore& store, const std::vector<size_t>& pixels) {
      std::vector<float> w = splat_weights(store, ctx.camera, gb_);
      std::vector<char> out(pixels.size());
      for (size_t i = 0; i < pixels.size(); ++i) out[i] = w[pixels[i]] > 0.f;
      return out;
    };
  placement_ = P::place(*store_, gb_, gb_.diffuse, make, coverage);
  record_seconds_ = since(t0);
  record_rays_ = rays;
}

void IrradianceCacheIntegrator::render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                                             const ProgressFn& progress) {
  auto t0 = std::chrono::steady_clock::now();
  // Indirect irradiance per pixel, by the chosen gather.
  std::vector<Color> E(gb_.size(), Color(0));
  std::vector<uint32_t> strongest(gb_.size(), 0);
  std::vector<float> weight(gb_.size(), 0.f);
  if (p_.splat) {
    SplatResult s = splat_records(*store_, ctx.camera, gb_);
    E = std::move(s.E);
    strongest = std::move(s.strongest);
    weight = std::move(s.weight);
  } else {
    parallel_for(size_t(gb_.height), [&](size_t y) {
      std::vector<std::pair<uint32_t, float>> scratch;
      for (int x = 0; x < gb_.width; ++x) {
        size_t i = size_t(y) * size_t(gb_.width) + size_t(x);
        if (!gb_.diffuse[i]) continue;
        Interpolated in = interpolate(*store_, gb_.p[i], gb_.n[i], scratch);
        E[i] = in.E;
        strongest[i] = in.strongest;
        weight[i] = in.weight;
      }
    });
  }
  double gather_seconds = since(t0);

  // Direct light per sample, diffuse indirect from the cache, glossy indirect traced.
  t0 = std::chrono::steady_clock::now();
  std::atomic<uint64_t> rays{0}, dropped{0};
  std::atomic<size_t> rows{0};
  parallel_for(size_t(film.height), [&](size_t yy) {
    int y = int(yy);
    uint64_t local = 0, local_dropped = 0;
    for (int x = 0; x < film.width; ++x) {
      size_t pix = film.index(x, y);
      Color direct(0), glossy(0), albedo(0);
      V3f normal(0);
      float depth = 0;
      int kept = 0;
      for (int s = 0; s < p_.spp; ++s) {
        Sampler sampler(p_.path.seed, uint32_t(ctx.frame), pix, uint32_t(s));
        Ray cam = ctx.camera.generate(float(x) + sampler.next(), float(y) + sampler.next());
        PathRadiance r = direct_.radiance(ctx, cam, 0, 0.f, sampler, local);
        if (!r.hit.valid()) {
          ++kept;
          continue;
        }
        Color d = r.emitted + r.one_bounce, g(0);
        const SurfacePoint& sp = r.first;
        if (sp.material->is_glossy() && !is_black(sp.ks)) {
          // The glossy lobe's indirect light, by one lobe sample and path continuation.
          sampler.set_dimension(1000);
          V3f wo = -cam.d;
          Frame lobe(reflect(wo, sp.ns));
          V3f wi = lobe.to_world(warp::phong_lobe(sp.exponent, sampler.next(), sampler.next()));
          float cos_i = wi.dot(sp.ns);
          if (cos_i > 0.f && wi.dot(sp.ng) > 0.f) {
            PathRadiance c = full_.radiance(ctx, spawn_ray(sp.p, sp.ng, wi), 1, 0.f, sampler, local);
            g = mul(sp.ks, c.reflected()) * ((sp.exponent + 2.f) / (sp.exponent + 1.f) * cos_i);
          }
        }
        bool finite = std::isfinite(d.x + d.y + d.z + g.x + g.y + g.z);
        if (!finite) {
          ++local_dropped;
          continue;
        }
        direct += d;
        glossy += g;
        albedo += sp.kd + sp.ks;
        normal += sp.ns;
        depth += r.hit.t;
        ++kept;
      }
      float inv = kept ? 1.f / float(kept) : 0.f;
      // Irradiance is interpolated at the pixel centre, and reflected with its kd.
      Color diffuse_indirect = mul(gb_.kd[pix], E[pix]) * kInvPi;
      film.direct[pix] = direct * inv;
      film.indirect[pix] = diffuse_indirect + glossy * inv;
      film.beauty[pix] = film.direct[pix] + film.indirect[pix];
      film.albedo[pix] = albedo * inv;
      film.normal[pix] = normalize_or(normal, V3f(0));
      film.depth[pix] = depth * inv;
    }
    rays += local;
    dropped += local_dropped;
    progress(double(++rows) / double(film.height));
  });
  double shade_seconds = since(t0);

  if (p_.debug_records) {
    std::vector<Color> view(gb_.size(), Color(0));
    for (size_t i = 0; i < gb_.size(); ++i) {
      if (weight[i] <= 0) continue;
      uint64_t h = mix64(strongest[i] + 1);
      view[i] = Color(0.2f + 0.6f * float(h & 255) / 255.f, 0.2f + 0.6f * float((h >> 8) & 255) / 255.f,
                      0.2f + 0.6f * float((h >> 16) & 255) / 255.f);
    }
    for (uint32_t id = 0; id < store_->id_bound(); ++id) {
      if (!store_->alive(id)) continue;
      float x, y;
      if (!ctx.camera.project((*store_)[id].p, x, y)) continue;
      int px = int(x), py = int(y);
      if (px >= 0 && py >= 0 && px < gb_.width && py < gb_.height)
        view[size_t(py) * size_t(gb_.width) + size_t(px)] = Color(1);
    }
    film.extra.emplace_back("records", std::move(view));
  }

  stats.rays += rays + record_rays_;
  stats.dropped_samples += dropped;
  stats.add("records_created", placement_.created);
  stats.add("records_discarded", placement_.discarded);
  stats.add("records_alive", double(store_->size()));
  stats.add("holes", placement_.holes);
  stats.add("record_rays", double(record_rays_));
  stats.add("record_bytes", double(store_->memory_bytes()));
  stats.add("gbuffer_seconds", gbuffer_seconds_);
  stats.add("record_seconds", record_seconds_);
  stats.add("gather_seconds", gather_seconds);
  stats.add("shade_seconds", shade_seconds);
}

}  // namespace trc
