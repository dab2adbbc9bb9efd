// Sub-pixel cache shading: on a sharp silhouette between a bright plate and a
// dark floor, the caches' indirect light per camera sample (interpolated at
// the sample's hit, reflected with its kd) matches the path tracer's mean on
// the edge pixels within noise, where interpolating once at the pixel centre
// and reflecting with the centre's kd does not; both gathers give the same
// bits there.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/interpolation.h"
#include "gltf_builder.h"
#include "integrators/adaptive_sampling.h"
#include "integrators/irradiance_cache.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

// Looking down at a dark floor (kd 0.05) half covered by a bright plate (kd
// 0.9, 0.4 above it, edge along x = 0), under a white ceiling lit from below
// by a point light: both surfaces get indirect light from the ceiling.
std::string silhouette_scene() {
  std::string dir = temp_dir("silhouette");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(6, 0, b.lambert(0.05f))}});
  b.node({{"mesh", b.mesh({-3, 0.4f, -3, -3, 0.4f, 3, 0, 0.4f, 3, 0, 0.4f, -3}, {0, 1, 2, 0, 2, 3},
                          b.lambert(0.9f))}});
  b.node({{"mesh", b.quad_y(6, 3, b.lambert(0.8f), true)}});
  b.light({{"type", "point"}, {"intensity", 2000.0}}, {0.7f, 2.2f, 0.3f});
  b.camera({0.05f, 1.6f, 0}, 0.9f, {-0.70710678f, 0, 0, 0.70710678f});
  b.write(dir);
  return write_settings(
      dir, {{"scene", "scene.gltf"}, {"resolution", {32, 32}}, {"path", {{"max_bounces", 2}}}});
}

// A bright lamp quad hanging over a dark floor, seen from above at size x
// size pixels, one bounce: the lamp's edge pixels are the noisy ones.
std::string lamp_edges_scene(const std::string& name, int size) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(6, 0, b.lambert(0.3f))}});
  b.node(
      {{"mesh", b.mesh({-0.5f, 0.3f, -0.4f, -0.5f, 0.3f, 0.4f, 0.4f, 0.3f, 0.5f, 0.5f, 0.3f, -0.5f},
                       {0, 1, 2, 0, 2, 3}, b.lambert(0, 20))}});
  b.camera({0.03f, 2.f, 0.02f}, 0.9f, {-0.70710678f, 0, 0, 0.70710678f});
  b.write(dir);
  return write_settings(
      dir, {{"scene", "scene.gltf"}, {"resolution", {size, size}}, {"path", {{"max_bounces", 1}}}});
}

}  // namespace

