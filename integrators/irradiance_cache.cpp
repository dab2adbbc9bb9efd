#include "integrators/irradiance_cache.h"

#include <atomic>
#include <chrono>

#include "cache/hemisphere.h"
#include "cache/hsh_projection.h"
#include "cache/interpolation.h"
#include "cache/radiance_interpolation.h"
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

void add_rc_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/rc/a", T::Number, 0.2,
           "radiance cache: accuracy a of radiance records (glossy lobes); the rc integrator also reads /ic/*",
           1e-6, 10});
  reg.add({"/rc/bands", T::Int, 4,
           "radiance cache: hemispherical-harmonics bands n (n^2 coefficients); lobes with exponent > 2 n^2 "
           "are traced",
           1, hsh::kMaxOrder});
}

IcParams ic_params(const Settings& s, bool radiance) {
  IcParams p;
  p.radiance = radiance;
  p.rc_a = float(s.get_number("/rc/a"));
  p.rc_order = s.get_int("/rc/bands");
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

uint64_t IrradianceCacheIntegrator::record_key(const FrameContext& ctx, size_t pixel) const {
  return hash_key(hash_key(hash_key(p_.path.seed ^ kRecordStream, uint64_t(ctx.frame)), 0), pixel);
}

uint64_t IrradianceCacheIntegrator::radiance_record_key(const FrameContext& ctx, size_t pixel) const {
  uint64_t frame_key = hash_key(hash_key(p_.path.seed ^ kRecordStream, uint64_t(ctx.frame)), 0);
  return hash_key(hash_key(frame_key, 0x676c6f737379ull), pixel);  // "glossy"
}

void IrradianceCacheIntegrator::gather(const FrameContext& ctx, const V3f& p, const V3f& n,
                                       const V3f& ng, uint64_t key, HemisphereSamples& out,
                                       uint64_t& rays, bool keep_hits) const {
  uint64_t shade_rays = 0;
  GatherShader shade = [&](const Ray& ray, const Hit& hit, size_t cell, Sampler& s) {
    // The hit is the path's first bounce; its emission belongs to the pixel's direct light.
    if (!keep_hits) {
      PathRadiance r = full_.radiance(ctx, ray, 1, 0.f, s, shade_rays, &hit);
      return GatherSample{r.reflected(), r.one_bounce};
    }
    // Kept for reprojection: the hit's direct light by the estimator (and
    // stream) that re-estimates it next frame, so unchanged light gives tau = 1.
    Sampler ls(hit_direct_key(key, cell));
    FirstHitLight fl;
    fl.sampler = &ls;
    PathRadiance r = full_.radiance(ctx, ray, 1, 0.f, s, shade_rays, &hit, &fl);
    return GatherSample{r.reflected(), r.one_bounce, r.first.p, fl.emitter_point};
  };
  GatherParams gp = p_.gather;
  gp.keep_hits = keep_hits;
  gather_hemisphere(*ctx.accel, p, n, ng, gp, key, shade, out, rays);
  rays += shade_rays;
}

RadianceRecord IrradianceCacheIntegrator::compute_radiance_record(const FrameContext& ctx,
                                                                 const V3f& p, const V3f& n,
                                                                 const V3f& ng, float footprint,
                                                                 uint64_t key, uint64_t& rays,
                                                                 HemisphereSamples* keep) const {
  HemisphereSamples hs;
  gather(ctx, p, n, ng, key, hs, rays, keep != nullptr);
  HshProjection proj = project_hsh(hs, p_.rc_order);
  HemisphereIntegral hi = integrate_hemisphere(hs);
  Frame frame(n);
  RadianceRecord r;
  r.p = p;
  r.n = n;
  r.t = frame.t;
  r.frame = ctx.frame;
  r.order = p_.rc_order;
  float R_min, R_max;
  screen_radius_limits(footprint, p_.rc_a, p_.min_radius_px, p_.max_radius_px, R_min, R_max);
  // Gradient limiting on the mean radiance (the first coefficient).
  V3f g0[3] = {frame.to_world(proj.grad[0]), frame.to_world(proj.grad[1]), frame.to_world(proj.grad[2])};
  RadiusResult rr = limit_radius(hi.harmonic_distance, proj.lambda[0], g0, R_min, R_max);
  r.R = rr.R;
  r.lambda = proj.lambda;
  r.grad.resize(proj.grad.size());
  for (size_t i = 0; i < proj.grad.size(); ++i) r.grad[i] = frame.to_world(proj.grad[i]) * rr.gradient_scale;
  if (keep) *keep = std::move(hs);
  return r;
}

const PhongHshTable* IrradianceCacheIntegrator::table(float exponent) const {
  for (const auto& [e, t] : tables_)
    if (e == exponent) return t.get();
  return nullptr;
}

void IrradianceCacheIntegrator::prepare_tables(const Scene& scene) {
  if (!p_.radiance) return;
  for (const Material& m : scene.materials) {
    if (!m.is_glossy() || m.exponent > max_cached_exponent(p_.rc_order) || table(m.exponent)) continue;
    tables_.emplace_back(m.exponent, std::make_unique<PhongHshTable>(m.exponent, p_.rc_order));
  }
}

IrradianceRecord IrradianceCacheIntegrator::compute_record(const FrameContext& ctx, const V3f& p,
                                                           const V3f& n, const V3f& ng,
                                                           float footprint, uint64_t key,
                                                           uint64_t& rays, HemisphereSamples* keep) const {
  HemisphereSamples hs;
  gather(ctx, p, n, ng, key, hs, rays, keep != nullptr);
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
  if (keep) *keep = std::move(hs);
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
      gb_.wo[i] = -r.d;
      gb_.material[i] = int(sp.material - ctx.scene->materials.data());
      gb_.glossy[i] = p_.radiance && sp.material->is_glossy() && table(sp.exponent) != nullptr;
    }
  });
}

