// The irradiance cache end to end: both gathers give the same bits, the same
// records and pixels on 1 or 2 threads, its indirect light converges to the
// path tracer's as a falls, settings are checked, and the hard cases hold.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/weighting.h"
#include "gltf_builder.h"
#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/film/image_io.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";

std::vector<std::pair<std::string, Json>> small_ic(float a) {
  return {{"/integrator", "ic"},
          {"/resolution", Json::array({64, 48})},
          {"/ic/a", a},
          {"/spp", 4},
          {"/ic/hemisphere_m", 32},
          {"/ic/hemisphere_n", 32},
          {"/frames/start", 60},
          {"/frames/end", 60}};
}

}  // namespace

TEST(IrradianceCache, SplatAndOctreeGiveTheSameImage) {
  auto sets = small_ic(0.2f);
  TestJob octree(kCube, sets);
  sets.push_back({"/ic/gather", "splat"});
  TestJob splat(kCube, sets);
  FrameStats so, ss;
  Film a = octree.render(&so), b = splat.render(&ss);
  EXPECT_EQ(stat(so, "records_created"), stat(ss, "records_created"));
  EXPECT_GT(stat(so, "records_created"), 10);
  for (size_t i = 0; i < a.pixel_count(); ++i)
    ASSERT_EQ(a.indirect[i], b.indirect[i]) << "pixel " << i;
}

TEST(IrradianceCache, SameRecordsAndPixelsOnOneOrTwoThreads) {
  TestJob j(kCube, small_ic(0.15f));
  FrameStats s1, s2;
  Film a = j.render(&s1, 1), b = j.render(&s2, 2);
  EXPECT_EQ(stat(s1, "records_created"), stat(s2, "records_created"));
  EXPECT_EQ(stat(s1, "records_discarded"), stat(s2, "records_discarded"));
  for (size_t i = 0; i < a.pixel_count(); ++i) ASSERT_EQ(a.beauty[i], b.beauty[i]) << "pixel " << i;
  EXPECT_EQ(stat(s1, "holes"), 0);
}

TEST(IrradianceCache, IndirectErrorFallsWithAccuracy) {
  // Reference: the path tracer on the same transport, 4096 spp. The cache
  // interpolates at pixel centres, the path tracer averages over the pixel:
  // silhouette pixels (depth jumps) are left out so the comparison measures
  // the cache's interpolation error, not the pixel filter.
  TestJob ref(kCube, {{"/resolution", Json::array({64, 48})},
                      {"/spp", 4096},
                      {"/frames/start", 60},
                      {"/frames/end", 60}});
  Film r = ref.render();
  std::vector<char> smooth(r.pixel_count(), 0);
  double mean = 0;
  int n = 0;
  for (size_t i : smooth_pixels(r)) {
    smooth[i] = 1;
    mean += (r.indirect[i].x + r.indirect[i].y + r.indirect[i].z) / 3;
    ++n;
  }
  mean /= n;
  ASSERT_GT(n, 1500);
  std::vector<double> err;
  for (float a : {0.8f, 0.4f, 0.2f}) {
    auto sets = small_ic(a);
    sets.push_back({"/ic/hemisphere_m", 96});
    sets.push_back({"/ic/hemisphere_n", 96});
    TestJob j(kCube, sets);
    Film f = j.render();
    double s = 0;
    for (size_t i = 0; i < f.pixel_count(); ++i)
      if (smooth[i])
        for (int c = 0; c < 3; ++c) s += std::pow(double(f.indirect[i][c]) - r.indirect[i][c], 2);
    err.push_back(std::sqrt(s / (3.0 * n)));
    std::printf("a %.2f: indirect RMSE %.5f (%.1f %% of the mean)\n", a, err.back(),
                100 * err.back() / mean);
  }
  EXPECT_GT(err[0], err[1]);
  EXPECT_GT(err[1], err[2]);
  // Bounded, not just monotone (the reference's own noise is about 2 % of the mean).
  EXPECT_LT(err[2] / mean, 0.10) << "relative RMSE at a = 0.2";
}

