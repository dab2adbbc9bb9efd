// The low-discrepancy camera sampler: each dimension pair of a pixel's
// samples is a (0,2)-net, values are uniform across pixels, streams are pure
// functions of their key (threads, frame splits), and the error of an
// analytic direct-light integral falls faster with spp than with independent
// samples (a fitted slope, not a time).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gltf_builder.h"
#include "integrators/path.h"
#include "renderer/core/sampler.h"
#include "renderer/render/direct.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

double chi2_pvalue(double chi2, int dof) {  // Wilson-Hilferty, as in test_sampling.cpp
  double k = dof;
  double z = (std::cbrt(chi2 / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// Irradiance at p (normal n) from a polygon of uniform radiance L (Lambert's
// formula): E = L/2 sum_i theta_i (Gamma_i . n), over the polygon's edges as
// seen from p. Orientation-free (absolute value).
double polygon_irradiance(const std::vector<V3f>& poly, const V3f& p, const V3f& n, double L) {
  double sum = 0;
  for (size_t i = 0; i < poly.size(); ++i) {
    V3f a = (poly[i] - p).normalized(), b = (poly[(i + 1) % poly.size()] - p).normalized();
    double theta = std::acos(std::clamp(double(a.dot(b)), -1.0, 1.0));
    V3f g = a.cross(b).normalized();
    sum += theta * g.dot(n);
  }
  return 0.5 * L * std::abs(sum);
}

// Least-squares slope of log y against log x.
double loglog_slope(const std::vector<double>& x, const std::vector<double>& y) {
  double mx = 0, my = 0;
  for (size_t i = 0; i < x.size(); ++i) mx += std::log(x[i]), my += std::log(y[i]);
  mx /= double(x.size()), my /= double(x.size());
  double sxy = 0, sxx = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    double dx = std::log(x[i]) - mx;
    sxy += dx * (std::log(y[i]) - my);
    sxx += dx * dx;
  }
  return sxy / sxx;
}

}  // namespace

TEST(SobolSampler, EveryPairOfAPixelsSamplesIsA02Net) {
  // 16 samples: every elementary interval of area 1/16 (1x16, 2x8, 4x4, 8x2, 16x1) holds one point.
  const uint32_t n = 16;
  for (uint64_t pixel : {0ull, 7ull, 123456ull})
    for (uint32_t pair = 0; pair < 12; ++pair) {
      std::vector<std::pair<float, float>> pts;
      for (uint32_t s = 0; s < n; ++s) {
        Sampler smp = Sampler::camera(SamplerKind::Sobol, 3, 5, pixel, s, n);
        smp.set_dimension(2 * pair);
        float u = smp.next(), v = smp.next();
        pts.push_back({u, v});
      }
      for (int a = 0; a <= 4; ++a) {
        int nx = 1 << a, ny = int(n) >> a;
        std::vector<int> count(n, 0);
        for (auto [u, v] : pts) ++count[size_t(int(u * float(nx)) * ny + int(v * float(ny)))];
        for (int c : count)
          ASSERT_EQ(c, 1) << "pixel " << pixel << " pair " << pair << " intervals " << nx << "x"
                          << ny;
      }
    }
}

TEST(SobolSampler, AddedSamplesMakeOneNetWithThePixelsFirst) {
  // A noisy pixel's 8 samples and the 24 it adds (skip 8): in every pair,
  // together the points of its 32 as one set, so a (0,2)-net; the 24 alone
  // are other points than the 8. Random streams: the added ones are new.
  const uint32_t first = 8, added = 24, n = first + added;
  for (uint32_t pair = 0; pair < 6; ++pair) {
    std::vector<std::pair<float, float>> both, whole;
    for (uint32_t s = 0; s < n; ++s) {
      Sampler a = s < first
                      ? Sampler::camera(SamplerKind::Sobol, 3, 5, 77, s, first)
                      : Sampler::camera(SamplerKind::Sobol, 3, 5, 77, s - first, added, first);
      Sampler w = Sampler::camera(SamplerKind::Sobol, 3, 5, 77, s, n);
      a.set_dimension(2 * pair), w.set_dimension(2 * pair);
      float u = a.next(), v = a.next();
      both.push_back({u, v});
      u = w.next(), v = w.next();
      whole.push_back({u, v});
    }
    std::sort(both.begin(), both.end());
    std::sort(whole.begin(), whole.end());
    ASSERT_EQ(both, whole) << "pair " << pair;
  }
  Sampler r0 = Sampler::camera(SamplerKind::Random, 3, 5, 77, 0, first);
  Sampler r1 = Sampler::camera(SamplerKind::Random, 3, 5, 77, 0, added, first);
  EXPECT_NE(r0.next(), r1.next());
}

TEST(SobolSampler, ValuesAreUniformAcrossPixelsAndSamples) {
  const int bins = 64, pixels = 20000, spp = 8;
  for (uint32_t dim : {0u, 1u, 9u, 40u}) {
    std::vector<double> h(bins, 0);
    for (int px = 0; px < pixels; ++px)
      for (int s = 0; s < spp; ++s) {
        Sampler smp = Sampler::camera(SamplerKind::Sobol, 1, 0, uint64_t(px), uint32_t(s), spp);
        smp.set_dimension(dim);
        float u = smp.next();
        ASSERT_GE(u, 0.f);
        ASSERT_LT(u, 1.f);
        h[size_t(u * bins)] += 1;
      }
    // Within a pixel the values are stratified (less spread than chance), so
    // the test is one-sided at the top: a biased warp would push chi2 up.
    double chi2 = 0, e = double(pixels) * spp / bins;
    for (double o : h) chi2 += (o - e) * (o - e) / e;
    EXPECT_GT(chi2_pvalue(chi2, bins - 1), 1e-3) << "dimension " << dim + 1;
  }
}

TEST(SobolSampler, PairsOfOneSampleAreNotCorrelated) {
  // The per-pair index permutation: across pixels, the first value of two pairs of one sample are
  // independent.
  const int pixels = 40000, spp = 16;
  double sxy = 0, sx = 0, sy = 0, sxx = 0, syy = 0;
  int n = 0;
  for (int px = 0; px < pixels; ++px) {
    Sampler smp = Sampler::camera(SamplerKind::Sobol, 0, 0, uint64_t(px), uint32_t(px % spp), spp);
    smp.set_dimension(2);
    double x = smp.next();
    smp.set_dimension(4);
    double y = smp.next();
    sxy += x * y, sx += x, sy += y, sxx += x * x, syy += y * y, ++n;
  }
  double cov = sxy / n - sx / n * sy / n,
         r = cov / std::sqrt((sxx / n - sx * sx / n / n) * (syy / n - sy * sy / n / n));
  EXPECT_LT(std::abs(r), 4 / std::sqrt(double(n)));
}

TEST(SobolSampler, StreamsArePureFunctionsOfTheirKey) {
  Sampler a = Sampler::camera(SamplerKind::Sobol, 7, 3, 1000, 5, 16),
          b = Sampler::camera(SamplerKind::Sobol, 7, 3, 1000, 5, 16);
  Sampler c = Sampler::camera(SamplerKind::Sobol, 7, 3, 1001, 5, 16),
          d = Sampler::camera(SamplerKind::Sobol, 7, 4, 1000, 5, 16);
  int same_c = 0, same_d = 0;
  for (int i = 0; i < 16; ++i) {
    float x = a.next();
    EXPECT_EQ(x, b.next());
    same_c += x == c.next();
    same_d += x == d.next();
  }
  EXPECT_LE(same_c, 1);
  EXPECT_LE(same_d, 1);
  // Absolute slots: a jump to a dimension gives what drawing up to it gives, on either value of a
  // pair.
  for (uint32_t skip : {4u, 5u}) {
    Sampler e = Sampler::camera(SamplerKind::Sobol, 7, 3, 1000, 5, 16), f = e;
    for (uint32_t k = 0; k < skip; ++k) e.next();
    f.set_dimension(skip);
    EXPECT_EQ(e.next(), f.next());
    EXPECT_EQ(e.next(), f.next());
  }
}

TEST(SobolSampler, DirectLightErrorFallsFasterWithSppThanIndependentSamples) {
  // A Lambert floor under a square lamp (no occluder): at each of 300 points
  // the direct light estimated with spp camera-sample streams, against
  // Lambert's closed form. Independent samples: RMSE ~ spp^-0.5.
  std::string dir = temp_dir("sobol_convergence");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(4, 0, b.lambert(0.5f))}});
  const float h = 0.5f, H = 1.f, Le = 3.f;
  b.node({{"mesh", b.quad_y(h, H, b.lambert(0, Le), true)}});
  b.camera({0, 3, 0}, 0.8f, {-0.70710678f, 0, 0, 0.70710678f});
  b.write(dir);
  TestJob j(write_settings(dir, {{"scene", "scene.gltf"}, {"resolution", {8, 8}}}), {});
  Session session(j.scene, j.job, j.settings);
  FrameContext ctx = session.frame(0);
  std::vector<V3f> lamp = {V3f(-h, H, -h), V3f(-h, H, h), V3f(h, H, h), V3f(h, H, -h)};
  const int points = 300;
  std::vector<double> spps = {4, 16, 64, 256}, err_sobol, err_random;
  for (SamplerKind kind : {SamplerKind::Sobol, SamplerKind::Random}) {
    for (double spp : spps) {
      double se = 0;
      Sampler place(99);
      for (int k = 0; k < points; ++k) {
        SurfacePoint sp;
        sp.p = V3f(2.4f * place.next() - 1.2f, 0, 2.4f * place.next() - 1.2f);
        sp.ng = sp.ns = V3f(0, 1, 0);
        sp.kd = Color(0.5f);
        sp.ks = Color(0);
        Bsdf bsdf = sp.bsdf();
        double sum = 0;
        RayCount count;
        for (int s = 0; s < int(spp); ++s) {
          Sampler smp = Sampler::camera(kind, 0, 0, uint64_t(k), uint32_t(s), uint32_t(spp));
          smp.set_dimension(2);  // after the pixel jitter, as the path tracer's first bounce
          sum += direct_light(*ctx.accel, ctx.lights, sp, bsdf, V3f(0, 1, 0), smp, count, false).x;
        }
        double exact = 0.5 / M_PI * polygon_irradiance(lamp, sp.p, sp.ns, Le);
        se += std::pow(sum / spp - exact, 2);
      }
      (kind == SamplerKind::Sobol ? err_sobol : err_random).push_back(std::sqrt(se / points));
    }
  }
  double slope_sobol = loglog_slope(spps, err_sobol), slope_random = loglog_slope(spps, err_random);
  std::printf(
      "direct-light RMSE by spp 4..256: sobol %.2e %.2e %.2e %.2e (slope %.2f), random %.2e %.2e "
      "%.2e %.2e (slope %.2f)\n",
      err_sobol[0], err_sobol[1], err_sobol[2], err_sobol[3], slope_sobol, err_random[0],
      err_random[1], err_random[2], err_random[3], slope_random);
  EXPECT_NEAR(slope_random, -0.5,
              0.1);  // the estimator is right: independent samples converge as they must
  EXPECT_LT(slope_sobol, -0.8);  // stratified pairs: close to spp^-1 for this smooth integrand
  EXPECT_LT(err_sobol[3], err_random[3] / 4);
}

