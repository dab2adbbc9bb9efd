// The environment (issue 15): the uniform sky that lights a scene without
// lights, the equirectangular map and its importance sampling, escaped
// gather rays in the caches and their reprojection, and the default camera
// of a file without one.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "cache/reprojection.h"
#include "gltf_builder.h"
#include "renderer/film/image_io.h"
#include "renderer/render/camera.h"
#include "renderer/render/environment.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::temp_dir;
using test::TestJob;
using test::write_settings;

// A faceted UV sphere (no NORMAL: shading normal = true normal), so every
// point sees the whole sky above it and nothing else.
int faceted_sphere(GltfBuilder& b, float r, int seg, int rings, int material) {
  std::vector<float> p;
  std::vector<uint32_t> idx;
  for (int i = 0; i <= rings; ++i) {
    float th = kPi * float(i) / float(rings);
    for (int j = 0; j < seg; ++j) {
      float ph = 2 * kPi * float(j) / float(seg);
      p.insert(p.end(), {r * std::sin(th) * std::cos(ph), r * std::cos(th),
                         r * std::sin(th) * std::sin(ph)});
    }
  }
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < seg; ++j) {
      uint32_t a = uint32_t(i * seg + j), b2 = uint32_t(i * seg + (j + 1) % seg);
      uint32_t c = a + uint32_t(seg), d = b2 + uint32_t(seg);
      idx.insert(idx.end(), {a, b2, c, b2, d, c});  // outward winding (degenerate ones dropped)
    }
  return b.mesh(p, idx, material);
}

// A sphere of albedo 0.5 in an otherwise empty scene with no light.
std::string sky_sphere_scene(const std::string& name, bool animated) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int m = b.lambert(0.5f);
  int node = b.node({{"mesh", faceted_sphere(b, 1.f, 24, 12, m)}});
  if (animated) b.animate_translation(node, {0, 1}, {0, 0, 0, 0.5f, 0, 0});
  b.camera({0, 0, 4});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"},
                              {"resolution", {24, 24}},
                              {"spp", 4},
                              {"frames", {{"start", 0}, {"end", 3}}},
                              {"fps", 10}});
}

// Pixels wholly on the sphere and wholly on the sky: the first show rho L,
// the second L (visible), with every pixel in between.
void expect_sky_sphere(const Film& f, float L, float tol, const std::string& what) {
  int on = 0, off = 0;
  for (int y = 0; y < f.height; ++y)
    for (int x = 0; x < f.width; ++x) {
      size_t i = f.index(x, y);
      float v = f.beauty[i].x;
      EXPECT_GE(v, 0.5f * L * (1 - tol)) << what << " (" << x << ", " << y << ")";
      EXPECT_LE(v, L * (1 + tol)) << what << " (" << x << ", " << y << ")";
      float dx = float(x) - 11.5f, dy = float(y) - 11.5f;
      if (dx * dx + dy * dy < 9) {  // well inside the sphere's disc
        EXPECT_NEAR(v, 0.5f * L, 0.5f * L * tol) << what << " (" << x << ", " << y << ")";
        ++on;
      }
      if (f.depth[i] == 0.f) {
        EXPECT_EQ(v, L) << what << " background (" << x << ", " << y << ")";
        ++off;
      }
    }
  EXPECT_GT(on, 20);
  EXPECT_GT(off, 100);
}

TEST(Environment, UniformSkyLightsASceneWithoutLightsPathTracer) {
  // A convex diffuse object under a uniform sky L shows rho L: every
  // direction above it escapes. With light and BSDF samples both cosine
  // distributed, each path's estimate is exact.
  std::string s = sky_sphere_scene("env_sky_path", false);
  TestJob j(s, {{"/integrator", "path"}, {"/environment/intensity", 2.0}});
  expect_sky_sphere(j.render(), 2.f, 1e-3f, "path");
}

TEST(Environment, UniformSkyInTheCaches) {
  // ic gathers the sky in its records (escaped rays take its radiance), and
  // the pixel's direct light leaves it out: rho L again, not 0 and not 2 rho L.
  std::string s = sky_sphere_scene("env_sky_ic", false);
  for (const char* integ : {"ic", "trc"}) {
    TestJob j(s, {{"/integrator", integ}});
    Film f = j.render();
    expect_sky_sphere(f, 1.f, 0.02f, integ);
    // The sky reaches the sphere through the records: the indirect AOV.
    EXPECT_NEAR(f.indirect[f.index(12, 12)].x, 0.5f, 0.01f) << integ;
  }
}

