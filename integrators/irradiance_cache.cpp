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
#include "renderer/render/direct.h"

namespace trc {

void add_ic_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/ic/a", T::Number, 0.2,
           "irradiance cache: accuracy a; records are used where Ward's error < a", 1e-6, 10});
  reg.add({"/ic/gather",
           T::String,
           "octree",
           "irradiance cache: how pixels gather records: octree or splat (the CPU's, the same "
           "bits either way), or gpu (the splat in OpenGL 4.5 through EGL: the same image within "
           "float rounding; fails where no EGL context can be made, see `trc info`)",
           -INFINITY,
           INFINITY,
           {"octree", "splat", "gpu"}});
  reg.add(
      {"/ic/light_samples", T::Int, 1,
       "cache integrators: direct-light samples at each camera sample's hit (its indirect light is "
       "interpolated once); all of a pixel's light samples form one stratified set; a scene "
       "of punctual lights alone takes one (each sample takes every punctual light whole)",
       1, 1024});
  reg.add({"/ic/adaptive_threshold", T::Number, 0.03,
           "cache integrators: a pixel whose noise (standard error of its samples' mean luminance "
           "over the square root of that mean) exceeds this is shaded again with /spp (noise / "
           "threshold)^2 samples, at least 2 and at most /ic/adaptive_factor times /spp (a visible "
           "lamp's edge, a hard shadow's, a glossy highlight); 0 turns it off",
           0, 1e6});
  reg.add({"/ic/adaptive_factor", T::Int, 32,
           "cache integrators: the most times /spp samples a noisy pixel takes (1 = no adaptive "
           "sampling)",
           1, 256});
  reg.add({"/ic/hemisphere_m", T::Int, 64, "irradiance cache: hemisphere cells in elevation (M)", 2,
           1024});
  reg.add({"/ic/hemisphere_n", T::Int, 64, "irradiance cache: hemisphere cells in azimuth (N)", 2,
           1024});
  reg.add({"/ic/min_radius_px", T::Number, 1.5,
           "irradiance cache: smallest influence radius a R, in pixels (corners)", 1e-3, 1e4});
  reg.add({"/ic/max_radius_px", T::Number, 20,
           "irradiance cache: largest influence radius a R, in pixels (>= min_radius_px)", 1e-3,
           1e4});
  reg.add({"/ic/packets", T::Bool, true,
           "cache integrators: trace gather rays and each pixel's camera rays as 16-wide Embree "
           "packets"});
  reg.add({"/ic/further_bounces",
           T::String,
           "path",
           "cache integrators: the light a record's gather hit reflects beyond its direct light: "
           "path (one path traced on from each hit, unbiased) or cache (a secondary irradiance "
           "cache at the hits, /ic/secondary_*; its interpolation bias is bounded by "
           "/ic/secondary_a); the hit's direct light is explicit either way",
           -INFINITY,
           INFINITY,
           {"path", "cache"}});
  reg.add({"/ic/lobe_further",
           T::String,
           "records",
           "cache integrators: a traced glossy lobe sample's hit (a camera sample's, where no "
           "radiance record serves the lobe): the light it reflects beyond its direct light, "
           "from the irradiance records (records: where one covers a diffuse hit, with Ward's "
           "bias within /ic/a, else as path) or by one path traced on (path: unbiased, the "
           "path tracer's transport)",
           -INFINITY,
           INFINITY,
           {"records", "path"}});
  reg.add({"/ic/secondary_a", T::Number, 0.4,
           "secondary cache: accuracy a of its records (Ward's weight, as /ic/a)", 1e-6, 10});
  reg.add({"/ic/secondary_cells", T::Int, 16,
           "secondary cache: hemisphere cells per side (M = N) of its records' gathers", 2, 256});
  reg.add({"/ic/secondary_min_radius", T::Number, 0.02,
           "secondary cache: smallest reach a R of a record, as a fraction of the scene's "
           "bounding diagonal (corners)",
           1e-6, 1});
  reg.add({"/ic/secondary_max_radius", T::Number, 0.25,
           "secondary cache: largest reach a R of a record, as a fraction of the scene's "
           "bounding diagonal (>= secondary_min_radius)",
           1e-6, 10});
  reg.add(
      {"/ic/debug_records", T::Bool, false,
       "irradiance cache: add a 'records' AOV (each pixel's strongest record, centres in white)"});
}

