// Radiance caching end to end: glossy indirect light against the path tracer,
// splat = octree, thread independence, coefficient gradients against finite
// differences, the tilt error, the fallback rule, and the hard cases.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/hsh_projection.h"
#include "cache/radiance_interpolation.h"
#include "gltf_builder.h"
#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

const std::string kGlossy = std::string(TRC_SOURCE_DIR) + "/scenes/glossy_box/glossy_box.trc.json";

std::vector<std::pair<std::string, Json>> small_rc() {
  return {{"/integrator", "rc"},
          {"/resolution", Json::array({64, 48})},
          {"/spp", 2},
          {"/ic/hemisphere_m", 32},
          {"/ic/hemisphere_n", 32},
          {"/frames/start", 40},
          {"/frames/end", 40}};
}

// The glossy back wall's interior pixels (albedo 0.65, and all 8 neighbours
// too) of a glossy_box frame: an image's relative RMSE of indirect light there
// against the reference r, and its mean over the reference's.
struct WallError {
  double rel = 0, mean_ratio = 0;
  int pixels = 0;
};
WallError glossy_wall_error(const Film& f, const Film& r) {
  double err = 0, mean = 0, mf = 0;
  int n = 0;
  for (int y = 1; y + 1 < r.height; ++y)
    for (int x = 1; x + 1 < r.width; ++x) {
      bool wall = true;
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          wall = wall && std::abs(r.albedo[r.index(x + dx, y + dy)].x - 0.65f) < 1e-3f;
      if (!wall) continue;
      size_t i = r.index(x, y);
      for (int c = 0; c < 3; ++c) {
        err += std::pow(double(f.indirect[i][c]) - r.indirect[i][c], 2);
        mean += r.indirect[i][c];
        mf += f.indirect[i][c];
      }
      ++n;
    }
  WallError w;
  w.pixels = n;
  if (n == 0) return w;
  w.rel = std::sqrt(err / (3 * n)) / (mean / (3 * n));
  w.mean_ratio = mf / mean;
  return w;
}

// The path tracer's frame 40 of glossy_box at small_rc()'s size, 2048 spp.
Film glossy_reference() {
  TestJob ref(kGlossy, {{"/resolution", Json::array({64, 48})},
                        {"/integrator", "path"},
                        {"/spp", 2048},
                        {"/frames/start", 40},
                        {"/frames/end", 40}});
  return ref.render();
}

}  // namespace

TEST(RadianceCache, SplatAndOctreeGiveTheSameImage) {
  auto sets = small_rc();
  TestJob a(kGlossy, sets);
  sets.push_back({"/ic/gather", "splat"});
  TestJob b(kGlossy, sets);
  FrameStats sa, sb;
  Film fa = a.render(&sa), fb = b.render(&sb);
  EXPECT_GT(stat(sa, "radiance_records_created"), 5);
  EXPECT_EQ(stat(sa, "radiance_records_created"), stat(sb, "radiance_records_created"));
  for (size_t i = 0; i < fa.pixel_count(); ++i)
    ASSERT_EQ(fa.indirect[i], fb.indirect[i]) << "pixel " << i;
}

TEST(RadianceCache, GlossySamplesNoRecordReachesTakeTheNearRecords) {
  // At 96x72, 32 spp, about 1,100 glossy samples a frame lie where no
  // radiance record's sphere reaches (the back wall's edges, beside the
  // cube); their glossy indirect light was 0. They now take the records
  // within twice a, as diffuse samples do: none is left uncovered, and the
  // splat still gives the octree's bits.
  auto sets = small_rc();
  sets.push_back({"/resolution", Json::array({96, 72})});
  sets.push_back({"/spp", 32});
  sets.push_back({"/frames/start", 47});
  sets.push_back({"/frames/end", 47});
  TestJob a(kGlossy, sets);
  FrameStats st, ss;
  Film fa = a.render(&st);
  EXPECT_GT(stat(st, "widened_samples"), 100);
  EXPECT_EQ(stat(st, "uncovered_samples"), 0);
  sets.push_back({"/ic/gather", "splat"});
  TestJob b(kGlossy, sets);
  Film fb = b.render(&ss);
  EXPECT_EQ(stat(st, "widened_samples"), stat(ss, "widened_samples"));
  for (size_t i = 0; i < fa.pixel_count(); ++i)
    ASSERT_EQ(fa.beauty[i], fb.beauty[i]) << "pixel " << i;
}