TEST(PixelShading, SilhouetteEdgesMatchThePathTracerPerSampleNotPerPixelCentre) {
  std::string file = silhouette_scene();
  const std::vector<std::pair<std::string, Json>> cache = {{"/integrator", "ic"},
                                                           {"/spp", 16},
                                                           {"/ic/a", 0.15},
                                                           {"/ic/hemisphere_m", 32},
                                                           {"/ic/hemisphere_n", 32}};
  TestJob ic(file, cache);
  auto in = create_integrator(ic.settings);
  auto& icr = dynamic_cast<IrradianceCacheIntegrator&>(*in);
  Session session(ic.scene, ic.job, ic.settings);
  FrameContext ctx = session.frame(0);
  FrameStats st;
  Film film = session.render(icr, ctx, st);

  TestJob ref(file, {{"/integrator", "path"}, {"/spp", 2048}}),
      ref2(file, {{"/integrator", "path"}, {"/spp", 2048}, {"/seed", 1}});
  Film pt = ref.render(), pt2 = ref2.render();  // two seeds: the reference's own noise

  // Edge pixels: the camera rays through a pixel's left and right edges meet different surfaces.
  auto surface = [&](float x, float y) {
    Ray r = ctx.camera.generate(x, y);
    Hit h = ctx.accel->intersect(r);
    return h.valid() ? r.o.y + r.d.y * h.t : -1.f;  // height of the hit: 0 floor, 0.4 plate
  };
  const GBuffer& gb = icr.gbuffer();
  double se_sample = 0, se_centre = 0, se_ref = 0, se_inner = 0, se_inner_ref = 0, se_refs = 0;
  double sum_sample = 0, sum_centre = 0, sum_ref = 0;
  int edges = 0, inner = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      size_t i = film.index(x, y);
      double want = pt.indirect[i].x;
      float a = surface(float(x) + 0.02f, float(y) + 0.5f),
            c = surface(float(x) + 0.98f, float(y) + 0.5f);
      if (std::abs(a - c) < 0.2f) {  // one surface: the noise level the edges are held to
        se_inner += std::pow(film.indirect[i].x - want, 2);
        se_inner_ref += want * want;
        ++inner;
        continue;
      }
      ++edges;
      // The pixel-centre version: irradiance at the centre's point, times the centre's kd, for
      // every sample.
      std::vector<std::pair<uint32_t, float>> scratch;
      Interpolated e = interpolate(icr.store(), gb.p[i], gb.n[i], scratch);
      double centre = gb.kd[i].x * e.value.x * kInvPi;
      se_sample += std::pow(film.indirect[i].x - want, 2);
      se_refs += std::pow(double(pt2.indirect[i].x) - want, 2);
      sum_sample += film.indirect[i].x, sum_centre += centre, sum_ref += want;
      se_centre += std::pow(centre - want, 2);
      se_ref += want * want;
    }
  ASSERT_GE(edges, 20);  // one column of the image, or so
  double rms_ref = std::sqrt(se_ref / edges), e_sample = std::sqrt(se_sample / edges) / rms_ref,
         e_centre = std::sqrt(se_centre / edges) / rms_ref,
         e_inner = std::sqrt(se_inner / se_inner_ref);
  double noise = std::sqrt(se_refs / 2 / edges) / rms_ref;  // the reference's own, per pixel
  double bias_sample = (sum_sample - sum_ref) / sum_ref,
         bias_centre = (sum_centre - sum_ref) / sum_ref;
  std::printf(
      "edge pixels %d: relative RMSE per sample %.3f (bias %+.3f), per pixel centre %.3f (bias "
      "%+.3f); "
      "reference noise %.3f; other pixels %.3f\n",
      edges, e_sample, bias_sample, e_centre, bias_centre, noise, e_inner);
  // Within noise: per pixel, the reference's noise and the records' (32x32
  // gathers, a few percent as off the edges) add up to the error; over the
  // edge column, the mean is unbiased to the reference's standard error plus
  // the records' own few percent. The pixel-centre version is far off.
  EXPECT_LT(e_sample, std::sqrt(noise * noise + std::pow(2 * e_inner, 2)));
  EXPECT_LT(std::abs(bias_sample), 4 * noise / std::sqrt(double(edges)) + 0.03);
  EXPECT_GT(std::abs(bias_centre), 0.2);
  EXPECT_GT(e_centre, 3 * e_sample);

  // Octree = splat on the same scene, bit for bit.
  auto with_splat = cache;
  with_splat.push_back({"/ic/gather", "splat"});
  TestJob sp(file, with_splat);
  Film s = sp.render();
  for (size_t i = 0; i < s.pixel_count(); ++i) {
    ASSERT_EQ(s.indirect[i], film.indirect[i]) << "pixel " << i;
    ASSERT_EQ(s.beauty[i], film.beauty[i]) << "pixel " << i;
  }
}

TEST(PixelShading, AdaptiveSamplingLowersTheErrorOfAVisibleLampsEdges) {
  // A bright lamp seen against a dark floor: its edge pixels are the noisy
  // ones, and adaptive sampling re-shades them (and few others) with more
  // samples. Error against a 4096-spp path-traced reference.
  std::string file = lamp_edges_scene("lamp_edges", 32);
  std::vector<std::pair<std::string, Json>> sets = {
      {"/integrator", "ic"}, {"/spp", 8}, {"/ic/hemisphere_m", 16}, {"/ic/hemisphere_n", 16}};
  TestJob plain(file, sets);
  plain.settings.set("/ic/adaptive_threshold", 0, "test");
  sets.push_back({"/ic/adaptive_threshold", 0.1});
  TestJob adaptive(file, sets);
  TestJob ref(file, {{"/integrator", "path"}, {"/spp", 4096}});
  FrameStats sp, sa;
  Film p = plain.render(&sp), a = adaptive.render(&sa), r = ref.render();
  auto rmse = [&](const Film& f) {
    double s = 0;
    for (size_t i = 0; i < f.pixel_count(); ++i)
      s += std::pow(double(f.beauty[i].x) - r.beauty[i].x, 2);
    return std::sqrt(s / double(f.pixel_count()));
  };
  double ep = rmse(p), ea = rmse(a), share = stat(sa, "adaptive_pixels") / double(a.pixel_count());
  std::printf(
      "beauty RMSE %.4f without, %.4f with adaptive sampling (%.1f %% of the pixels re-shaded)\n",
      ep, ea, 100 * share);
  EXPECT_EQ(stat(sp, "adaptive_pixels"), 0);
  EXPECT_GT(share, 0.02);  // the lamp's outline, about 4 of 32 columns and rows...
  EXPECT_LT(share, 0.3);   // ...not the whole image
  EXPECT_LT(ea, 0.5 * ep);
  // Deterministic: the same pixels on one thread.
  Film a1 = adaptive.render(nullptr, 1);
  for (size_t i = 0; i < a.pixel_count(); ++i)
    ASSERT_EQ(a1.beauty[i], a.beauty[i]) << "pixel " << i;
}