void add_rc_settings(SettingsRegistry& reg) {
  using T = SettingType;
  reg.add({"/rc/a", T::Number, 0.2,
           "radiance cache: accuracy a of radiance records (glossy lobes); the rc integrator also "
           "reads /ic/*",
           1e-6, 10});
  reg.add({"/rc/bands", T::Int, 4,
           "radiance cache: hemispherical-harmonics bands n (n^2 coefficients); lobes with "
           "exponent > 2 n^2 "
           "are traced",
           1, hsh::kMaxOrder});
}

IcParams ic_params(const Settings& s, bool radiance) {
  IcParams p;
  p.radiance = radiance;
  p.rc_a = float(s.get_number("/rc/a"));
  p.rc_order = s.get_int("/rc/bands");
  p.a = float(s.get_number("/ic/a"));
  p.splat = s.get_string("/ic/gather") == "splat";
  p.gpu = s.get_string("/ic/gather") == "gpu";
  p.light_samples = s.get_int("/ic/light_samples");
  p.adaptive_threshold = float(s.get_number("/ic/adaptive_threshold"));
  p.adaptive_factor = s.get_int("/ic/adaptive_factor");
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
  p.secondary.on = s.get_string("/ic/further_bounces") == "cache";
  p.lobe_records = s.get_string("/ic/lobe_further") == "records";
  p.secondary.a = float(s.get_number("/ic/secondary_a"));
  p.secondary.M = p.secondary.N = s.get_int("/ic/secondary_cells");
  p.secondary.min_radius = float(s.get_number("/ic/secondary_min_radius"));
  p.secondary.max_radius = float(s.get_number("/ic/secondary_max_radius"));
  if (p.secondary.min_radius > p.secondary.max_radius)
    throw InputError(s.file(), "/ic/secondary_min_radius",
                     "radius clamps inverted: secondary_min_radius " +
                         std::to_string(p.secondary.min_radius) + " > secondary_max_radius " +
                         std::to_string(p.secondary.max_radius));
  p.path = path_params(s);
  return p;
}

namespace {
// A pixel's direct light: emitters and punctual lights, not the sky, whose
// light at the pixel's hit the records carry (their escaped rays see it).
PathParams direct_only(PathParams p) {
  p.max_bounces = 0;
  p.environment_at_first_hit = false;
  return p;
}
double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
constexpr uint64_t kRecordStream = 0x7265636f7264ull;  // "record"
// A record at (p, n) from its gathered hemisphere: gradients to world space,
// the radius limited by them and clamped to [R_min, R_max].
IrradianceRecord irradiance_record(const HemisphereIntegral& hi, const V3f& p, const V3f& n,
                                   int frame, float R_min, float R_max) {
  Frame f(n);
  IrradianceRecord r;
  r.p = p;
  r.n = n;
  r.E = hi.E;
  r.frame = frame;
  RadiusResult rr = limit_radius(hi.harmonic_distance, hi.E, hi.grad_p, R_min, R_max);
  r.R = rr.R;
  for (int c = 0; c < 3; ++c) {
    r.grad_r[c] = f.to_world(hi.grad_r[c]);
    r.grad_p[c] = f.to_world(hi.grad_p[c]) * rr.gradient_scale;
  }
  return r;
}
}  // namespace

IrradianceCacheIntegrator::IrradianceCacheIntegrator(const IcParams& p)
    : p_(p), full_(p.path), direct_(direct_only(p.path)) {
  if (!p_.gpu) return;
  try {
    gpu_ = std::make_unique<GlSplat>();
  } catch (const std::exception& e) {
    throw RenderError(std::string("/ic/gather = \"gpu\": ") + e.what());
  }
}