TEST(Environment, TemporalRecordsKeepTheSkyAcrossFrames) {
  // trc on a moving sphere: records ride with it and their E(t+1) is
  // reprojected; escaped cells keep the sky's radiance (were 0), so every
  // frame still shows rho L.
  std::string s = sky_sphere_scene("env_sky_trc", true);
  test::Seq q(s, {{"/integrator", "trc"}});
  for (int f = 0; f <= 3; ++f) {
    FrameStats st;
    Film film = q.frame(f, &st);
    if (f > 0) {
      // The sky is unchanged for a riding record: its lives go on (with the
      // sky dropped from the reprojection, tau was huge and every record was made again).
      EXPECT_GT(test::stat(st, "records_reused"), 0) << f;
      EXPECT_EQ(test::stat(st, "records_replaced"), 0) << f;
    }
    // The sphere moved right by up to 0.15: check only its centre pixels.
    for (int y = 10; y < 14; ++y)
      for (int x = 12; x < 15; ++x)
        EXPECT_NEAR(film.beauty[film.index(x, y)].x, 0.5f, 0.01f)
            << "frame " << f << " (" << x << ", " << y << ")";
  }
}

TEST(Environment, HiddenSkyStillLights) {
  std::string s = sky_sphere_scene("env_sky_hidden", false);
  TestJob j(s, {{"/integrator", "path"}, {"/environment/visible", false}});
  Film f = j.render();
  EXPECT_EQ(f.beauty[f.index(0, 0)].x, 0.f);
  EXPECT_NEAR(f.beauty[f.index(12, 12)].x, 0.5f, 1e-3f);
}

TEST(Environment, ReprojectedEscapedCellsCarryTheSky) {
  // A record that saw only sky: E(t+1) by reprojection is pi L (it was 0).
  HemisphereSamples s;
  s.resize(8, 8);
  s.hit_instance.assign(s.dir.size(), -1);
  s.hit_point.assign(s.dir.size(), V3f(0));
  s.direct.assign(s.dir.size(), Color(0));
  for (int j = 0; j < 8; ++j)
    for (int k = 0; k < 8; ++k) {
      s.dir[s.cell(j, k)] = hemisphere_direction(j, k, 8, 8, 0.5f, 0.5f);
      s.L[s.cell(j, k)] = Color(0.7f);
    }
  NextHit none = [](size_t) { return MovedHit(); };
  for (bool moved : {false, true}) {
    Color E = hemisphere_irradiance(reproject(V3f(0), V3f(0, 0, 1), s, none, moved));
    EXPECT_NEAR(E.x, kPi * 0.7f, 1e-5f) << moved;
  }
  // A moved record under a map takes the sky along its cells' new directions.
  Sky sky = [](const V3f& d) { return Color(d.y > 0 ? 2.f : 0.f); };
  HemisphereSamples out = reproject(V3f(0), V3f(0, 1, 0), s, none, true, sky);
  EXPECT_NEAR(hemisphere_irradiance(out).x, 2 * kPi, 1e-4f);
}

TEST(Environment, SkyAndLampTogetherAgreeAcrossIntegrators) {
  // A uniform sky and an emissive lamp over a floor: one light sample picks
  // between them, and the caches' pixels leave the sky to their records. The
  // path tracer and ic must see the same light (MIS weights and pdfs of both
  // branches, with and without the sky).
  std::string dir = temp_dir("env_sky_lamp");
  GltfBuilder b;
  int floor = b.lambert(0.5f), lamp = b.lambert(0.f, 4.f);
  b.node({{"mesh", b.quad_y(2, 0, floor)}});
  b.node({{"mesh", b.quad_y(0.3f, 1, lamp, true)}});
  b.camera({0, 2.5f, 2.5f}, 0.7f, {-0.3826834f, 0, 0, 0.9238795f});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                       {"resolution", {24, 24}},
                                       {"spp", 64},
                                       {"environment", {{"kind", "uniform"}, {"visible", false}}}});
  double mean[2] = {0, 0};
  int k = 0;
  for (const char* integ : {"path", "ic"}) {
    TestJob j(s, {{"/integrator", integ}});
    Film f = j.render();
    for (const Color& c : f.beauty) mean[k] += c.x;
    mean[k++] /= double(f.pixel_count());
  }
  EXPECT_GT(mean[0], 0.1);
  EXPECT_NEAR(mean[1] / mean[0], 1.0, 0.03);
}