TEST(IrradianceCache, InvalidSettingsNameTheSetting) {
  auto error_of = [](const std::string& ptr, const Json& v) -> std::string {
    try {
      Settings s(all_settings(), "job.json");
      s.set(ptr, v, "job.json");
      ic_params(s);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of("/ic/a", 0).find("/ic/a"), std::string::npos);
  EXPECT_NE(error_of("/ic/a", -0.1).find("/ic/a"), std::string::npos);
  EXPECT_NE(error_of("/ic/hemisphere_m", 1).find("/ic/hemisphere_m"), std::string::npos);
  EXPECT_NE(error_of("/ic/hemisphere_n", 1).find("/ic/hemisphere_n"), std::string::npos);
  EXPECT_NE(error_of("/ic/min_radius_px", 50).find("/ic/min_radius_px: radius clamps inverted"),
            std::string::npos);
  EXPECT_NE(error_of("/ic/gather", "grid").find("/ic/gather"), std::string::npos);
  EXPECT_EQ(error_of("/ic/a", 0.3), "");
}

namespace {
// One lit floor and a wall meeting in a corner, a point light; the camera looks at the corner.
struct HardScene {
  TestJob* job = nullptr;
  std::unique_ptr<TestJob> holder;
  std::unique_ptr<IrradianceCacheIntegrator> ic;
  std::unique_ptr<Session> session;
  FrameContext ctx;
  explicit HardScene(const std::string& name, bool dark = false, bool lonely = false) {
    std::string dir = temp_dir(name);
    GltfBuilder b;
    int m = b.lambert(0.6f);
    if (lonely) {
      b.node({{"mesh", b.quad_y(1, 0, m)}});  // one quad under an empty sky
    } else {
      b.node({{"mesh", b.mesh({-2, 0, -2, -2, 0, 2, 2, 0, 2, 2, 0, -2}, {0, 1, 2, 0, 2, 3}, m)}});
      b.node({{"mesh", b.mesh({-2, 0, -2, 2, 0, -2, 2, 3, -2, -2, 3, -2}, {0, 1, 2, 0, 2, 3}, m)}});
    }
    b.camera({0, 1, 3});
    b.light({{"type", "point"}, {"intensity", dark ? 0.0 : 2000.0}}, {0, 2, 0});
    b.write(dir);
    std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                         {"resolution", {16, 12}},
                                         {"integrator", "ic"},
                                         {"ic", {{"hemisphere_m", 16}, {"hemisphere_n", 16}}}});
    holder = std::make_unique<TestJob>(s, std::vector<std::pair<std::string, Json>>{});
    job = holder.get();
    ic = std::make_unique<IrradianceCacheIntegrator>(ic_params(job->settings));
    session = std::make_unique<Session>(job->scene, job->job, job->settings);
    ctx = session->frame(0);
  }
  IrradianceRecord at(const V3f& p, const V3f& n, float footprint = 0.01f) {
    uint64_t rays = 0;
    return ic->compute_record(ctx, p, n, n, footprint, 99, rays);
  }
};
bool finite(const IrradianceRecord& r) {
  bool ok = std::isfinite(r.R) && std::isfinite(r.E.x + r.E.y + r.E.z);
  for (int c = 0; c < 3; ++c) ok = ok && is_finite(r.grad_p[c]) && is_finite(r.grad_r[c]);
  return ok;
}
}  // namespace

TEST(IrradianceCacheHardCases, CornerRadiusIsClampedNotZero) {
  HardScene s("ic_corner");
  IrradianceRecord r =
      s.at(V3f(0, 0, -2 + 1e-4f), V3f(0, 1, 0));  // on the floor, touching the wall
  EXPECT_TRUE(finite(r));
  float R_min = 1.5f * 0.01f / 0.2f;  // min_radius_px * footprint / a
  EXPECT_FLOAT_EQ(r.R, R_min);
  EXPECT_GT(r.E.x, 0.f);
}

TEST(IrradianceCacheHardCases, ARecordOnASeamSeesTheFloorBelowIt) {
  // On the wall, exactly on the floor's plane: a gather from the point itself
  // sent its downward rays along the floor's plane and under it (a third of
  // the neighbours' E on cube_in_a_box). From a step toward the eye they hit it.
  HardScene s("ic_seam");
  IrradianceRecord seam = s.at(V3f(0.3f, 0, -2), V3f(0, 0, 1));
  IrradianceRecord above = s.at(V3f(0.3f, 0.01f, -2), V3f(0, 0, 1));
  ASSERT_GT(above.E.x, 0.f);
  EXPECT_NEAR(seam.E.x / above.E.x, 1.0, 0.1) << seam.E.x << " against " << above.E.x;
}