TEST(PixelShading, AnAdaptivePixelKeepsTheSamplesItHas) {
  // The lamp's edges again, each noisy pixel taking twice its samples: the 8
  // it has and the sequence's next 8. Its error then follows the first
  // pass's (0.44 here), where 16 samples drawn afresh do not (-0.27: the
  // pixels were chosen for their first pass's error); and it adds 8
  // samples a pixel, not 16.
  std::string file = lamp_edges_scene("lamp_edges_kept", 48);
  std::vector<std::pair<std::string, Json>> sets = {
      {"/integrator", "ic"}, {"/spp", 8}, {"/ic/hemisphere_m", 16}, {"/ic/hemisphere_n", 16}};
  TestJob plain(file, sets);
  plain.settings.set("/ic/adaptive_threshold", 0, "test");
  sets.push_back({"/ic/adaptive_threshold", 0.1});
  sets.push_back({"/ic/adaptive_factor", 2});
  TestJob twice(file, sets);
  TestJob ref(file, {{"/integrator", "path"}, {"/spp", 4096}});
  FrameStats sp, st;
  Film p = plain.render(&sp), a = twice.render(&st), r = ref.render();
  double reshaded = stat(st, "adaptive_pixels");
  EXPECT_EQ(stat(st, "adaptive_samples"), 8 * reshaded);
  EXPECT_EQ(stat(sp, "adaptive_samples"), 0);
  // The pixels whose value changed: re-shaded ones (a second set that
  // repeated the first would change none). Not all of them: where the floor
  // is black, a pixel's value is the lamp's share of its samples, and two
  // stratified sets often count the same share.
  std::vector<double> ep, ea;
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    if (a.beauty[i] == p.beauty[i]) continue;
    ep.push_back(double(p.beauty[i].x) - r.beauty[i].x);
    ea.push_back(double(a.beauty[i].x) - r.beauty[i].x);
  }
  ASSERT_LE(double(ep.size()), reshaded);
  ASSERT_GT(ep.size(), 20u);
  double sxy = 0, sxx = 0, syy = 0;
  for (size_t k = 0; k < ep.size(); ++k)
    sxy += ep[k] * ea[k], sxx += ep[k] * ep[k], syy += ea[k] * ea[k];
  double corr = sxy / std::sqrt(sxx * syy);
  std::printf("%zu pixels re-shaded: their error's correlation with the first pass's %.3f\n",
              ep.size(), corr);
  EXPECT_GT(corr, 0.25);
  EXPECT_LT(corr, 0.95);  // not the first pass alone either
}

TEST(PixelShading, AdaptiveSamplesBringTheNoiseToTheThreshold) {
  // Noise falls as 1 / sqrt(samples): twice the threshold takes 4 times the
  // samples, not the cap; a pixel barely over it takes 2, one far over it the cap.
  EXPECT_EQ(adaptive_multiple(0.06, 0.03, 16), 4);
  EXPECT_EQ(adaptive_multiple(0.09, 0.03, 16), 9);
  EXPECT_EQ(adaptive_multiple(0.031, 0.03, 16), 2);
  EXPECT_EQ(adaptive_multiple(0.5, 0.03, 16), 16);
  EXPECT_EQ(adaptive_multiple(0.5, 0.03, 8), 8);
  // At or below the threshold, off, or a NaN noise estimate: the pixel stays.
  EXPECT_EQ(adaptive_multiple(0.03, 0.03, 16), 1);
  EXPECT_EQ(adaptive_multiple(0.5, 0, 16), 1);
  EXPECT_EQ(adaptive_multiple(0.5, 0.03, 1), 1);
  EXPECT_EQ(adaptive_multiple(std::nan(""), 0.03, 16), 1);
  EXPECT_EQ(adaptive_multiple(INFINITY, 0.03, 16), 16);
}

