// The path tracer against closed forms: a white furnace, a point light and a
// directional light over a Lambert plane, a square area light (MIS), and the
// same pixels on 1 thread or 2.
#include <gtest/gtest.h>

#include <cmath>

#include "gltf_builder.h"
#include "integrators/path.h"
#include "integrators/registry.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;
using namespace trc::test;

namespace {

struct Rendered {
  Film film;
  double mean_beauty, stderr_beauty, mean_direct, mean_indirect;
};

struct Fixture {
  Settings settings;
  Job job;
  Scene scene;
  Fixture(const std::string& settings_file, const std::vector<std::pair<std::string, Json>>& sets)
      : settings(Settings::load(all_settings(), settings_file)), job(), scene() {
    for (auto& [k, v] : sets) settings.set(k, v, "test");
    job = Job::from(settings);
    scene = load_gltf(job.scene);
  }
};

Rendered render(Fixture& f, int threads = 0) {
  ThreadLimit limit(threads);
  PathIntegrator pt(path_params(f.settings));
  Session session(f.scene, f.job, f.settings);
  FrameContext ctx = session.frame(f.job.frame_start);
  FrameStats stats;
  Film film = session.render(pt, ctx, stats);
  double s = 0, s2 = 0, d = 0, ind = 0;
  for (size_t i = 0; i < film.pixel_count(); ++i) {
    double b = film.beauty[i].x;
    s += b;
    s2 += b * b;
    d += film.direct[i].x;
    ind += film.indirect[i].x;
  }
  double n = double(film.pixel_count());
  double var = std::max(0.0, s2 / n - (s / n) * (s / n));
  return {std::move(film), s / n, std::sqrt(var / n), d / n, ind / n};
}

std::string plane_scene(const std::string& name, const Json& light,
                        const std::vector<float>& light_pos,
                        const std::vector<float>& light_rot = {0, 0, 0, 1}) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(10, 0, m)}});
  // Looking straight down from y = 3.
  b.camera({0, 3, 0}, 0.8f, {-0.70710678f, 0, 0, 0.70710678f});
  b.light(light, light_pos, light_rot);
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"},
                              {"resolution", {48, 48}},
                              {"spp", 4},
                              {"path", {{"max_bounces", 0}}}});
}

// Where the center ray of pixel (x, y) meets the plane y = 0.
V3f plane_point(const Camera& cam, int x, int y) {
  Ray r = cam.generate(float(x) + 0.5f, float(y) + 0.5f);
  return r.o + r.d * (-r.o.y / r.d.y);
}

}  // namespace

TEST(PathTracer, WhiteFurnace) {
  // Closed box, albedo 0.5, emission 1: L = Le / (1 - rho) = 2, of which
  // direct = Le + rho Le = 1.5 and indirect = 0.5.
  Fixture f(std::string(TRC_SOURCE_DIR) + "/scenes/furnace/furnace.trc.json", {});
  Rendered r = render(f);
  // Truncation at 64 bounces leaves rho^66 / (1 - rho): negligible.
  EXPECT_NEAR(r.mean_beauty, 2.0, 5 * r.stderr_beauty + 1e-3) << "stderr " << r.stderr_beauty;
  EXPECT_NEAR(r.mean_direct, 1.5, 0.02);
  EXPECT_NEAR(r.mean_indirect, 0.5, 0.02);
  EXPECT_LT(r.stderr_beauty, 0.01);  // the bound above is tight enough to catch a 1% bias
}

TEST(PathTracer, FurnaceWithBouncesTruncatesAsExpected) {
  // max_bounces = 1, no roulette: Le (1 + rho + rho^2) exactly in expectation.
  Fixture f(std::string(TRC_SOURCE_DIR) + "/scenes/furnace/furnace.trc.json",
            {{"/path/max_bounces", 1}, {"/path/rr_start", 100}});
  Rendered r = render(f);
  EXPECT_NEAR(r.mean_beauty, 1.75, 5 * r.stderr_beauty + 1e-3);
  EXPECT_NEAR(r.mean_indirect, 0.25, 5 * r.stderr_beauty + 1e-3);
}