uint64_t IrradianceCacheIntegrator::key_frame(const FrameContext& ctx) const {
  return p_.path.same_samples_every_frame ? 0 : uint64_t(ctx.frame);
}

uint64_t IrradianceCacheIntegrator::record_key(const FrameContext& ctx, size_t pixel) const {
  return hash_key(hash_key(hash_key(p_.path.seed ^ kRecordStream, key_frame(ctx)), 0), pixel);
}

uint64_t IrradianceCacheIntegrator::radiance_record_key(const FrameContext& ctx,
                                                        size_t pixel) const {
  uint64_t frame_key = hash_key(hash_key(p_.path.seed ^ kRecordStream, key_frame(ctx)), 0);
  return hash_key(hash_key(frame_key, 0x676c6f737379ull), pixel);  // "glossy"
}

GatherSample IrradianceCacheIntegrator::path_gather_sample(const FrameContext& ctx, const Ray& ray,
                                                           const Hit& hit, int bounce, uint64_t key,
                                                           size_t cell, bool kept, Sampler& s,
                                                           uint64_t& rays) const {
  if (!kept) {
    PathRadiance r = full_.radiance(ctx, ray, bounce, 0.f, s, rays, &hit);
    return GatherSample{r.reflected(), r.one_bounce};
  }
  // Kept for reprojection: the hit's direct light by the estimator (and
  // stream) that re-estimates it next frame, so unchanged light gives tau = 1.
  Sampler ls(hit_direct_key(key, cell));
  FirstHitLight fl;
  fl.sampler = &ls;
  PathRadiance r = full_.radiance(ctx, ray, bounce, 0.f, s, rays, &hit, &fl);
  return GatherSample{r.reflected(), r.one_bounce, r.first.p, fl.emitter_point};
}

Imath::Box3f IrradianceCacheIntegrator::scene_bounds(const FrameContext& ctx) {
  V3f lo, hi;
  ctx.accel->bounds(lo, hi);
  return Imath::Box3f(lo, hi);
}

void IrradianceCacheIntegrator::reset_secondary(const FrameContext& ctx, bool keep_hits) {
  if (!p_.secondary.on) return;
  secondary_.reset(scene_bounds(ctx), p_.secondary, keep_hits);
}

void IrradianceCacheIntegrator::in_batches(size_t n, const std::function<void(size_t)>& f) {
  constexpr size_t kBatch = 32;  // placement's batch, and its ramp (cache/placement.h)
  size_t width = p_.secondary.on ? 1 : kBatch;
  for (size_t start = 0; start < n; start += width, width = std::min(kBatch, 2 * width)) {
    size_t count = std::min(width, n - start);
    parallel_for(count, [&](size_t i) { f(start + i); });
    secondary_.commit();
  }
}

Color IrradianceCacheIntegrator::further_bounces(const FrameContext& ctx, const SurfacePoint& sp,
                                                 const V3f& wo, SecondaryCache::View& view,
                                                 size_t cell, Sampler& s, uint64_t& rays) const {
  // The gather hit is scattering event 1; light reflected there more than
  // once needs event 2 to reflect direct light.
  if (p_.path.max_bounces < 2) return Color(0);
  Color out(0);
  if (!is_black(sp.kd)) {
    SecondaryCache::Make make = [&](const V3f& p, const V3f& n, const V3f& ng, uint64_t key,
                                    uint64_t& made_rays, HemisphereSamples* keep) {
      return secondary_record(ctx, p, n, ng, key, made_rays, keep);
    };
    Color E =
        secondary_.irradiance(view, sp.p, sp.ns, sp.ng, sp.instance, ctx.frame, cell, make, rays);
    out += mul(sp.kd, E) * kInvPi;
  }
  if (!is_black(sp.ks)) {
    // The glossy lobe's further light by one path from a sample of that lobe
    // alone (the diffuse lobe's is the cache's). Its emission at the next hit
    // is the hit's direct light, already taken in full.
    s.set_dimension(bounce_dimension(1) + 4);  // event 1's direction pair
    float u1 = s.next(), u2 = s.next();
    V3f mirror = reflect(wo, sp.ns);
    V3f wi = Frame(mirror).to_world(warp::phong_lobe(sp.exponent, u1, u2));
    float ci = wi.dot(sp.ns), ca = wi.dot(mirror);
    if (ci > 0.f && ca > 0.f && wi.dot(sp.ng) > 0.f) {
      // f cos / pdf of the normalized Phong lobe: ks (e + 2) / (e + 1) cos.
      Color weight = sp.ks * ((sp.exponent + 2.f) / (sp.exponent + 1.f) * ci);
      PathRadiance r = full_.radiance(ctx, spawn_ray(sp.p, sp.ng, wi), 2, 0.f, s, rays);
      out += mul(weight, r.reflected());
    }
  }
  return out;
}