TEST(PixelShading, ExtraLightSamplesGoToLightsWithAnAreaAlone) {
  // Under a point light every light sample is the same shadow ray: four take
  // the rays and the bits of one.
  std::string file = silhouette_scene();
  std::vector<std::pair<std::string, Json>> sets = {{"/integrator", "ic"},
                                                    {"/spp", 4},
                                                    {"/ic/hemisphere_m", 8},
                                                    {"/ic/hemisphere_n", 8},
                                                    {"/ic/adaptive_threshold", 0}};
  TestJob one(file, sets);
  one.settings.set("/ic/light_samples", 1, "test");
  TestJob four(file, sets);
  four.settings.set("/ic/light_samples", 4, "test");
  FrameStats s1, s4;
  Film f1 = one.render(&s1), f4 = four.render(&s4);
  EXPECT_EQ(s1.rays, s4.rays);
  for (size_t i = 0; i < f1.pixel_count(); ++i) ASSERT_EQ(f1.beauty[i], f4.beauty[i]) << i;

  // Under an area lamp they are stratified over its area: the floor's direct
  // light (the lamp and its outline masked out) is less noisy.
  std::string dir = temp_dir("lamp_light_samples");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(6, 0, b.lambert(0.5f))}});
  b.node(
      {{"mesh", b.mesh({-0.3f, 0.6f, -0.3f, 0.3f, 0.6f, -0.3f, 0.3f, 0.6f, 0.3f, -0.3f, 0.6f, 0.3f},
                       {0, 1, 2, 0, 2, 3}, b.lambert(0, 10))}});
  b.camera({0.03f, 2.f, 0.02f}, 0.9f, {-0.70710678f, 0, 0, 0.70710678f});
  b.write(dir);
  std::string lamp = write_settings(
      dir, {{"scene", "scene.gltf"}, {"resolution", {32, 32}}, {"path", {{"max_bounces", 0}}}});
  // By area: sampled by solid angle, one light sample already has the four's
  // error here (measured 0.0203 against 0.0197; by area 0.0408 against
  // 0.0209), so the stratification would not show.
  sets.push_back({"/lights/sampling", "area"});
  TestJob l1(lamp, sets), l4(lamp, sets), ref(lamp, {{"/integrator", "path"}, {"/spp", 4096}});
  l1.settings.set("/ic/light_samples", 1, "test");
  l4.settings.set("/ic/light_samples", 4, "test");
  Film a = l1.render(), c = l4.render(), r = ref.render();
  auto rmse = [&](const Film& f) {
    double s = 0;
    int n = 0;
    for (int y = 1; y + 1 < 32; ++y)
      for (int x = 1; x + 1 < 32; ++x) {
        float near_lamp = 0;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            near_lamp = std::max(near_lamp, r.beauty[size_t((y + dy) * 32 + x + dx)].x);
        if (near_lamp > 5.f) continue;  // the lamp (10) and the pixels beside it
        size_t i = size_t(y * 32 + x);
        s += std::pow(double(f.beauty[i].x) - r.beauty[i].x, 2);
        ++n;
      }
    EXPECT_GT(n, 500);
    return std::sqrt(s / n);
  };
  double e1 = rmse(a), e4 = rmse(c);
  std::printf("floor's direct light, RMSE: %.5f with 1 light sample, %.5f with 4\n", e1, e4);
  EXPECT_LT(e4, 0.6 * e1);
}

TEST(PixelShading, CameraRaysAsPacketsHitWhatSingleRaysHit) {
  // A pixel's camera samples go to Embree as 16-wide packets (/ic/packets,
  // with the gathers' rays): on the silhouette scene, with its edge pixels
  // and an adaptive pass (21 and 37 samples a pixel are not multiples of 16),
  // the same pixels bit for bit as one ray at a time. Where two surfaces
  // coincide (z-fighting) Embree's packet and single-ray traversals may
  // report either: on japanese_interior 3 % of the camera rays did.
  std::string file = silhouette_scene();
  std::vector<std::pair<std::string, Json>> sets = {{"/integrator", "ic"},
                                                    {"/spp", 21},
                                                    {"/ic/adaptive_threshold", 0.02},
                                                    {"/ic/hemisphere_m", 16},
                                                    {"/ic/hemisphere_n", 16}};
  TestJob packets(file, sets);
  sets.push_back({"/ic/packets", false});
  TestJob single(file, sets);
  FrameStats sp, ss;
  Film a = packets.render(&sp), b = single.render(&ss);
  EXPECT_GT(stat(sp, "adaptive_pixels"), 10);
  EXPECT_GT(sp.rays, 0u);
  EXPECT_EQ(sp.rays, ss.rays);
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    ASSERT_EQ(a.beauty[i], b.beauty[i]) << "pixel " << i;
    ASSERT_EQ(a.depth[i], b.depth[i]) << "pixel " << i;
  }
}