TEST(RadianceCache, SamePixelsOnOneOrTwoThreads) {
  TestJob j(kGlossy, small_rc());
  Film a = j.render(nullptr, 1), b = j.render(nullptr, 2);
  for (size_t i = 0; i < a.pixel_count(); ++i) ASSERT_EQ(a.beauty[i], b.beauty[i]) << "pixel " << i;
}

TEST(RadianceCache, GlossyWallMatchesThePathTracer) {
  // The back wall is glossy (ks 0.6, e 20) over kd 0.05: its indirect light is
  // mostly the glossy lobe's. Compared on its interior pixels (albedo 0.65).
  Film r = glossy_reference();
  auto sets = small_rc();
  sets.push_back({"/ic/hemisphere_m", 64});
  sets.push_back({"/ic/hemisphere_n", 64});
  TestJob rc(kGlossy, sets);
  Film f = rc.render();
  auto sets_ic = sets;
  sets_ic[0] = {"/integrator", "ic"};  // the glossy lobe traced instead: the same transport
  sets_ic.push_back({"/ic/lobe_further", "path"});
  TestJob ic(kGlossy, sets_ic);
  Film g = ic.render();
  WallError e = glossy_wall_error(f, r), traced = glossy_wall_error(g, r);
  ASSERT_GT(e.pixels, 300);
  std::printf(
      "glossy wall: %d pixels, relative RMSE rc %.3f (mean %.4f of the reference's), "
      "traced lobe (2 spp) %.3f\n",
      e.pixels, e.rel, e.mean_ratio, traced.rel);
  EXPECT_LT(e.rel, 0.25);
  EXPECT_LT(e.rel, traced.rel);  // cheaper and better than 2 traced lobe samples per pixel
}

TEST(RadianceCache, TracedLobeHitsTakeTheirFurtherLightFromTheRecords) {
  // ic traces the glossy wall's lobe, one sample per camera sample. Where the
  // sample's hit is diffuse and a record covers it, /ic/lobe_further
  // "records" takes the hit's light beyond its direct light from the records
  // instead of one more path. Against a 2048-spp path trace, on the wall's
  // interior pixels, at 16 spp: the error falls by a quarter (0.167 against
  // 0.227: no path noise) and the mean stays within the cache's bias (a =
  // 0.2); the path version is the path tracer's transport, and takes nothing
  // from the records.
  Film r = glossy_reference();
  auto sets = small_rc();
  sets[0] = {"/integrator", "ic"};
  sets[2] = {"/spp", 16};
  TestJob cached(kGlossy, sets);
  sets.push_back({"/ic/lobe_further", "path"});
  TestJob path(kGlossy, sets);
  FrameStats sc, sp;
  Film c = cached.render(&sc), p = path.render(&sp);
  WallError ec = glossy_wall_error(c, r), ep = glossy_wall_error(p, r);
  ASSERT_GT(ec.pixels, 300);
  std::printf(
      "glossy wall, 16 spp: relative RMSE %.3f from the records (mean %.4f of the "
      "reference's, %.0f lobe samples), %.3f by paths (mean %.4f)\n",
      ec.rel, ec.mean_ratio, stat(sc, "lobe_samples_from_records"), ep.rel, ep.mean_ratio);
  EXPECT_GT(stat(sc, "lobe_samples_from_records"), 10000);  // 16,589
  EXPECT_EQ(stat(sp, "lobe_samples_from_records"), 0);
  EXPECT_LT(ec.rel, 0.85 * ep.rel);
  EXPECT_NEAR(ec.mean_ratio, 1.0, 0.03);
  EXPECT_NEAR(ep.mean_ratio, 1.0, 0.03);
  // The same pixels on one thread.
  Film c1 = cached.render(nullptr, 1);
  for (size_t i = 0; i < c.pixel_count(); ++i)
    ASSERT_EQ(c1.beauty[i], c.beauty[i]) << "pixel " << i;
}

