// The pixels of a cache integrator (ic, rc, trc): every camera sample is
// shaded at its own primary hit. Its direct light is traced there; its
// diffuse indirect light is the irradiance interpolated at that sample's point
// and normal, reflected with that sample's kd (texture included); a glossy
// lobe takes its radiance records' value for that sample's view, times its ks,
// or is traced where no record kind serves it. Records are placed from the
// pixel-centre G-buffer (prepare_frame); only shading runs per sample, so a
// silhouette or a seam is antialiased as the path tracer's is.
//
// Samples are shaded strip by strip (kStripRows screen rows), so the sample
// G-buffer stays a few MB at any resolution. Both gathers (octree, splat) run
// on the same sample G-buffer and sum records in ascending id: same bits.
#include <atomic>
#include <chrono>
#include <thread>

#include "cache/hsh.h"
#include "cache/interpolation.h"
#include "cache/radiance_interpolation.h"
#include "cache/splat.h"
#include "integrators/adaptive_sampling.h"
#include "integrators/irradiance_cache.h"
#include "renderer/core/parallel.h"
#include "renderer/core/warp.h"
#include "renderer/render/direct.h"

namespace trc {

namespace {

constexpr int kStripRows = 32;  // a multiple of the splat's 16-pixel tiles

// How far past a a sample that no record reaches looks (resolve()): twice a
// closed every such hole on cube_in_a_box's ceiling edge at /ic/a 0.1. Only
// records whose spheres pass within kWidenReachPx pixels count: on spheres,
// where 11 % of the samples take this look-up, a reach of the largest a R
// (20 pixels) cost 7 % more time for the same error.
constexpr float kWiden = 2.f;
constexpr float kWidenReachPx = 2.f;

// A G-buffer entry (point, normals, footprint, kd, flags, view, material) with
// its splat sums and per-pixel tables, rounded up.
constexpr uint64_t kGbufferEntryBytes = 160;

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

// One worker's counters and scratch while it traces camera samples.
struct SampleWork {
  uint64_t rays = 0, dropped = 0;
  uint64_t lobe_records = 0;  // glossy lobe samples whose hit took its further light from records
  std::vector<std::pair<uint32_t, float>> scratch;
  CameraPacket packet;
};

// What a camera sample carries besides its G-buffer point.
struct SampleShade {
  enum State : uint8_t { Background, Hit, Dropped };
  Color direct{0}, traced{0};  // direct light; a glossy lobe's indirect light where it is traced
  Color ks{0}, albedo{0};
  V3f normal{0, 0, 0};
  float depth = 0;
  State state = Background;
};

bool finite(const Color& c) {
  return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
}

}  // namespace

uint64_t IrradianceCacheIntegrator::working_bytes(const Job& job) const {
  // The pixel-centre G-buffer, one strip of samples, and per worker row one
  // adaptive pixel's samples and one gather's hemisphere cells.
  uint64_t pixels = uint64_t(job.width) * uint64_t(job.height);
  uint64_t spp = uint64_t(std::max(1, p_.path.spp));
  uint64_t strip = uint64_t(kStripRows) * uint64_t(job.width) * spp;
  uint64_t workers = uint64_t(std::max(1u, std::thread::hardware_concurrency()));
  uint64_t adaptive = p_.adaptive_factor > 1 ? spp * uint64_t(p_.adaptive_factor) : 0;
  uint64_t cells = uint64_t(p_.gather.M) * uint64_t(p_.gather.N) * 64;
  return (pixels + strip + workers * adaptive) * kGbufferEntryBytes + workers * cells;
}

Color IrradianceCacheIntegrator::lobe_light(
    const FrameContext& ctx, const Ray& ray, Sampler& s, uint64_t& rays, uint64_t& from_records,
    std::vector<std::pair<uint32_t, float>>& scratch) const {
  Hit hit = ctx.accel->intersect(ray);
  ++rays;
  const Environment* env = ctx.lights.environment();
  // An escaped lobe sample sees the sky, which the pixel's direct light left out.
  if (!hit.valid()) return env ? env->radiance(ray.d) : Color(0);
  if (!p_.lobe_records || p_.path.max_bounces < 1)
    return full_.radiance(ctx, ray, 1, 0.f, s, rays, &hit).reflected();
  // A diffuse hit's light beyond its direct light is kd E / pi, E its
  // indirect irradiance: the records' where they cover the hit (Ward's
  // weight, as for a pixel's samples), with the hit's direct light by
  // light samples alone (no path goes on to find an emitter by the BSDF)
  // and without the sky's, which the records' E holds (their escaped rays
  // see it). A glossy hit, or one no record reaches, continues a path.
  // With no bounce allowed (0: direct light only) a path takes nothing here
  // (the first branch).
  SurfacePoint sp = make_surface(*ctx.scene, *ctx.accel, ray, hit);
  if (is_black(sp.ks) && !is_black(sp.kd)) {
    Interpolated e = interpolate(*store_, sp.p, sp.ns, scratch);
    if (e.weight > 0.f) {
      RayCount count;
      s.set_dimension(bounce_dimension(1));  // the pair a path's light sample takes here
      Color direct = direct_light(*ctx.accel, ctx.lights, sp, sp.bsdf(), -ray.d, s, count, false,
                                  nullptr, false);
      rays += count.rays;
      ++from_records;
      return direct + mul(sp.kd, e.value) * kInvPi;
    }
  }
  // The path starts from the surface made here, not made again.
  return full_.radiance(ctx, ray, 1, 0.f, s, rays, &hit, nullptr, &sp).reflected();
}

void IrradianceCacheIntegrator::render_frame(const FrameContext& ctx, Film& film, FrameStats& stats,
                                             const ProgressFn& progress) {
  const int W = film.width, H = film.height, spp = p_.path.spp;
  // More light samples help only lights with an area (emitters, the
  // environment): every light sample takes each punctual light whole, by the
  // same shadow ray, so a scene of punctual lights alone takes one.
  const int L = ctx.lights.emitters().empty() && !ctx.lights.environment() ? 1 : p_.light_samples;
  const int K = p_.radiance ? hsh::count(p_.rc_order) : 0;
  strongest_.assign(size_t(W) * size_t(H), 0);
  std::vector<float> pixel_weight(size_t(W) * size_t(H), 0.f);  // debug view: first sample's
  double trace_seconds = 0, gather_seconds = 0, resolve_seconds = 0;
  std::atomic<uint64_t> rays{0}, dropped{0}, uncovered{0}, widened{0}, adaptive{0},
      adaptive_added{0}, lobe_records{0};

  // Camera sample s of `count` of pixel (x, y), after its first `skip` (an
  // adaptive pixel's added samples), its ray traced to `hit` and its stream
  // past the jitter, into point i of g: direct light, traced glossy light,
  // its G-buffer point.
  auto shade_sample = [&](GBuffer& g, std::vector<SampleShade>& shade, std::vector<float>& F,
                          size_t i, int x, int y, int s, int count, int skip, Sampler& sampler,
                          const Ray& cam, const Hit& hit, SampleWork& w) {
    const int per_pixel = count / spp;  // 1, or an adaptive pixel's added multiple
    ++w.rays;
    if (!hit.valid()) {  // the background: the environment where it is visible
      const Environment* env = ctx.lights.environment();
      if (env && env->visible()) shade[i].direct = env->radiance(cam.d);
      return;
    }
    // The direct light at the hit: one light sample from the camera sample's
    // own stream, or L from streams s L + j of the pixel's count L, so that
    // all its light points are one stratified set.
    auto light_stream = [&](int j) {
      Sampler ls =
          camera_sampler(p_.path, ctx.frame, film.index(x, y), s * L + j, per_pixel * L, skip * L);
      ls.set_dimension(2);
      return ls;
    };
    Sampler first_light = L > 1 ? light_stream(0) : sampler;
    PathRadiance r = direct_.radiance(ctx, cam, 0, 0.f, first_light, w.rays, &hit);
    if (L > 1) {
      Color one = r.one_bounce;
      for (int j = 1; j < L; ++j) {
        Sampler ls = light_stream(j);
        one += direct_.radiance(ctx, cam, 0, 0.f, ls, w.rays, &hit).one_bounce;
      }
      r.one_bounce = one / float(L);
    }
    const SurfacePoint& sp = r.first;
    SampleShade& o = shade[i];
    const PhongHshTable* tab = p_.radiance && sp.glossy() ? table(sp.exponent) : nullptr;
    Color gl(0);
    if (sp.glossy() && !is_black(sp.ks) && !tab) {
      // The glossy lobe's indirect light, by one lobe sample.
      sampler.set_dimension(1000);
      V3f wo = -cam.d;
      Frame lobe(reflect(wo, sp.ns));
      float u1 = sampler.next(), u2 = sampler.next();
      V3f wi = lobe.to_world(warp::phong_lobe(sp.exponent, u1, u2));
      float cos_i = wi.dot(sp.ns);
      if (cos_i > 0.f && wi.dot(sp.ng) > 0.f) {
        Color in =
            lobe_light(ctx, spawn_ray(sp.p, sp.ng, wi), sampler, w.rays, w.lobe_records, w.scratch);
        gl = mul(sp.ks, in) * ((sp.exponent + 2.f) / (sp.exponent + 1.f) * cos_i);
      }
    }
    o.direct = r.emitted + r.one_bounce;
    o.traced = gl;
    if (!finite(o.direct) || !finite(o.traced)) {
      o.state = SampleShade::Dropped;  // never let one NaN sample poison a pixel; counted, reported
      ++w.dropped;
      return;
    }
    o.state = SampleShade::Hit;
    o.ks = sp.ks;
    o.albedo = sp.kd + sp.ks;
    o.normal = sp.ns;
    o.depth = r.hit.t;
    g.p[i] = sp.p;
    g.n[i] = sp.ns;
    g.ng[i] = sp.ng;
    g.kd[i] = sp.kd;
    g.diffuse[i] = !is_black(sp.kd);
    g.wo[i] = -cam.d;
    g.footprint[i] = ctx.camera.pixel_footprint(r.hit.t);
    g.material[i] = int(sp.material - ctx.scene->materials.data());
    g.glossy[i] = tab != nullptr;
    if (tab) tab->eval(Frame(sp.ns).to_local(g.wo[i]), &F[i * size_t(K)]);
  };
  // All `count` samples of pixel (x, y) after its first `skip`, into points
  // i0.. of g, as packets (/ic/packets; tests/test_pixel_shading.cpp).
  auto trace = [&](GBuffer& g, std::vector<SampleShade>& shade, std::vector<float>& F, size_t i0,
                   int x, int y, int count, int skip, SampleWork& w) {
    for (int start = 0; start < count; start += CameraPacket::kSize) {
      const int m = std::min(CameraPacket::kSize, count - start);
      w.packet.trace(ctx, p_.path, film.index(x, y), x, y, start, m, count / spp, skip,
                     p_.gather.packets);
      for (int k = 0; k < m; ++k)
        shade_sample(g, shade, F, i0 + size_t(start + k), x, y, start + k, count, skip,
                     w.packet.sampler[k], w.packet.ray[k], w.packet.hit[k], w);
    }
  };

  // A glossy sample that no radiance record reaches: the records within
  // twice a, as for irradiance (resolve()); else it keeps 0, counted in
  // uncovered_samples. Returns whether it found any.
  auto widen_glossy = [&](const GBuffer& g, const std::vector<float>& Fs, size_t i, Color& out,
                          std::vector<std::pair<uint32_t, float>>& scratch) -> uint64_t {
    Interpolated in = interpolate_widened(
        *rstore_, g.p[i], g.n[i], kWidenReachPx * g.footprint[i], kWiden,
        [&](const RadianceRecord& r) {
          return glossy_contribution(r, g.p[i], Frame(g.n[i]), &Fs[i * size_t(K)]);
        },
        scratch);
    if (in.weight <= 0.f) {
      ++uncovered;
      return 0;
    }
    out = in.value;
    return 1;
  };

  // Pixel `pix` from its n samples at g's points first..first+n-1: the film's
  // values; returns its noise, the standard error of the samples' mean
  // luminance over the square root of that mean (as Cycles' adaptive
  // sampling measures it: between absolute and relative error).
  auto resolve = [&](const GBuffer& g, const std::vector<SampleShade>& shade,
                     const std::vector<Color>& E, const std::vector<float>& weight,
                     const std::vector<uint32_t>& strongest, const std::vector<Color>& G,
                     size_t first, int n, size_t pix, Film& out,
                     std::vector<std::pair<uint32_t, float>>& scratch, uint64_t& local_uncovered,
                     uint64_t& local_widened) {
    // A diffuse sample that no record reaches (off the pixel centre, on a
    // sliver of surface no pixel centre sees) takes the records whose error
    // there is below twice a; failing those, the mean of its pixel's covered
    // samples, else the irradiance at the pixel centre, which placement
    // covered.
    Color fallback(0);
    int covered = 0, missing = 0;
    for (int s = 0; s < n; ++s)
      if (g.diffuse[first + size_t(s)]) {
        if (weight[first + size_t(s)] > 0.f)
          fallback += E[first + size_t(s)], ++covered;
        else
          ++missing;
      }
    if (covered)
      fallback /= float(covered);
    else if (missing && gb_.diffuse[pix]) {
      Interpolated in = interpolate(*store_, gb_.p[pix], gb_.n[pix], scratch);
      if (in.weight > 0.f) fallback = in.value, covered = 1;
    }
    Color direct(0), indirect(0), albedo(0);
    V3f normal(0);
    float depth = 0;
    int kept = 0;
    double sum = 0, sum2 = 0;
    bool first_covered = false;
    for (int s = 0; s < n; ++s) {
      size_t i = first + size_t(s);
      const SampleShade& o = shade[i];
      if (o.state == SampleShade::Dropped) continue;
      ++kept;
      if (o.state == SampleShade::Background) {
        direct += o.direct;  // the visible environment, or black
        double l = luminance(o.direct);
        sum += l, sum2 += l * l;
        continue;
      }
      Color ind = o.traced;
      if (g.diffuse[i]) {
        Color e = E[i];
        if (weight[i] <= 0.f) {
          float reach = kWidenReachPx * g.footprint[i];
          Interpolated wide = interpolate_widened(*store_, g.p[i], g.n[i], reach, kWiden, scratch);
          if (wide.weight > 0.f) {
            e = wide.value;
            ++local_widened;
          } else {
            e = fallback;
            if (!covered) ++local_uncovered;
          }
        } else if (!first_covered) {
          first_covered = true;
          strongest_[pix] = strongest[i];
          pixel_weight[pix] = weight[i];
        }
        ind += mul(g.kd[i], e) * kInvPi;
      }
      if (g.glossy[i])
        ind +=
            mul(o.ks, Color(std::max(G[i].x, 0.f), std::max(G[i].y, 0.f), std::max(G[i].z, 0.f)));
      direct += o.direct;
      indirect += ind;
      albedo += o.albedo;
      normal += o.normal;
      depth += o.depth;
      double l = luminance(o.direct + ind);
      sum += l, sum2 += l * l;
    }
    float inv = kept ? 1.f / float(kept) : 0.f;
    out.direct[pix] = direct * inv;
    out.indirect[pix] = indirect * inv;
    out.beauty[pix] = out.direct[pix] + out.indirect[pix];
    out.albedo[pix] = albedo * inv;
    out.normal[pix] = normalize_or(normal, V3f(0));
    out.depth[pix] = depth * inv;
    if (kept < 2) return 0.0;
    double mean = sum / kept, var = std::max(0.0, (sum2 / kept - mean * mean) * kept / (kept - 1));
    return std::sqrt(var / kept) / std::sqrt(std::max(mean, 1e-3));
  };

  // The GPU splat holds each kind's records for the whole frame.
  if (gpu_) {
    gpu_->load(*store_, ctx.camera);
    if (p_.radiance) gpu_->load(*rstore_, ctx.camera);
  }
  GBuffer sb;
  std::vector<SampleShade> shade;
  std::vector<float> F;  // BRDF coefficients of each glossy sample's view (K per sample)
  for (int y0 = 0; y0 < H; y0 += kStripRows) {
    const int h = std::min(kStripRows, H - y0);
    sb.resize(W, h, spp, y0);
    shade.assign(sb.size(), SampleShade());
    if (K) F.assign(sb.size() * size_t(K), 0.f);

    // 1. Trace each camera sample to its hit.
    auto t0 = std::chrono::steady_clock::now();
    parallel_for(size_t(h), [&](size_t row) {
      int y = y0 + int(row);
      SampleWork w;
      for (int x = 0; x < W; ++x) trace(sb, shade, F, sb.index(x, y, 0), x, y, spp, 0, w);
      rays += w.rays;
      dropped += w.dropped;
      lobe_records += w.lobe_records;
    });
    trace_seconds += since(t0);

    // 2. The records' values at every sample, by the chosen gather.
    t0 = std::chrono::steady_clock::now();
    std::vector<Color> E(sb.size(), Color(0)), G;
    std::vector<float> weight(sb.size(), 0.f);
    std::vector<uint32_t> strongest(sb.size(), 0);
    if (gpu_) {
      GlSplat::Options o;
      o.shade = true, o.strongest = true;
      SplatResult s = gpu_->run(sb, sb.diffuse, o);
      E = std::move(s.value);
      weight = std::move(s.weight);
      strongest = std::move(s.strongest);
    } else if (p_.splat) {
      auto contrib = [&](const IrradianceRecord& r, size_t i) {
        return extrapolate(r, sb.p[i], sb.n[i]);
      };
      SplatResult s = splat(*store_, ctx.camera, sb, sb.diffuse, &contrib, nullptr);
      E = std::move(s.value);
      weight = std::move(s.weight);
      strongest = std::move(s.strongest);
    } else {
      parallel_for(size_t(h), [&](size_t row) {
        std::vector<std::pair<uint32_t, float>> scratch;
        RecordCandidates near;  // the pixel's: one octree query for its samples
        for (int x = 0; x < W; ++x) {
          near.find(*store_, sb.p, sb.diffuse, sb.index(x, y0 + int(row), 0), size_t(spp));
          for (int s = 0; s < spp; ++s) {
            size_t i = sb.index(x, y0 + int(row), s);
            if (!sb.diffuse[i]) continue;
            Interpolated in = near.interpolate(*store_, sb.p[i], sb.n[i], scratch);
            E[i] = in.value;
            weight[i] = in.weight;
            strongest[i] = in.strongest;
          }
        }
      });
    }
    if (p_.radiance) {
      auto contrib = [&](const RadianceRecord& r, size_t i) {
        return glossy_contribution(r, sb.p[i], Frame(sb.n[i]), &F[i * size_t(K)]);
      };
      std::vector<float> gw;  // the radiance records' weight at each sample
      if (gpu_) {
        GlSplat::Options o;
        o.radiance = true, o.shade = true, o.F = F.data();
        SplatResult r = gpu_->run(sb, sb.glossy, o);
        G = std::move(r.value), gw = std::move(r.weight);
      } else if (p_.splat) {
        SplatResult r = splat(*rstore_, ctx.camera, sb, sb.glossy, &contrib, nullptr);
        G = std::move(r.value), gw = std::move(r.weight);
      } else {
        G.assign(sb.size(), Color(0));
        gw.assign(sb.size(), 0.f);
        parallel_for(size_t(h), [&](size_t row) {
          std::vector<std::pair<uint32_t, float>> scratch;
          RecordCandidates near;
          for (int x = 0; x < W; ++x) {
            near.find(*rstore_, sb.p, sb.glossy, sb.index(x, y0 + int(row), 0), size_t(spp));
            for (int s = 0; s < spp; ++s) {
              size_t i = sb.index(x, y0 + int(row), s);
              if (!sb.glossy[i]) continue;
              Interpolated in = near.interpolate(
                  *rstore_, sb.p[i], sb.n[i],
                  [&](const RadianceRecord& r) { return contrib(r, i); }, scratch);
              G[i] = in.value, gw[i] = in.weight;
            }
          }
        });
      }
      parallel_for(size_t(h), [&](size_t row) {
        std::vector<std::pair<uint32_t, float>> scratch;
        uint64_t local = 0;
        for (int x = 0; x < W; ++x)
          for (int s = 0; s < spp; ++s) {
            size_t i = sb.index(x, y0 + int(row), s);
            if (sb.glossy[i] && gw[i] <= 0.f) local += widen_glossy(sb, F, i, G[i], scratch);
          }
        widened += local;
      });
    }
    gather_seconds += since(t0);

    // 3. Each pixel: the mean of its samples; a noisy one shaded again with more.
    t0 = std::chrono::steady_clock::now();
    parallel_for(size_t(h), [&](size_t row) {
      int y = y0 + int(row);
      uint64_t local_uncovered = 0, local_widened = 0, local_adaptive = 0, local_added = 0;
      SampleWork w;
      std::vector<std::pair<uint32_t, float>> scratch;
      GBuffer ab;  // an adaptive pixel's samples
      std::vector<SampleShade> ashade;
      std::vector<float> aF, aw;
      std::vector<Color> aE, aG;
      std::vector<uint32_t> astrong;
      RecordCandidates near, near_glossy;  // the adaptive pixel's, for its samples
      for (int x = 0; x < W; ++x) {
        size_t pix = film.index(x, y);
        double err = resolve(sb, shade, E, weight, strongest, G, sb.index(x, y, 0), spp, pix, film,
                             scratch, local_uncovered, local_widened);
        int multiple = adaptive_multiple(err, p_.adaptive_threshold, p_.adaptive_factor);
        if (multiple <= 1) continue;
        // The pixel again with spp * multiple samples: the spp it has, and
        // the sequence's next spp * (multiple - 1) (with the first, its first
        // spp * multiple points: one stratified set), gathered by the octree
        // (the same bits as the splat). Keeping the first samples
        // saves their cost, and shrinks the bias of choosing pixels by their
        // noise by that share: the pixels left alone were chosen by it too.
        ++local_adaptive;
        const int n = spp * multiple, added = n - spp;
        local_added += uint64_t(added);
        ab.resize(1, 1, n, 0);
        ashade.resize(size_t(n));
        if (K) aF.resize(size_t(n) * size_t(K));
        aE.resize(size_t(n));
        aG.resize(p_.radiance ? size_t(n) : 0);
        aw.resize(size_t(n));
        astrong.resize(size_t(n));
        const size_t b = sb.index(x, y, 0);
        for (int s = 0; s < spp; ++s) {  // the samples the pixel has
          size_t i = b + size_t(s), j = size_t(s);
          ab.copy_point(j, sb, i);
          ashade[j] = shade[i];
          aE[j] = E[i], aw[j] = weight[i], astrong[j] = strongest[i];
          if (p_.radiance) aG[j] = G[i];
          if (K) std::copy_n(&F[i * size_t(K)], K, &aF[j * size_t(K)]);
        }
        for (int s = spp; s < n; ++s) {
          size_t i = size_t(s);
          ashade[i] = SampleShade();
          aE[i] = Color(0), aw[i] = 0.f, astrong[i] = 0;
          if (p_.radiance) aG[i] = Color(0);
        }
        trace(ab, ashade, aF, size_t(spp), x, y, added, spp, w);
        near.find(*store_, ab.p, ab.diffuse, size_t(spp), size_t(added));
        if (p_.radiance) near_glossy.find(*rstore_, ab.p, ab.glossy, size_t(spp), size_t(added));
        for (int s = spp; s < n; ++s) {
          size_t i = size_t(s);
          if (ab.diffuse[i]) {
            Interpolated in = near.interpolate(*store_, ab.p[i], ab.n[i], scratch);
            aE[i] = in.value, aw[i] = in.weight, astrong[i] = in.strongest;
          }
          if (ab.glossy[i]) {
            Interpolated in = near_glossy.interpolate(
                *rstore_, ab.p[i], ab.n[i],
                [&](const RadianceRecord& r) {
                  return glossy_contribution(r, ab.p[i], Frame(ab.n[i]), &aF[i * size_t(K)]);
                },
                scratch);
            aG[i] = in.value;
            if (in.weight <= 0.f) local_widened += widen_glossy(ab, aF, i, aG[i], scratch);
          }
        }
        resolve(ab, ashade, aE, aw, astrong, aG, 0, n, pix, film, scratch, local_uncovered,
                local_widened);
      }
      uncovered += local_uncovered;
      widened += local_widened;
      rays += w.rays;
      dropped += w.dropped;
      lobe_records += w.lobe_records;
      adaptive += local_adaptive;
      adaptive_added += local_added;
    });
    resolve_seconds += since(t0);
    progress(double(y0 + h) / double(H));
  }
  // Each record's coverage (the pixels whose S(p) holds it, the paper's
  // occlusion query) on the pixel centres, as placement and the temporal
  // record pass count it: the temporal cache's deletion reads it.
  auto c0 = std::chrono::steady_clock::now();
  if (coverage_after_shading_) {
    count_record_coverage(ctx, *store_, gb_.diffuse);
    if (p_.radiance) count_record_coverage(ctx, *rstore_, gb_.glossy);
  }
  gather_seconds += since(c0);

  if (p_.debug_records) {
    std::vector<Color> view(size_t(W) * size_t(H), Color(0));
    for (size_t i = 0; i < view.size(); ++i) {
      if (pixel_weight[i] <= 0) continue;
      uint64_t hsh = mix64(strongest_[i] + 1);
      view[i] = Color(0.2f + 0.6f * float(hsh & 255) / 255.f,
                      0.2f + 0.6f * float((hsh >> 8) & 255) / 255.f,
                      0.2f + 0.6f * float((hsh >> 16) & 255) / 255.f);
    }
    for (uint32_t id = 0; id < store_->id_bound(); ++id) {
      if (!store_->alive(id)) continue;
      float x, y;
      if (!ctx.camera.project((*store_)[id].p, x, y)) continue;
      int px = int(x), py = int(y);
      if (px >= 0 && py >= 0 && px < W && py < H)
        view[size_t(py) * size_t(W) + size_t(px)] = Color(1);
    }
    film.extra.emplace_back("records", std::move(view));
  }

  stats.rays += rays + record_rays_;
  stats.dropped_samples += dropped;
  stats.add("dropped_cells", double(dropped_cells_.exchange(0)));
  stats.add("records_created", placement_.created);
  stats.add("records_discarded", placement_.discarded);
  stats.add("records_alive", double(store_->size()));
  stats.add("holes", placement_.holes);
  stats.add("uncovered_samples", double(uncovered));
  stats.add("widened_samples", double(widened));
  stats.add("adaptive_pixels", double(adaptive));
  stats.add("adaptive_samples", double(adaptive_added));  // camera samples the noisy pixels added
  stats.add("lobe_samples_from_records", double(lobe_records));
  stats.add("record_rays", double(record_rays_));
  if (gpu_) stats.add("gpu_splats", double(gpu_->take_runs()));
  if (p_.secondary.on) {
    SecondaryStats ss = secondary_.take_stats();
    stats.add("secondary_records", double(secondary_.size()));
    stats.add("secondary_made", double(ss.made));
    stats.add("secondary_lookups", double(ss.lookups));
    stats.add("secondary_rays", double(ss.rays));
    if (secondary_.keeps_hits()) {
      stats.add("secondary_carried", double(ss.carried));
      stats.add("secondary_ended", double(ss.ended));
    }
  }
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
  stats.add("shade_seconds", trace_seconds);
  stats.add("resolve_seconds", resolve_seconds);
}

}  // namespace trc