IrradianceRecord IrradianceCacheIntegrator::secondary_record(const FrameContext& ctx, const V3f& p,
                                                             const V3f& n, const V3f& ng,
                                                             uint64_t key, uint64_t& rays,
                                                             HemisphereSamples* keep) const {
  if (keep)
    hit_budget_.reserve(uint64_t(p_.secondary.M) * uint64_t(p_.secondary.N) * kKeptCellBytes,
                        ctx.frame);
  uint64_t shade_rays = 0;
  // Its hits are scattering event 2: their emission and the sky seen from the
  // record are event 1's direct light, which that hit took explicitly. Kept
  // hits take their direct light as a primary record's do (the estimator and
  // stream of the re-estimate), so unchanged light gives the same E.
  GatherShader shade = [&](const Ray& ray, const Hit& hit, size_t cell, Sampler& s) {
    return path_gather_sample(ctx, ray, hit, 2, key, cell, keep != nullptr, s, shade_rays);
  };
  GatherParams gp;
  gp.M = p_.secondary.M;
  gp.N = p_.secondary.N;
  gp.packets = p_.gather.packets;
  gp.keep_hits = keep != nullptr;
  HemisphereSamples hs;
  gather_hemisphere(*ctx.accel, p, n, ng, gp, key, shade, hs, rays);
  rays += shade_rays;
  if (hs.dropped) dropped_cells_ += hs.dropped;
  IrradianceRecord r = irradiance_record(integrate_hemisphere(hs), p, n, ctx.frame,
                                         secondary_.min_radius(), secondary_.max_radius());
  if (keep) *keep = std::move(hs);
  return r;
}