TEST(RadianceCache, CoefficientGradientsMatchFiniteDifferences) {
  // A lit room; a point in mid-air facing the red slab, its radiance projected on 3 bands.
  std::string dir = temp_dir("rc_grad");
  GltfBuilder b;
  int white = b.lambert(0.7f), red = b.material({{"extras", {{"trc", {{"kd", {0.8, 0.1, 0.1}}}}}}});
  auto box = [&](float x0, float x1, float y0, float y1, float z0, float z1, int m) {
    std::vector<float> p = {x0, y0, z0, x1, y0, z0, x1, y1, z0, x0, y1, z0,
                            x0, y0, z1, x1, y0, z1, x1, y1, z1, x0, y1, z1};
    std::vector<uint32_t> i = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                               3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
    b.node({{"mesh", b.mesh(p, i, m)}});
  };
  box(-2, 2, 0, 3, -2, 2, white);
  box(1.5f, 1.9f, 0, 3, -2, 2, red);
  b.camera({0, 1.5f, 1.9f});
  b.light({{"type", "point"}, {"intensity", 4000.0}}, {-0.5f, 2.5f, -1.0f});
  b.write(dir);
  std::string s = write_settings(
      dir, {{"scene", "scene.gltf"}, {"resolution", {8, 8}}, {"path", {{"max_bounces", 1}}}});
  TestJob job(s, {});
  Session session(job.scene, job.job, job.settings);
  FrameContext ctx = session.frame(0);
  auto project = [&](const V3f& p, const V3f& n, int res) {
    Settings st = job.settings;
    st.set("/ic/hemisphere_m", res, "t");
    st.set("/ic/hemisphere_n", res, "t");
    IrradianceCacheIntegrator ic(ic_params(st, true));
    HemisphereSamples hs;
    uint64_t rays = 0;
    ic.gather(ctx, p, n, n, 77, hs, rays);
    return project_hsh(hs, 3);
  };
  const V3f p(0.5f, 1.2f, 0.2f), n = V3f(1, 0.2f, 0.1f).normalized();
  Frame f(n);
  HshProjection g = project(p, n, 64);
  const float h = 0.01f;
  for (int k : {0, 1, 2, 3}) {  // the first coefficients carry the low-frequency field
    for (int c : {0, 1}) {
      V2f est, fd;
      for (int axis = 0; axis < 2; ++axis) {
        V3f d = axis ? f.b : f.t;
        HshProjection plus = project(p + h * d, n, 256), minus = project(p - h * d, n, 256);
        fd[axis] = (plus.lambda[size_t(k)][c] - minus.lambda[size_t(k)][c]) / (2 * h);
        est[axis] = f.to_world(g.grad[size_t(k) * 3 + size_t(c)]).dot(d);
      }
      float scale = std::max(fd.length(), 0.05f * std::abs(g.lambda[0][c]));
      std::printf("k %d c %d: est (%.4f %.4f) fd (%.4f %.4f) rel %.2f\n", k, c, est.x, est.y, fd.x,
                  fd.y, (est - fd).length() / scale);
      EXPECT_LT((est - fd).length(), 0.4f * scale)
          << "coefficient " << k << " channel " << c << ": estimate (" << est.x << ", " << est.y
          << ") fd (" << fd.x << ", " << fd.y << ")";
    }
  }
}

TEST(RadianceCache, TiltErrorIsSmallAndMeasured) {
  // A record at normal n_K used at a shading normal tilted by 2, 5 and 10 degrees:
  // its glossy radiance against a record computed at the tilted normal itself.
  TestJob job(kGlossy, {{"/integrator", "rc"}, {"/resolution", Json::array({16, 12})}});
  IrradianceCacheIntegrator ic(ic_params(job.settings, true));
  Session session(job.scene, job.job, job.settings);
  FrameContext ctx = session.frame(0);
  ic.prepare_frame(ctx);
  const PhongHshTable* table = ic.table(20.f);
  ASSERT_NE(table, nullptr);
  // A point in the open room (a surface there would be tilted with the normal):
  // only the field's directions relative to the normal change.
  V3f p(0.1f, 1.0f, 0.3f), nK(0, 0, -1);      // facing the back wall
  V3f wo = V3f(0.3f, 0.2f, -1).normalized();  // its mirror direction meets the back wall
  uint64_t rays = 0;
  RadianceRecord rec = ic.compute_radiance_record(ctx, p, nK, nK, 0.01f, 5, rays);
  double last = 0;
  for (float deg : {2.f, 5.f, 10.f}) {
    float t = deg * kPi / 180;
    V3f n(std::sin(t), 0, -std::cos(t));
    RadianceRecord exact = ic.compute_radiance_record(ctx, p, n, n, 0.01f, 5, rays);
    Frame f(n);
    float F[hsh::kMaxOrder * hsh::kMaxOrder];
    table->eval(f.to_local(wo), F);
    Color approx = glossy_contribution(rec, p, f, F), truth = glossy_contribution(exact, p, f, F);
    double rel = std::abs(luminance(approx) - luminance(truth)) / luminance(truth);
    std::printf("tilt %4.1f deg: glossy radiance error %.2f %%\n", deg, 100 * rel);
    if (deg == 5.f) {
      EXPECT_LT(rel, 0.08);
    }
    last = rel;
  }
  EXPECT_LT(last, 0.15);
}

