// Direct light's point on an emitter by solid angle (/lights/sampling
// "solid_angle", renderer/core/spherical_triangle.h). Tested: the solid
// angle of known triangles; the sampled directions are uniform over the
// triangle's solid angle (chi-square over sub-triangles, near, far and
// grazing) and all meet it; on a floor beside a low lamp, the same mean as
// sampling by area with less noise, with MIS and without, on one thread or
// two; a far lamp keeps the area samples bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gltf_builder.h"
#include "renderer/core/sampler.h"
#include "renderer/core/spherical_triangle.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::mean_luminance;
using test::rmse_luminance;
using test::temp_dir;
using test::TestJob;
using test::write_settings;

TEST(SphericalTriangle, SolidAngleOfKnownTriangles) {
  // An octant: a quarter of a hemisphere, pi / 2, wherever the vertices lie on their rays.
  V3f o(0.3f, -1.f, 2.f);
  EXPECT_NEAR(
      spherical_triangle_solid_angle(o, o + V3f(1, 0, 0), o + V3f(0, 1, 0), o + V3f(0, 0, 1)),
      kPi / 2, 1e-6);
  EXPECT_NEAR(
      spherical_triangle_solid_angle(o, o + V3f(5, 0, 0), o + V3f(0, 0.1f, 0), o + V3f(0, 0, 2)),
      kPi / 2, 1e-6);
  // The octahedron's eight faces fill the sphere about any point inside it.
  V3f p(0.1f, 0.2f, -0.15f);
  double total = 0;
  for (float sx : {-1.f, 1.f})
    for (float sy : {-1.f, 1.f})
      for (float sz : {-1.f, 1.f})
        total += spherical_triangle_solid_angle(p, V3f(sx, 0, 0), V3f(0, sy, 0), V3f(0, 0, sz));
  EXPECT_NEAR(total, 4 * kPi, 1e-4);
  // A small far triangle: its area times its cosine over the distance squared.
  V3f a(0, 0, 10), b(0.01f, 0, 10), c(0, 0.01f, 10.f);
  EXPECT_NEAR(spherical_triangle_solid_angle(V3f(0), a, b, c) / (0.5e-4 / 100), 1.0, 1e-3);
  // A point on the triangle's plane, or on a vertex, sees none of it.
  EXPECT_EQ(spherical_triangle_solid_angle(V3f(3, 3, 10), a, b, c), 0.f);
  EXPECT_EQ(spherical_triangle_solid_angle(a, a, b, c), 0.f);
}