TEST(Environment, TracedLobeHitsUnderASkyTakeItOnce) {
  // A glossy floor (ks 0.5, e 20, no diffuse lobe) reflecting a diffuse
  // sphere under a uniform sky, no lamp. ic traces the floor's lobe; where a
  // lobe sample hits the sphere, /ic/lobe_further "records" takes the
  // sphere's light from its records, whose E holds the sky, and its light
  // samples leave the sky out; "path" traces on. The floor's pixels must
  // agree: 0.1794 against 0.1793 (counting the sky at the hit twice made
  // the first 0.1861, 3.8 % brighter).
  std::string dir = temp_dir("env_lobe_sky");
  GltfBuilder b;
  int glossy = b.material(
      {{"extras", {{"trc", {{"kd", {0, 0, 0}}, {"ks", {0.5, 0.5, 0.5}}, {"exponent", 20}}}}}});
  b.node({{"mesh", b.quad_y(8, 0, glossy)}});
  b.node(
      {{"mesh", faceted_sphere(b, 0.6f, 24, 12, b.lambert(0.8f))}, {"translation", {0, 0.8, 0}}});
  b.camera({0, 1.2f, 3.5f}, 0.8f, {-0.1305262f, 0, 0, 0.9914449f});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                       {"resolution", {32, 24}},
                                       {"spp", 32},
                                       {"environment", {{"kind", "uniform"}, {"visible", false}}}});
  double mean[2] = {0, 0};
  double from_records = 0;
  int n = 0;
  for (int k = 0; k < 2; ++k) {
    TestJob j(s, {{"/integrator", "ic"}, {"/ic/lobe_further", k == 0 ? "records" : "path"}});
    FrameStats st;
    Film f = j.render(&st);
    if (k == 0) from_records = test::stat(st, "lobe_samples_from_records");
    n = 0;
    for (size_t i = 0; i < f.pixel_count(); ++i)
      if (f.albedo[i].x > 0.45f && f.albedo[i].x < 0.55f) mean[k] += f.beauty[i].x, ++n;  // floor
    mean[k] /= double(std::max(n, 1));
  }
  std::printf(
      "glossy floor under a sky: %d pixels, mean %.4f from the records, %.4f by paths "
      "(%.0f lobe samples from the records)\n",
      n, mean[0], mean[1], from_records);
  EXPECT_GT(n, 200);
  EXPECT_GT(from_records, 1000);
  EXPECT_NEAR(mean[0] / mean[1], 1.0, 0.015);
}

TEST(Environment, SkippedCellsStayBlackWhenARidingRecordTurns) {
  // A cell the gather skipped below the true surface has no sky behind it:
  // reprojected for a record that moved, it stays 0 (it is not an escaped ray).
  HemisphereSamples s;
  s.resize(2, 2);
  s.hit_instance = {-1, kBelowSurface, -1, kBelowSurface};
  s.hit_point.assign(4, V3f(0));
  s.direct.assign(4, Color(0));
  for (int c = 0; c < 4; ++c)
    s.dir[size_t(c)] = hemisphere_direction(c / 2, c % 2, 2, 2, 0.5f, 0.5f);
  s.L = {Color(0), Color(0), Color(1), Color(0)};  // a black sky cell, then a lit one
  Sky sky = [](const V3f&) { return Color(3.f); };
  NextHit none = [](size_t) { return MovedHit(); };
  HemisphereSamples out = reproject(V3f(0), V3f(0, 1, 0), s, none, true, sky);
  EXPECT_EQ(out.L[0], Color(3.f));  // black sky turned toward a bright part: it takes it
  EXPECT_EQ(out.L[1], Color(0));
  EXPECT_EQ(out.L[2], Color(3.f));
  EXPECT_EQ(out.L[3], Color(0));
}

// A random map with a few bright texels (a sun), for the sampling tests.
std::shared_ptr<const Environment> random_map(int w, int h, float rotation) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  std::vector<Color> t(size_t(w) * size_t(h));
  for (Color& c : t) c = Color(u(rng), u(rng), u(rng)) * (u(rng) < 0.05f ? 50.f : 1.f);
  t[3] = Color(0);  // a black texel is never sampled
  return Environment::map(t, w, h, 1.f, rotation, true, "test map");
}