TEST(PathTracer, PointLightOverLambertPlane) {
  // I = 683 cd = 1 W/sr: L = kd/pi * I cos / d^2, evaluated at the very pixel
  // positions the sampler chose, so the only slack is float rounding.
  const V3f light(0.3f, 1, -0.2f);
  std::string s = plane_scene("point_plane", {{"type", "point"}, {"intensity", 683.0}},
                              {light.x, light.y, light.z});
  Fixture f(s, {});
  Rendered r = render(f);
  Session session(f.scene, f.job, f.settings);
  Camera cam = session.frame(0).camera;
  double worst = 0;
  for (int y = 0; y < 48; y += 3)
    for (int x = 0; x < 48; x += 3) {
      size_t pix = r.film.index(x, y);
      double expected = 0;
      const int spp = 4;  // plane_scene's /spp
      for (int k = 0; k < spp; ++k) {
        Sampler smp = camera_sampler(path_params(f.settings), 0, pix, k);
        float jx = smp.next(), jy = smp.next();
        Ray ray = cam.generate(float(x) + jx, float(y) + jy);
        V3f p = ray.o + ray.d * (-ray.o.y / ray.d.y);
        V3f d = light - p;
        expected += 0.5 / M_PI * (d.y / d.length()) / d.length2() / spp;
      }
      worst = std::max(worst, std::abs(r.film.direct[pix].x / expected - 1));
      EXPECT_TRUE(is_black(r.film.indirect[pix]));
    }
  EXPECT_LT(worst, 1e-3);
}

TEST(PathTracer, DirectionalAndSpotLights) {
  // Directional: 1366 lux = 2 W/m^2 at 60 degrees from the normal: L = kd/pi * 2 * cos(60).
  // Node rotation: -Z turned 60 degrees down from the horizon... about the z axis.
  float a = float(M_PI / 3);  // angle from the normal
  // Light direction (travel) = (sin a, -cos a, 0): rotate -Z by quaternion mapping.
  V3f dir(std::sin(a), -std::cos(a), 0);
  Imath::Quatf q;
  q.setRotation(V3f(0, 0, -1), dir);
  std::string s = plane_scene("dir_plane", {{"type", "directional"}, {"intensity", 1366.0}},
                              {0, 5, 0}, {q.v.x, q.v.y, q.v.z, q.r});
  Fixture f(s, {});
  Rendered r = render(f);
  double expected = 0.5 / M_PI * 2.0 * std::cos(a);
  for (size_t i = 0; i < r.film.pixel_count(); i += 37)
    EXPECT_NEAR(r.film.direct[i].x, expected, 1e-3 * expected);

  // Spot straight down from height 2, 683 cd, cones 0.3 / 0.6 rad: inside the inner cone
  // it is a point light; outside the outer cone, dark.
  Imath::Quatf down;
  down.setRotation(V3f(0, 0, -1), V3f(0, -1, 0));
  std::string s2 = plane_scene("spot_plane",
                               {{"type", "spot"},
                                {"intensity", 683.0},
                                {"spot", {{"innerConeAngle", 0.3}, {"outerConeAngle", 0.6}}}},
                               {0, 2, 0}, {down.v.x, down.v.y, down.v.z, down.r});
  Fixture g(s2, {});
  Rendered rs = render(g);
  Session session(g.scene, g.job, g.settings);
  Camera cam = session.frame(0).camera;
  int inside = 0, outside = 0;
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) {
      V3f p = plane_point(cam, x, y);
      float ang = std::atan2(std::sqrt(p.x * p.x + p.z * p.z), 2.f);
      double got = rs.film.direct[rs.film.index(x, y)].x;
      if (ang < 0.25f) {
        V3f d = V3f(0, 2, 0) - p;
        double expected = 0.5 / M_PI * (d.y / d.length()) / d.length2();
        EXPECT_NEAR(got, expected, 0.01 * expected);
        ++inside;
      } else if (ang > 0.65f) {
        EXPECT_EQ(got, 0.0);
        ++outside;
      }
    }
  EXPECT_GT(inside, 20);
  EXPECT_GT(outside, 20);
}