TEST(SphericalTriangle, DirectionsAreUniformOverItsSolidAngle) {
  // Triangle (v0, v0 + e1, v0 + e2) cut into n^2 sub-triangles; a direction's
  // cell from where it meets the plane. Expected counts: each cell's solid angle.
  const V3f v0(-0.5f, 0.f, -0.3f), e1(1.2f, 0.f, 0.1f), e2(0.2f, 0.f, 0.9f);
  const int n = 8;
  struct View {
    V3f p;
    const char* what;
  };
  for (const View& view : {View{V3f(0.1f, 0.05f, 0.2f), "just above it (near 2 pi)"},
                           View{V3f(0.2f, 1.f, 0.1f), "above it"},
                           View{V3f(2.5f, 0.15f, 0.3f), "grazing, from beside it"},
                           View{V3f(-0.4f, -0.3f, 0.0f), "below, near a corner"},
                           View{V3f(0.3f, 20.f, 0.2f), "far (about 1e-3 sr)"}}) {
    float omega = spherical_triangle_solid_angle(view.p, v0, v0 + e1, v0 + e2);
    ASSERT_GT(omega, kMinSphericalSolidAngle) << view.what;
    ASSERT_LT(omega, kMaxSphericalSolidAngle) << view.what;
    auto corner = [&](int i, int j) { return v0 + (float(i) / n) * e1 + (float(j) / n) * e2; };
    std::vector<double> expected, count(size_t(2 * n * n), 0);
    std::vector<int> cell_of(size_t(2 * n * n), -1);
    double sum = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; i + j < n; ++j) {
        cell_of[size_t(2 * (i * n + j))] = int(expected.size());
        expected.push_back(spherical_triangle_solid_angle(view.p, corner(i, j), corner(i + 1, j),
                                                          corner(i, j + 1)));
        if (i + j + 1 < n) {
          cell_of[size_t(2 * (i * n + j) + 1)] = int(expected.size());
          expected.push_back(spherical_triangle_solid_angle(
              view.p, corner(i + 1, j), corner(i + 1, j + 1), corner(i, j + 1)));
        }
      }
    for (double e : expected) sum += e;
    EXPECT_NEAR(sum / omega, 1.0, 1e-4) << view.what;
    ASSERT_EQ(expected.size(), size_t(n * n));
    const int draws = 200000;
    std::vector<double> hits(expected.size(), 0);
    Sampler s(3);
    V3f normal = e1.cross(e2).normalized();
    for (int k = 0; k < draws; ++k) {
      float u1 = s.next(), u2 = s.next();
      V3f w = sample_spherical_triangle(view.p, v0, v0 + e1, v0 + e2, omega, u1, u2);
      ASSERT_NEAR(w.length(), 1.f, 1e-5f);
      // Where w meets the plane, in the triangle's (e1, e2) coordinates.
      float t = (v0 - view.p).dot(normal) / w.dot(normal);
      ASSERT_GT(t, 0.f) << view.what;
      V3f q = view.p + t * w - v0;
      // Solve q = b1 e1 + b2 e2 in the plane (least squares, exact here).
      float a11 = e1.dot(e1), a12 = e1.dot(e2), a22 = e2.dot(e2);
      float r1 = q.dot(e1), r2 = q.dot(e2), det = a11 * a22 - a12 * a12;
      float b1 = (r1 * a22 - r2 * a12) / det, b2 = (r2 * a11 - r1 * a12) / det;
      ASSERT_GT(b1, -1e-3f) << view.what;
      ASSERT_GT(b2, -1e-3f) << view.what;
      ASSERT_LT(b1 + b2, 1.f + 1e-3f) << view.what;
      float x = std::clamp(b1, 0.f, 0x1.fffffep-1f) * n,
            y = std::clamp(b2, 0.f, 0x1.fffffep-1f) * n;
      int i = int(x), j = int(y);
      if (i + j >= n) {  // rounding over the far edge
        if (i > j)
          --i;
        else
          --j;
      }
      bool upper = (x - float(i)) + (y - float(j)) > 1.f && i + j + 1 < n;
      hits[size_t(cell_of[size_t(2 * (i * n + j) + (upper ? 1 : 0))])] += 1;
    }
    double chi2 = 0;
    for (size_t c = 0; c < expected.size(); ++c) {
      double e = draws * expected[c] / sum;
      chi2 += (hits[c] - e) * (hits[c] - e) / e;
    }
    double dof = double(expected.size()) - 1;
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2 * dof)) << view.what;
  }
}

// A floor beside a low, wide lamp facing down: the floor near the lamp sees
// it close and at grazing angles, where sampling by area puts most samples
// on the far part and few on the near edge that gives most of the light.
std::string low_lamp_scene(const std::string& dir, float lamp_height, float camera_height = 3.f,
                           bool two_sided_up = false) {
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(2.5f, 0, b.lambert(0.5f))}});
  if (two_sided_up) {
    // Facing up, two-sided: the floor sees its back, which emits too.
    int m = b.material(
        {{"doubleSided", true},
         {"extras", {{"trc", {{"kd", {0, 0, 0}}}}}},
         {"emissiveFactor", {1, 1, 1}},
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 10.f}}}}}});
    b.node({{"mesh", b.quad_y(0.5f, lamp_height, m)}});
  } else {
    b.node({{"mesh", b.quad_y(0.5f, lamp_height, b.lambert(0.f, 10.f), true)}});
  }
  b.camera({0.0f, camera_height, 0.0f}, 1.0f, {-0.7071068f, 0, 0, 0.7071068f});  // straight down
  b.write(dir, "low_lamp");
  return write_settings(dir,
                        {{"scene", "low_lamp.gltf"},
                         {"resolution", {24, 24}},
                         {"spp", 8},
                         {"path", {{"max_bounces", 0}}}},
                        "low_lamp.json");
}