TEST(Environment, MapDirectionsAndRotation) {
  // u = 1/2 looks along -Z, u = 3/4 along +X, v = 0 straight up.
  std::vector<Color> t(64 * 32, Color(0));
  t[16 * 64 + 48] = Color(5);  // the texel at (u, v) = (0.75, 0.5) + half a texel
  auto e = Environment::map(t, 64, 32, 1.f, 0.f, true, "test");
  V3f px = e->from_uv(0.5f, 0.5f);
  EXPECT_NEAR(px.z, -1.f, 1e-6f);
  V3f up = e->from_uv(0.3f, 0.f);
  EXPECT_NEAR(up.y, 1.f, 1e-6f);
  V3f near_x = e->from_uv(48.5f / 64, 16.5f / 32);
  EXPECT_GT(near_x.x, 0.99f);
  EXPECT_EQ(e->radiance(near_x).x, 5.f);
  // Turned 90 degrees counter-clockwise seen from above: what was at +X is at -Z.
  auto r = Environment::map(t, 64, 32, 1.f, 90.f, true, "test");
  V3f turned(near_x.z, near_x.y, -near_x.x);
  EXPECT_EQ(r->radiance(turned).x, 5.f);
  EXPECT_EQ(r->radiance(near_x).x, 0.f);
  for (float u : {0.1f, 0.37f, 0.8f})
    for (float v : {0.2f, 0.5f, 0.9f}) {
      V2f back = r->to_uv(r->from_uv(u, v));
      EXPECT_NEAR(back.x, u, 1e-5f);
      EXPECT_NEAR(back.y, v, 1e-5f);
    }
}

TEST(Environment, MapSamplingChiSquareAndPdf) {
  // Samples land in each texel in proportion to its mean radiance times its
  // solid angle (chi-square over the texels), the pdf returned is the one
  // pdf() gives, and L / pdf estimates the map's integral over the sphere.
  const int W = 16, H = 8;
  auto e = random_map(W, H, 30.f);
  std::vector<double> expected(size_t(W * H)), count(size_t(W * H), 0);
  double total_f = 0, integral = 0;
  // The texels, as the map holds them (the random values again, in order).
  std::vector<Color> t(size_t(W * H));
  {
    std::mt19937 rng(7);
    std::uniform_real_distribution<float> u(0.f, 1.f);
    for (Color& c : t) c = Color(u(rng), u(rng), u(rng)) * (u(rng) < 0.05f ? 50.f : 1.f);
    t[3] = Color(0);
  }
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      size_t i = size_t(y * W + x);
      double sin_c = std::sin(kPi * (y + 0.5) / H);
      expected[i] = (t[i].x + t[i].y + t[i].z) / 3.0 * sin_c;
      total_f += expected[i];
      double omega = 2 * kPi / W * (std::cos(kPi * y / H) - std::cos(kPi * (y + 1) / H));
      integral += t[i].x * omega;
    }
  const int n = 200000;
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(0.f, 1.f);
  double est = 0;
  int pdf_mismatch = 0;
  for (int k = 0; k < n; ++k) {
    EnvironmentSample s = e->sample(V3f(0, 1, 0), u(rng), u(rng));
    ASSERT_GT(s.pdf, 0.f);
    if (std::abs(e->pdf(V3f(0, 1, 0), s.wi) - s.pdf) > 1e-3f * s.pdf) ++pdf_mismatch;
    est += s.L.x / s.pdf;
    V2f uv = e->to_uv(s.wi);
    int x = std::clamp(int(uv.x * W), 0, W - 1), y = std::clamp(int(uv.y * H), 0, H - 1);
    count[size_t(y * W + x)] += 1;
  }
  EXPECT_LT(pdf_mismatch, n / 1000);  // only on texel borders, by rounding
  EXPECT_NEAR(est / n, integral, 0.01 * integral);
  EXPECT_EQ(count[3], 0);
  double chi2 = 0;
  int dof = -1;
  for (size_t i = 0; i < count.size(); ++i) {
    double ex = n * expected[i] / total_f;
    if (ex < 5) continue;
    chi2 += (count[i] - ex) * (count[i] - ex) / ex;
    ++dof;
  }
  // The 99.9 % quantile by Wilson and Hilferty.
  double z = 3.09, k = dof;
  double q = k * std::pow(1 - 2 / (9 * k) + z * std::sqrt(2 / (9 * k)), 3);
  EXPECT_LT(chi2, q) << "dof " << dof;
}

TEST(Environment, MapFileLightsAPlaneAsTheClosedForm) {
  // A map bright (B) only within 45 degrees of straight up: an upward plane
  // of albedo rho receives E = B pi sin^2(45) = B pi / 2, so it shows
  // rho B / 2, in every integrator. The map is an EXR read through OIIO.
  std::string dir = temp_dir("env_map_plane");
  Film map(64, 32);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 64; ++x) map.beauty[map.index(x, y)] = Color(y < 8 ? 2.f : 0.f);
  write_exr(dir + "/sky.exr", map, ImageMetadata(), false);
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1000, 0, m)}});
  b.camera({0, 1, 0}, 0.8f, {-0.70710678f, 0, 0, 0.70710678f});  // looking down
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                       {"resolution", {16, 16}},
                                       {"spp", 16},
                                       {"environment", {{"file", "sky.exr"}}}});
  for (const char* integ : {"path", "ic", "trc"}) {
    TestJob j(s, {{"/integrator", integ}});
    Film f = j.render();
    double mean = 0;
    for (const Color& c : f.beauty) mean += c.x;
    mean /= double(f.pixel_count());
    EXPECT_NEAR(mean, 0.5, 0.01) << integ;
  }
}