void IrradianceCacheIntegrator::gather(const FrameContext& ctx, const V3f& p, const V3f& n,
                                       const V3f& ng, uint64_t key, HemisphereSamples& out,
                                       uint64_t& rays, bool keep_hits,
                                       const CellReuse* reuse) const {
  uint64_t shade_rays = 0;
  GatherShader shade;
  SecondaryCache::View view;
  if (p_.secondary.on) {
    view = secondary_.view(key);
    // Direct light by the kept hits' estimator and stream (the re-estimate's),
    // further bounces from the secondary cache.
    shade = [&](const Ray& ray, const Hit& hit, size_t cell, Sampler& s) {
      SurfacePoint sp = make_surface(*ctx.scene, *ctx.accel, ray, hit);
      GatherSample g;
      g.x = sp.p;
      g.emitter_point = V3f(NAN);
      if (p_.path.max_bounces < 1) return g;
      Sampler ls(hit_direct_key(key, cell));
      RayCount count;
      V3f wo = -ray.d;
      g.direct =
          kept_hit_direct(*ctx.scene, *ctx.accel, ctx.lights, sp, wo, ls, count, &g.emitter_point);
      shade_rays += count.rays;
      g.L = g.direct + further_bounces(ctx, sp, wo, view, cell, s, shade_rays);
      return g;
    };
  } else {
    // The hit is the path's first bounce; its emission belongs to the pixel's direct light.
    shade = [&](const Ray& ray, const Hit& hit, size_t cell, Sampler& s) {
      return path_gather_sample(ctx, ray, hit, 1, key, cell, keep_hits, s, shade_rays);
    };
  }
  GatherParams gp = p_.gather;
  gp.keep_hits = keep_hits;
  gp.environment = ctx.lights.environment();
  if (reuse && keep_hits && !p_.secondary.on)  // (a secondary record's light is no path)
    gp.reuse = *reuse;
  gather_hemisphere(*ctx.accel, gather_origin(p, ng, ctx.camera.position()), n, ng, gp, key, shade,
                    out, rays);
  rays += shade_rays;
  if (out.dropped) dropped_cells_ += out.dropped;
  if (p_.secondary.on) secondary_.submit(std::move(view));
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
  V3f g0[3] = {frame.to_world(proj.grad[0]), frame.to_world(proj.grad[1]),
               frame.to_world(proj.grad[2])};
  RadiusResult rr = limit_radius(hi.harmonic_distance, proj.lambda[0], g0, R_min, R_max);
  r.R = rr.R;
  r.lambda = proj.lambda;
  r.grad.resize(proj.grad.size());
  for (size_t i = 0; i < proj.grad.size(); ++i)
    r.grad[i] = frame.to_world(proj.grad[i]) * rr.gradient_scale;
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
    if (!m.is_glossy() || m.exponent > max_cached_exponent(p_.rc_order) || table(m.exponent))
      continue;
    tables_.emplace_back(m.exponent, std::make_unique<PhongHshTable>(m.exponent, p_.rc_order));
  }
}

IrradianceRecord IrradianceCacheIntegrator::compute_record(const FrameContext& ctx, const V3f& p,
                                                           const V3f& n, const V3f& ng,
                                                           float footprint, uint64_t key,
                                                           uint64_t& rays, HemisphereSamples* keep,
                                                           const CellReuse* reuse) const {
  HemisphereSamples hs;
  gather(ctx, p, n, ng, key, hs, rays, keep != nullptr, keep ? reuse : nullptr);
  float R_min, R_max;
  screen_radius_limits(footprint, p_.a, p_.min_radius_px, p_.max_radius_px, R_min, R_max);
  IrradianceRecord r = irradiance_record(integrate_hemisphere(hs), p, n, ctx.frame, R_min, R_max);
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
      gb_.instance[i] = h.instance;
      gb_.glossy[i] = p_.radiance && sp.glossy() && table(sp.exponent) != nullptr;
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
  reset_secondary(ctx);
  P::BatchDone merge = [&] { secondary_.commit(); };
  placement_ = P::place(*store_, gb_, gb_.diffuse, make, coverage_fn<RecordStore>(ctx, gb_.diffuse),
                        {}, merge, true, 32, 32, p_.secondary.on);
  record_seconds_ = since(t0);

  rstore_.reset();
  rplacement_ = PlacementStats();
  if (p_.radiance) {
    t0 = std::chrono::steady_clock::now();
    rstore_ = std::make_unique<RadianceStore>(bounds, p_.rc_a);
    using Q = Placement<RadianceStore>;
    Q::Make rmake = [&](size_t pixel, RadianceRecord& out) {
      uint64_t local = 0;
      out = compute_radiance_record(ctx, gb_.p[pixel], gb_.n[pixel], gb_.ng[pixel],
                                    gb_.footprint[pixel], radiance_record_key(ctx, pixel), local);
      rays += local;
      return true;
    };
    rplacement_ =
        Q::place(*rstore_, gb_, gb_.glossy, rmake, coverage_fn<RadianceStore>(ctx, gb_.glossy), {},
                 merge, true, 32, 32, p_.secondary.on);
    rrecord_seconds_ = since(t0);
  }
  record_rays_ = rays;
}

}  // namespace trc