void IrradianceCacheIntegrator::prepare_frame(const FrameContext& ctx) {
  prepare_tables(*ctx.scene);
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
  using P = Placement<RecordStore>;
  P::Make make = [&](size_t pixel, IrradianceRecord& out) {
    uint64_t local = 0;
    out = compute_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel], gb_.footprint[pixel],
                         record_key(ctx, pixel), local);
    rays += local;
    return true;
  };
  P::Coverage coverage = p_.splat ? splat_coverage<RecordStore>(ctx.camera, gb_, gb_.diffuse)
                                  : P::octree_coverage(gb_);
  placement_ = P::place(*store_, gb_, gb_.diffuse, make, coverage);
  record_seconds_ = since(t0);

  rstore_.reset();
  rplacement_ = PlacementStats();
  if (p_.radiance) {
    t0 = std::chrono::steady_clock::now();
    rstore_ = std::make_unique<RadianceStore>(bounds, p_.rc_a);
    using Q = Placement<RadianceStore>;
    Q::Make rmake = [&](size_t pixel, RadianceRecord& out) {
      uint64_t local = 0;
      out = compute_radiance_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel], gb_.footprint[pixel],
                                    radiance_record_key(ctx, pixel), local);
      rays += local;
      return true;
    };
    Q::Coverage rcov = p_.splat ? splat_coverage<RadianceStore>(ctx.camera, gb_, gb_.glossy)
                                : Q::octree_coverage(gb_);
    rplacement_ = Q::place(*rstore_, gb_, gb_.glossy, rmake, rcov);
    rrecord_seconds_ = since(t0);
  }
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
    auto contrib = [&](const IrradianceRecord& r, size_t i) { return extrapolate(r, gb_.p[i], gb_.n[i]); };
    std::vector<uint32_t> coverage;
    SplatResult s = splat(*store_, ctx.camera, gb_, gb_.diffuse, &contrib, &coverage);
    for (uint32_t id = 0; id < store_->id_bound(); ++id)
      if (store_->alive(id)) store_->at(id).coverage = coverage[id];
    E = std::move(s.value);
    strongest = std::move(s.strongest);
    weight = std::move(s.weight);
  } else {
    // Coverage (pixels each record reached), as the splat counts it.
    std::vector<std::atomic<uint32_t>> coverage(store_->id_bound());
    parallel_for(size_t(gb_.height), [&](size_t y) {
      std::vector<std::pair<uint32_t, float>> scratch;
      for (int x = 0; x < gb_.width; ++x) {
        size_t i = size_t(y) * size_t(gb_.width) + size_t(x);
        if (!gb_.diffuse[i]) continue;
        Interpolated in = interpolate(*store_, gb_.p[i], gb_.n[i], scratch);
        E[i] = in.value;
        strongest[i] = in.strongest;
        weight[i] = in.weight;
        for (const auto& [id, w] : scratch) ++coverage[id];
      }
    });
    for (uint32_t id = 0; id < store_->id_bound(); ++id)
      if (store_->alive(id)) store_->at(id).coverage = coverage[id];
  }
  // Cached glossy radiance per pixel (ks = 1), from radiance records.
  std::vector<Color> glossy_cached(p_.radiance ? gb_.size() : 0, Color(0));
  if (p_.radiance) {
    const int K = hsh::count(p_.rc_order);
    std::vector<float> F(gb_.size() * size_t(K), 0.f);  // BRDF coefficients of each pixel's view
    parallel_for(gb_.size(), [&](size_t i) {
      if (!gb_.glossy[i]) return;
      Frame f(gb_.n[i]);
      table(ctx.scene->materials[size_t(gb_.material[i])].exponent)->eval(f.to_local(gb_.wo[i]), &F[i * size_t(K)]);
    });
    auto contrib = [&](const RadianceRecord& r, size_t i) {
      return glossy_contribution(r, gb_.p[i], Frame(gb_.n[i]), &F[i * size_t(K)]);
    };
    std::vector<Color> value;
    if (p_.splat) {
      std::vector<uint32_t> coverage;
      SplatResult s = splat(*rstore_, ctx.camera, gb_, gb_.glossy, &contrib, &coverage);
      for (uint32_t id = 0; id < rstore_->id_bound(); ++id)
        if (rstore_->alive(id)) rstore_->at(id).coverage = coverage[id];
      value = std::move(s.value);
    } else {
      value.assign(gb_.size(), Color(0));
      std::vector<std::atomic<uint32_t>> coverage(rstore_->id_bound());  // as the splat counts it
      parallel_for(size_t(gb_.height), [&](size_t y) {
        std::vector<std::pair<uint32_t, float>> scratch;
        for (int x = 0; x < gb_.width; ++x) {
          size_t i = size_t(y) * size_t(gb_.width) + size_t(x);
          if (!gb_.glossy[i]) continue;
          value[i] = interpolate(*rstore_, gb_.p[i], gb_.n[i], [&](const RadianceRecord& r) { return contrib(r, i); },
                                 scratch).value;
          for (const auto& [id, w] : scratch) ++coverage[id];
        }
      });
      for (uint32_t id = 0; id < rstore_->id_bound(); ++id)
        if (rstore_->alive(id)) rstore_->at(id).coverage = coverage[id];
    }
    for (size_t i = 0; i < gb_.size(); ++i)
      glossy_cached[i] = Color(std::max(value[i].x, 0.f), std::max(value[i].y, 0.f), std::max(value[i].z, 0.f));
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
        bool cached = p_.radiance && gb_.glossy[pix];
        if (sp.material->is_glossy() && !is_black(sp.ks) && !cached) {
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
      if (p_.radiance && gb_.glossy[pix])  // the glossy lobe from radiance records, at the pixel centre
        diffuse_indirect += mul(ctx.scene->materials[size_t(gb_.material[pix])].ks, glossy_cached[pix]);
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
  strongest_ = strongest;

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
  if (p_.radiance) {
    stats.add("radiance_records_created", rplacement_.created);
    stats.add("radiance_records_alive", double(rstore_->size()));
    stats.add("radiance_record_bytes", double(rstore_->memory_bytes()));
    stats.add("radiance_record_seconds", rrecord_seconds_);
  }
  stats.add("record_bytes", double(store_->memory_bytes()));
  stats.add("gbuffer_seconds", gbuffer_seconds_);
  stats.add("record_seconds", record_seconds_);
  stats.add("gather_seconds", gather_seconds);
  stats.add("shade_seconds", shade_seconds);
}

}  // namespace trc