TEST(Environment, SettingsErrorsNameThePlace) {
  std::string s = sky_sphere_scene("env_errors", false);
  try {
    TestJob j(s, {{"/environment/kind", "map"}});
    Session session(j.scene, j.job, j.settings);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/environment/file"), std::string::npos) << e.what();
  }
  try {
    TestJob j(s, {{"/environment/file", "missing.exr"}});
    Session session(j.scene, j.job, j.settings);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.exr"), std::string::npos) << e.what();
  }
  std::vector<Color> t(8, Color(1));
  t[5] = Color(NAN, 0, 0);
  EXPECT_THROW(Environment::map(t, 4, 2, 1.f, 0.f, true, "x"), InputError);
}

TEST(CameraSetting, PicksACameraByIndexCameraNameOrNodeName) {
  // Two cameras: "wide" named on the camera, the other unnamed on a node
  // named "closeup". /camera takes an index or either name; an unknown name
  // is an error naming /camera.
  std::string dir = temp_dir("camera_by_name");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(1, 0, b.lambert(0.5f))}});
  b.camera({0, 1, 5});
  b.doc["cameras"][0]["name"] = "wide";
  int close = b.camera({0, 1, 2});
  b.doc["nodes"][size_t(close)]["name"] = "closeup";
  Scene scene = load_gltf(b.write(dir));
  ASSERT_EQ(scene.cameras.size(), 2u);
  Job job;
  job.settings_file = "s.trc.json";
  for (auto [pick, node] : {std::pair<Json, int>{1, close}, std::pair<Json, int>{"wide", 1},
                            std::pair<Json, int>{"closeup", close}}) {
    job.camera = pick;
    EXPECT_EQ(select_camera(scene, job).node, node) << pick;
  }
  job.camera = "missing";
  try {
    select_camera(scene, job);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("/camera"), std::string::npos) << m;
    EXPECT_NE(m.find("missing"), std::string::npos) << m;
  }
}

TEST(DefaultCamera, FramesEveryVertexAtAnyAspect) {
  // A file with no camera (and no light): it loads, a default camera looks
  // down -Z at its bounds, and every vertex projects into the image, landscape or portrait.
  std::string dir = temp_dir("default_camera");
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}, {"translation", {3, 1, -2}}});
  b.node({{"mesh", b.quad_y(0.5f, 2, m)}, {"translation", {-4, -1, 5}}});
  b.node({{"mesh", faceted_sphere(b, 0.7f, 8, 4, m)}, {"translation", {0, 6, 0}}});
  std::string p = b.write(dir);
  Scene scene = load_gltf(p);
  ASSERT_EQ(scene.cameras.size(), 1u);
  SceneState rest = scene.at(0.f);
  for (auto [w, h] : {std::pair{320, 240}, std::pair{240, 320}, std::pair{100, 100}}) {
    const CameraDesc& cd = scene.cameras[0];
    Camera cam(cd, rest.world[size_t(cd.node)], w, h);
    float lo_x = 1e9f, hi_x = -1e9f, lo_y = 1e9f, hi_y = -1e9f;
    for (const Instance& inst : scene.instances)
      for (const V3f& v : scene.meshes[size_t(inst.mesh)].positions) {
        float x, y;
        ASSERT_TRUE(cam.project(transform_point(rest.world[size_t(inst.node)], v), x, y));
        lo_x = std::min(lo_x, x), hi_x = std::max(hi_x, x);
        lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
      }
    EXPECT_GE(lo_x, 0.f) << w << "x" << h;
    EXPECT_LE(hi_x, float(w)) << w << "x" << h;
    EXPECT_GE(lo_y, 0.f) << w << "x" << h;
    EXPECT_LE(hi_y, float(h)) << w << "x" << h;
    // Not lost in the middle either: the scene spans a fair part of the shorter side.
    EXPECT_GT(std::max(hi_x - lo_x, hi_y - lo_y), 0.4f * float(std::min(w, h)));
    // Looking down -Z.
    EXPECT_NEAR(cam.generate(0.5f * float(w), 0.5f * float(h)).d.z, -1.f, 1e-4f);
  }
}

}  // namespace
}  // namespace trc