TEST(PathTracer, SquareAreaLightMatchesFormFactor) {
  // Square emitter of half-size a at height h above the plane, radiance Le, facing down.
  // Irradiance below its center: E = 4 Le X / sqrt(1 + X^2) atan(X / sqrt(1 + X^2)), X = a / h.
  const float a = 0.5f, h = 1.f, le = 10.f;
  std::string dir = temp_dir("area_plane");
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(10, 0, m)}});
  int lamp = b.material(
      {{"emissiveFactor", {1, 1, 1}},
       {"extras", {{"trc", {{"kd", {0, 0, 0}}}}}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", le}}}}}});
  b.node({{"mesh", b.quad_y(a, h, lamp, true)}});
  b.camera({0, 0.5f, 3});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"}, {"path", {{"max_bounces", 0}}}});
  Fixture f(s, {});
  PathIntegrator pt(path_params(f.settings));
  Session session(f.scene, f.job, f.settings);
  FrameContext ctx = session.frame(0);
  Ray r;
  r.o = V3f(0, 0.5f, 3);
  r.d = (V3f(0, 0, 0) - r.o).normalized();
  const int n = 40000;
  double sum = 0, sum2 = 0;
  uint64_t rays = 0;
  for (int i = 0; i < n; ++i) {
    Sampler sampler(0, 0, 0, uint32_t(i));
    sampler.set_dimension(2);
    PathSample ps = pt.trace(ctx, r, sampler, rays);
    sum += ps.direct.x;
    sum2 += double(ps.direct.x) * ps.direct.x;
  }
  double mean = sum / n, se = std::sqrt(std::max(0.0, sum2 / n - mean * mean) / n);
  double X = a / h, s1 = X / std::sqrt(1 + X * X);
  double expected = 0.5 / M_PI * 4 * le * s1 * std::atan(s1);
  EXPECT_NEAR(mean, expected, 5 * se + 1e-4) << "se " << se;
  EXPECT_LT(se, 0.005 * expected);
}

TEST(PathTracer, CameraRaysAsPacketsGiveTheSamePixels) {
  // A pixel's camera rays go to Embree as 16-wide packets (/path/packets):
  // 21 samples a pixel (a packet and a part one), the same bits as one ray
  // at a time on cube_in_a_box's moving cube.
  std::vector<std::pair<std::string, Json>> sets = {{"/resolution", Json::array({40, 30})},
                                                    {"/spp", 21},
                                                    {"/frames/start", 37},
                                                    {"/frames/end", 37}};
  const std::string file =
      std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
  Fixture packets(file, sets);
  sets.push_back({"/path/packets", false});
  Fixture single(file, sets);
  Rendered a = render(packets), b = render(single);
  for (size_t i = 0; i < a.film.pixel_count(); ++i) {
    ASSERT_EQ(a.film.beauty[i], b.film.beauty[i]) << "pixel " << i;
    ASSERT_EQ(a.film.depth[i], b.film.depth[i]) << "pixel " << i;
  }
  EXPECT_GT(a.mean_beauty, 0.01);
}

TEST(PathTracer, SamePixelsOnOneOrTwoThreads) {
  Fixture f(std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json",
            {{"/resolution", Json::array({40, 30})},
             {"/spp", 4},
             {"/frames/start", 37},
             {"/frames/end", 37}});
  Rendered one = render(f, 1), two = render(f, 2);
  ASSERT_EQ(one.film.pixel_count(), two.film.pixel_count());
  for (size_t i = 0; i < one.film.pixel_count(); ++i) {
    ASSERT_EQ(one.film.beauty[i], two.film.beauty[i]) << "pixel " << i;
    ASSERT_EQ(one.film.indirect[i], two.film.indirect[i]) << "pixel " << i;
  }
  EXPECT_GT(one.mean_beauty, 0.01);
}