TEST(RadianceCache, FallbackRuleAtItsEdge) {
  // Two glossy materials straddling 2 n^2 = 32 for n = 4: the first is cached, the second traced.
  std::string dir = temp_dir("rc_edge");
  GltfBuilder b;
  int cached = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.1, 0.1, 0.1}}, {"ks", {0.5, 0.5, 0.5}}, {"exponent", 32}}}}}});
  int traced = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.1, 0.1, 0.1}}, {"ks", {0.5, 0.5, 0.5}}, {"exponent", 32.5}}}}}});
  b.node({{"mesh", b.quad_y(1, 0, cached)}, {"translation", {-1.05, 0, 0}}});
  b.node({{"mesh", b.quad_y(1, 0, traced)}, {"translation", {1.05, 0, 0}}});
  b.camera({0, 4, 0}, 1.2f, {-0.70710678f, 0, 0, 0.70710678f});
  b.light({{"type", "point"}, {"intensity", 2000.0}}, {0, 2, 0});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                       {"resolution", {32, 16}},
                                       {"integrator", "rc"},
                                       {"ic", {{"hemisphere_m", 8}, {"hemisphere_n", 8}}}});
  TestJob job(s, {});
  IrradianceCacheIntegrator ic(ic_params(job.settings, true));
  Session session(job.scene, job.job, job.settings);
  FrameContext ctx = session.frame(0);
  ic.prepare_frame(ctx);
  EXPECT_NE(ic.table(32.f), nullptr);
  EXPECT_EQ(ic.table(32.5f), nullptr);
  const GBuffer& gb = ic.gbuffer();
  int left = 0, right = 0;
  for (int y = 0; y < gb.height; ++y)
    for (int x = 0; x < gb.width; ++x) {
      size_t i = size_t(y) * size_t(gb.width) + size_t(x);
      if (gb.material[i] == cached) left += gb.glossy[i];
      if (gb.material[i] == traced) right += gb.glossy[i];
    }
  EXPECT_GT(left, 0);
  EXPECT_EQ(right, 0);
  EXPECT_GT(ic.radiance_store()->size(), 0u);
}

TEST(RadianceCache, HardCases) {
  // Negative and near-zero coefficients reconstruct to >= 0.
  std::vector<Color> lambda(16, Color(0));
  lambda[0] = Color(-0.5f);
  lambda[2] = Color(1e-9f);
  for (V3f d : {V3f(0, 0, 1), V3f(0.7f, 0, 0.7f), V3f(0, -1, 0)}) {
    Color L = eval_hsh(lambda, 4, d);
    EXPECT_GE(L.x, 0.f);
    EXPECT_TRUE(std::isfinite(L.x));
  }
  // Degenerate frames: normals along the frame's seed axes.
  for (V3f n : {V3f(0, 0, -1), V3f(0, 0, 1), V3f(-1, 0, 0), V3f(0, 1, 0)}) {
    Frame f(n);
    EXPECT_NEAR(f.t.dot(f.n), 0.f, 1e-6f);
    EXPECT_NEAR(f.t.length(), 1.f, 1e-6f);
    RadianceRecord r;
    r.p = V3f(0);
    r.n = n;
    r.t = f.t;
    r.order = 2;
    r.lambda.assign(4, Color(1));
    r.grad.assign(12, V3f(0));
    float F[4] = {1, 0.5f, 0.25f, 0};
    Color c = glossy_contribution(r, V3f(0), f, F);
    EXPECT_TRUE(std::isfinite(c.x + c.y + c.z)) << n;
  }
  // A radiance record with n = 4 bands stays within about 1 KB.
  RadianceRecord r;
  r.order = 4;
  r.lambda.assign(16, Color(0));
  r.grad.assign(48, V3f(0));
  EXPECT_LE(sizeof(RadianceRecord) + heap_bytes(r), 1024u);
  // Bad band counts are errors that name the setting.
  Settings s(all_settings(), "job.json");
  for (int bands : {0, 17}) {
    try {
      s.set("/rc/bands", bands, "job.json");
      ADD_FAILURE() << bands;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("/rc/bands"), std::string::npos);
    }
  }
}