TEST(IrradianceCacheHardCases, UnlitRecordsHaveNoNan) {
  HardScene s("ic_dark", true);
  IrradianceRecord r = s.at(V3f(0, 0, 0), V3f(0, 1, 0));
  EXPECT_TRUE(finite(r));
  EXPECT_EQ(r.E, Color(0));
  EXPECT_GT(r.R, 0.f);
  // A whole dark frame: every pixel finite and black, no holes.
  s.ic->prepare_frame(s.ctx);
  Film f(16, 12);
  FrameStats st;
  s.ic->render_frame(s.ctx, f, st, [](double) {});
  EXPECT_EQ(f.find_non_finite(), "");
  for (const Color& c : f.beauty) EXPECT_EQ(c, Color(0));
  EXPECT_EQ(stat(st, "holes"), 0);
}

TEST(IrradianceCacheHardCases, BackgroundOnlyHemisphere) {
  HardScene s("ic_lonely", false, true);
  IrradianceRecord r = s.at(V3f(0, 0, 0), V3f(0, 1, 0));
  EXPECT_TRUE(finite(r));
  EXPECT_EQ(r.E, Color(0));
  EXPECT_FLOAT_EQ(r.R, 20.f * 0.01f / 0.2f);  // harmonic distance infinite: the largest radius
}

TEST(IrradianceCacheHardCases, ThinPlateSidesDoNotShareRecords) {
  HardScene s("ic_thin");
  IrradianceRecord top = s.at(V3f(0.5f, 0, 0.5f), V3f(0, 1, 0));
  float w;
  EXPECT_TRUE(record_weight(top, V3f(0.5f, 0, 0.5f), V3f(0, 1, 0), 0.2f, w));
  EXPECT_FALSE(record_weight(top, V3f(0.5f, 0, 0.5f), V3f(0, -1, 0), 0.2f, w));  // the underside
  EXPECT_FALSE(record_weight(top, V3f(0.5f, -0.001f, 0.5f), V3f(0, -1, 0), 1.f,
                             w));  // e >= sqrt(2) > any usable a
}

TEST(IrradianceCache, SamplesOnSliversNoPixelCentreSeesGetIndirectLight) {
  // cube_in_a_box's top row: half of pixel (31, 0) sees the ceiling's front
  // edge, half sees nothing, and no pixel centre lands on that edge, so no
  // record's sphere reaches it. Those samples now take the records within
  // twice a (widened_samples); before, their indirect light was 0. Every
  // pixel that sees the white ceiling, walls or floor is lit indirectly.
  auto sets = small_ic(0.1f);
  sets.push_back({"/resolution", Json::array({96, 72})});
  sets.push_back({"/frames/start", 47});
  sets.push_back({"/frames/end", 47});
  TestJob j(kCube, sets);
  FrameStats st;
  Film f = j.render(&st);
  EXPECT_GT(stat(st, "widened_samples"), 0);
  EXPECT_EQ(stat(st, "uncovered_samples"), 0);
  int unlit = 0;
  for (size_t i = 0; i < f.pixel_count(); ++i)
    if (f.albedo[i].x > 0.05f && f.indirect[i].x <= 0.f) ++unlit;
  // The lamp (kd 0) has no albedo.
  EXPECT_EQ(unlit, 0);
  size_t edge = size_t(31);  // pixel (31, 0)
  EXPECT_GT(f.indirect[edge].x, 0.02f);
}

TEST(IrradianceCache, StatsReachTheExrMetadata) {
  std::string dir = temp_dir("ic_meta");
  std::string cmd =
      std::string(TRC_BINARY) + " render " + kCube +
      " --integrator ic --frames 5-5 --resolution 32x24 --spp 1 --set /ic/hemisphere_m=16"
      " --set /ic/hemisphere_n=16 --set /ic/debug_records=true --gather splat --no-preview "
      "--output " +
      dir + "/f.####.exr > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  ImageData img = read_image(dir + "/f.0005.exr");
  EXPECT_EQ(img.attributes["trc/integrator"], "ic");
  EXPECT_GT(std::stod(img.attributes["trc/records_created"]), 0);
  EXPECT_GT(std::stod(img.attributes["trc/record_rays"]), 0);
  for (const char* k : {"trc/gbuffer_seconds", "trc/record_seconds", "trc/gather_seconds",
                        "trc/shade_seconds", "trc/resolve_seconds", "trc/adaptive_samples"})
    EXPECT_TRUE(img.attributes.count(k)) << k;
  EXPECT_GE(img.channel("records.R"), 0);
}