TEST(SolidAngleSampling, SameMeanLessNoiseThanAreaSamplingNearALamp) {
  std::string file = low_lamp_scene(temp_dir("solid_angle_low_lamp"), 0.25f);
  Film ref = TestJob(file, {{"/lights/sampling", "area"}, {"/spp", 4096}}).render();
  for (const char* integ : {"path", "ic"}) {
    Film sa = TestJob(file, {{"/integrator", integ}}).render();
    Film area = TestJob(file, {{"/integrator", integ}, {"/lights/sampling", "area"}}).render();
    Film sa_long = TestJob(file, {{"/integrator", integ}, {"/spp", 512}}).render();
    // The same light: `path` weighs its BSDF samples that meet the lamp
    // against the light samples' solid-angle pdf (MIS), `ic` takes light samples alone.
    EXPECT_NEAR(mean_luminance(sa_long) / mean_luminance(ref), 1.0, 0.005) << integ;
    double rs = rmse_luminance(sa, ref), ra = rmse_luminance(area, ref);
    std::printf("%s: RMSE by solid angle %.5f, by area %.5f\n", integ, rs, ra);
    EXPECT_LT(rs, 0.7 * ra) << integ;
    Film one = TestJob(file, {{"/integrator", integ}}).render(nullptr, 1);
    for (size_t i = 0; i < one.pixel_count(); ++i) ASSERT_EQ(one.beauty[i], sa.beauty[i]);
  }
}

TEST(SolidAngleSampling, ATwoSidedLampSeenFromBehindSameMean) {
  // The floor sees the lamp's back: sampled by solid angle from either side.
  std::string file = low_lamp_scene(temp_dir("solid_angle_two_sided"), 0.25f, 3.f, true);
  Film ref = TestJob(file, {{"/lights/sampling", "area"}, {"/spp", 4096}}).render();
  Film sa = TestJob(file, {{"/spp", 512}}).render();
  EXPECT_GT(mean_luminance(ref), 0.01);
  EXPECT_NEAR(mean_luminance(sa) / mean_luminance(ref), 1.0, 0.005);
  Film sa8 = TestJob(file, {}).render(),
       area8 = TestJob(file, {{"/lights/sampling", "area"}}).render();
  EXPECT_LT(rmse_luminance(sa8, ref), 0.7 * rmse_luminance(area8, ref));
}

TEST(SolidAngleSampling, AFarLampKeepsTheAreaSamples) {
  // Far from the lamp against its size, every point samples it by area.
  std::string file = low_lamp_scene(temp_dir("solid_angle_far_lamp"), 2.8f, 2.f);
  TestJob defaults(file, {});
  EXPECT_EQ(defaults.job.light_sampling, "solid_angle");
  Film f = defaults.render();
  Film a = TestJob(file, {{"/lights/sampling", "area"}}).render();
  double sum = 0;
  for (size_t i = 0; i < f.pixel_count(); ++i) {
    ASSERT_EQ(f.beauty[i], a.beauty[i]) << i;
    sum += luminance(f.beauty[i]);
  }
  EXPECT_GT(sum, 0.0);
}

}  // namespace
}  // namespace trc