TEST(SobolSampler, SamePixelsOnAnyThreadCountAndFrameSplit) {
  const std::string cube =
      std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
  for (const char* integrator : {"path", "ic"}) {
    for (bool same : {true, false}) {
      std::vector<std::pair<std::string, Json>> sets = {{"/integrator", integrator},
                                                        {"/resolution", Json::array({24, 18})},
                                                        {"/spp", 4},
                                                        {"/ic/hemisphere_m", 8},
                                                        {"/ic/hemisphere_n", 8},
                                                        {"/sampler/same_every_frame", same},
                                                        {"/frames/start", 60},
                                                        {"/frames/end", 61}};
      TestJob whole(cube, sets);
      auto in = create_integrator(whole.settings);
      std::vector<Film> both;
      {
        ThreadLimit two(2);
        both = whole.render_all(*in);
      }
      sets.push_back({"/frames/start", 61});
      TestJob split(cube, sets);  // frame 61 alone, on one thread
      Film one = split.render(nullptr, 1);
      for (size_t i = 0; i < one.pixel_count(); ++i)
        ASSERT_EQ(one.beauty[i], both[1].beauty[i]) << integrator << " pixel " << i;
      if (std::string(integrator) == "path") {
        // The same sequence every frame or not: frames 60 and 61 share noise only when asked.
        size_t equal_noise = 0, lit = 0;
        for (size_t i = 0; i < one.pixel_count(); ++i)
          if (both[1].beauty[i].x > 0) ++lit, equal_noise += both[0].beauty[i] == both[1].beauty[i];
        ASSERT_GT(lit, one.pixel_count() / 2);
        if (same)
          EXPECT_GT(equal_noise, lit / 4) << "static pixels should not change";
        else
          EXPECT_LT(equal_noise, lit / 20);
      }
    }
  }
}