namespace trc {
namespace {

// A glossy floor and wall under two lamps, one of them moving and half
// hidden by a board, with a uniform sky beyond (seen where the floor's BSDF rays pass
// the board's edge): a BSDF ray that can only gather emission meets the
// emitters' own scene and then one shadow ray (/lights/emitter_scene), and
// must give what a closest hit in the whole scene gives, bit for bit: for
// the path tracer's last bounce, the caches' camera samples and trc's kept
// glossy hits (the BSDF half of their direct light).
TEST(EmitterScene, GivesTheSamePixelsAsAClosestHit) {
  // Lit by the lamps and the sky, then by the sky alone (no emitter: the
  // last BSDF ray is one shadow ray toward the sky).
  for (bool lamps : {true, false}) {
    std::string dir = temp_dir(lamps ? "emitter_scene" : "emitter_scene_sky");
    GltfBuilder b;
    int floor = b.material(
        {{"extras",
          {{"trc", {{"kd", {0.4, 0.4, 0.4}}, {"ks", {0.3, 0.3, 0.3}}, {"exponent", 20}}}}}});
    int grey = b.lambert(0.6f), lamp = b.lambert(0.f, 6.f);
    b.node({{"mesh", b.quad_y(3, 0, floor)}});
    b.node({{"mesh", b.quad_y(0.6f, 1.2f, grey)}, {"translation", {0.5f, 0, 0}}});  // the board
    // A glossy wall (x = -2, facing +x) that the floor's records see: kept glossy hits.
    b.node({{"mesh",
             b.mesh({-2, 0, -3, -2, 2.5f, -3, -2, 2.5f, 3, -2, 0, 3}, {0, 2, 1, 0, 3, 2}, floor)}});
    if (lamps) {
      b.node({{"mesh", b.quad_y(0.4f, 0, lamp, true)}, {"translation", {0, 2, 0}}});
      int moving =
          b.node({{"mesh", b.quad_y(0.3f, 0, lamp, true)}, {"translation", {-1.5f, 1.5f, 0}}});
      b.animate_translation(moving, {0, 1}, {-1.5f, 1.5f, 0, 1.5f, 1.5f, 0});
    }
    b.camera({0, 2.5f, 4.5f}, 0.9f, {-0.2588f, 0, 0, 0.9659f});  // 30 degrees down
    b.write(dir);
    std::string file =
        write_settings(dir, {{"scene", "scene.gltf"},
                             {"resolution", {32, 24}},
                             {"spp", 8},
                             {"frames", {{"start", 5}, {"end", 6}}},
                             {"fps", 10},
                             {"environment", {{"kind", "uniform"}, {"visible", false}}}});
    struct Case {
      std::string integrator;
      int bounces;
    };
    for (const Case& c : {Case{"path", 1}, Case{"path", 4}, Case{"ic", 2}, Case{"trc", 2}}) {
      std::vector<std::pair<std::string, Json>> sets = {{"/integrator", c.integrator},
                                                        {"/path/max_bounces", c.bounces},
                                                        {"/ic/hemisphere_m", 12},
                                                        {"/ic/hemisphere_n", 12}};
      // Two frames: the moving lamp's update, and trc's records kept across them.
      TestJob on(file, sets);
      sets.push_back({"/lights/emitter_scene", false});
      TestJob off(file, sets);
      std::vector<Film> with_all = on.render_all(*create_integrator(on.settings));
      std::vector<Film> without_all = off.render_all(*create_integrator(off.settings));
      ASSERT_EQ(with_all.size(), 2u);
      std::string what = c.integrator + " " + std::to_string(c.bounces) + (lamps ? "" : " sky");
      for (size_t f = 0; f < with_all.size(); ++f)
        for (size_t i = 0; i < with_all[f].pixel_count(); ++i) {
          ASSERT_EQ(with_all[f].beauty[i], without_all[f].beauty[i]) << what << " pixel " << i;
          ASSERT_EQ(with_all[f].indirect[i], without_all[f].indirect[i]) << what << " pixel " << i;
        }
      EXPECT_GT(mean_luminance(with_all[0]), 0.05) << what;
      FrameStats with_stats, without_stats;  // render_all keeps no stats: the first frame again
      on.render(&with_stats);
      off.render(&without_stats);
      // With lamps the rays differ (an emitter traversal, and a shadow ray
      // only where it met one); under the sky alone a shadow ray replaces
      // each closest hit one for one.
      if (lamps) {
        EXPECT_NE(with_stats.rays, without_stats.rays) << what;
      } else {
        EXPECT_EQ(with_stats.rays, without_stats.rays) << what;
      }
    }
  }
}
}  // namespace
}  // namespace trc
