// Temporal radiance records (the glossy half of trc, /trc/radiance): with
// delta_max = 1 they are rc's records exactly; in a still scene every record
// lives delta_max frames with tau = 1; reprojection predicts the coefficients
// at t + 1 better than assuming them constant; the shading pass from a cache
// file gives the one-process pixels; a file made without them is refused.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/cache_file.h"
#include "cache/hsh_projection.h"
#include "gltf_builder.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/error.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

const std::string kGlossy = std::string(TRC_SOURCE_DIR) + "/scenes/glossy_box/glossy_box.trc.json";

std::vector<std::pair<std::string, Json>> small_trc() {
  return {{"/integrator", "trc"},
          {"/trc/radiance", true},
          {"/resolution", Json::array({40, 30})},
          {"/spp", 1},
          {"/ic/hemisphere_m", 16},
          {"/ic/hemisphere_n", 16},
          {"/trc/gradients", "extrapolated"},
          {"/trc/cache_file", ""}};
}

double frame_stat(const FrameStats& s, const std::string& name) {
  for (const auto& [k, v] : s.numbers)
    if (k == name) return v;
  return -1;
}

struct GlossyRun {
  TestJob job;
  std::unique_ptr<Integrator> in;
  std::unique_ptr<Session> session;
  explicit GlossyRun(const std::string& file, const std::vector<std::pair<std::string, Json>>& sets)
      : job(file, sets),
        in(create_integrator(job.settings)),
        session(std::make_unique<Session>(job.scene, job.job, job.settings)) {}
  Film frame(int f, FrameStats& st) {
    st = FrameStats();
    return session->render(*in, session->frame(f), st);
  }
  TemporalCacheIntegrator& trc() { return dynamic_cast<TemporalCacheIntegrator&>(*in); }
  // For each radiance record born at each of `frames`: its coefficients at
  // t + 1 by reprojection, at t, and from a fresh gather at t + 1 on the same
  // samples; fn(next frame, its change, life, predicted, before, truth).
  template <class Fn>
  void each_newborn(std::initializer_list<int> frames, Fn fn) {
    TemporalCacheIntegrator& tc = trc();
    for (int f : frames) {
      FrameContext c0 = session->frame(f);
      tc.prepare_frame(c0);
      auto lives = tc.radiance_lives();
      FrameContext c1 = session->frame(f + 1);
      FrameChange change = tc.change_to(c1);
      for (const auto& l : lives) {
        if (l.born != f || l.hits.hit_instance.empty()) continue;
        std::vector<Color> est = tc.estimate_next_radiance(c1, l.base, l.hits, l.key, &change);
        std::vector<Color> truth =
            project_hsh(tc.gather_kept(c1, l.base.p, l.base.n, l.ng, l.key), l.base.order).lambda;
        std::vector<Color> before = project_hsh(l.hits, l.base.order).lambda;
        fn(c1, change, l, est, before, truth);
      }
      session->frame(f);  // not sequential: the next prepare starts afresh
    }
  }
};

// Relative errors (of luminance, L2 over the coefficients) of a prediction of
// the coefficients at t + 1 and of the constant (those at t); NaN without light.
struct CoefficientErrors {
  double predicted = NAN, constant = NAN;
};
CoefficientErrors coefficient_errors(const std::vector<Color>& predicted,
                                     const std::vector<Color>& before,
                                     const std::vector<Color>& truth) {
  double e_rep = 0, e_const = 0, norm = 0;
  for (size_t k = 0; k < truth.size(); ++k) {
    e_rep += std::pow(luminance(predicted[k] - truth[k]), 2);
    e_const += std::pow(luminance(before[k] - truth[k]), 2);
    norm += std::pow(luminance(truth[k]), 2);
  }
  if (!(norm > 0)) return {};
  return {std::sqrt(e_rep / norm), std::sqrt(e_const / norm)};
}

}  // namespace

TEST(TemporalRadiance, DeltaMaxOneIsPerFrameRadianceCaching) {
  auto t = small_trc();
  t.push_back({"/trc/delta_max", 1});
  auto r = small_trc();
  r[0] = {"/integrator", "rc"};
  GlossyRun trc(kGlossy, t), rc(kGlossy, r);
  for (int f = 40; f < 43; ++f) {
    FrameStats st, sr;
    Film a = trc.frame(f, st), b = rc.frame(f, sr);
    EXPECT_GT(frame_stat(sr, "radiance_records_created"), 10);
    EXPECT_EQ(frame_stat(st, "radiance_records_created"),
              frame_stat(sr, "radiance_records_created"))
        << f;
    EXPECT_EQ(frame_stat(st, "radiance_records_reused"), 0) << f;
    for (size_t i = 0; i < a.pixel_count(); ++i)
      ASSERT_EQ(a.indirect[i], b.indirect[i]) << "frame " << f << " pixel " << i;
  }
}

TEST(TemporalRadiance, StillGlossySceneKeepsEveryRecordForDeltaMaxFrames) {
  std::string dir = temp_dir("trc_still_glossy");
  GltfBuilder b;
  int floor = b.lambert(0.6f);
  int glossy = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.05, 0.05, 0.05}}, {"ks", {0.6, 0.6, 0.6}}, {"exponent", 20}}}}}});
  std::string settings = still_room(b, dir, floor, glossy);
  auto sets = small_trc();
  sets.push_back({"/trc/delta_max", 4});
  GlossyRun run(settings, sets);
  FrameStats st;
  run.frame(0, st);
  double created = frame_stat(st, "radiance_records_created");
  EXPECT_GT(created, 5);
  std::vector<Color> first;
  for (int f = 1; f < 4; ++f) {
    Film film = run.frame(f, st);
    EXPECT_EQ(frame_stat(st, "radiance_records_created"), 0) << f;
    EXPECT_EQ(frame_stat(st, "radiance_records_replaced"), 0) << f;
    EXPECT_EQ(frame_stat(st, "radiance_records_reused"), created) << f;
    for (const auto& l : run.trc().radiance_lives())
      if (l.estimated) {
        EXPECT_EQ(l.tau, 1.f);  // bit for bit the same coefficients next frame
      }
    // On the glossy wall's pixels (all of their indirect light is cached;
    // pixels at its edge trace the glossy lobe of samples that land on it).
    std::vector<Color> wall;
    for (size_t i = 0; i < film.indirect.size(); ++i)
      if (run.trc().gbuffer().glossy[i]) wall.push_back(film.indirect[i]);
    if (f == 1)
      first = wall;
    else
      EXPECT_EQ(wall, first);  // nothing changes while they live
  }
  Film film = run.frame(
      4, st);  // all end their lives together, and are replaced (same samples, same pixels)
  EXPECT_EQ(frame_stat(st, "radiance_records_replaced"), created);
  std::vector<Color> wall;
  for (size_t i = 0; i < film.indirect.size(); ++i)
    if (run.trc().gbuffer().glossy[i]) wall.push_back(film.indirect[i]);
  ASSERT_GT(wall.size(), 50u);
  EXPECT_EQ(wall, first);
}

TEST(TemporalRadiance, ReprojectionPredictsTheNextCoefficients) {
  // glossy_box at 2.5 fps (ten times the motion a frame): the coefficients at
  // t + 1 of each record that sees the cube, by reprojection, against a fresh
  // gather at t + 1 on the same samples, and against the coefficients at t.
  // Measured: 2.64 % against 2.55 % (first coefficient 0.68 % against 0.67 %):
  // the frame's change here is of the size of the hole filling's error, so
  // reprojection may be no better than the constant, but not much worse;
  // ReprojectionFollowsAPlateMovingAcrossTheLobe is where it must win.
  auto sets = small_trc();
  sets.push_back({"/fps", 2.5});
  sets.push_back({"/ic/hemisphere_m", 32});
  sets.push_back({"/ic/hemisphere_n", 32});
  sets.push_back({"/trc/delta_max", 20});  // radiance lives: one estimate, up to this bound
  GlossyRun run(kGlossy, sets);
  TemporalCacheIntegrator& tc = run.trc();
  double err_rep = 0, err_const = 0, err0_rep = 0, err0_const = 0;
  int n = 0, shortened = 0, full = 0;
  run.each_newborn(
      {10, 17, 23},
      [&](const FrameContext& c1, const FrameChange&,
          const TemporalCacheIntegrator::RadianceLife& l, const std::vector<Color>& est,
          const std::vector<Color>& before, const std::vector<Color>& truth) {
        std::vector<Color> slow = tc.estimate_next_radiance(c1, l.base, l.hits, l.key);
        ASSERT_EQ(est, slow);  // the shortcut changes nothing
        CoefficientErrors e = coefficient_errors(est, before, truth);
        if (!(e.constant > 1e-3)) return;  // the cube changed nothing here
        err_rep += e.predicted;
        err_const += e.constant;
        double t0 = luminance(truth[0]);
        err0_rep += std::abs(luminance(est[0]) - t0) / t0;
        err0_const += std::abs(luminance(before[0]) - t0) / t0;
        ++n;
      });
  // Their lives: short where the light changes, delta_max elsewhere.
  FrameStats st;
  for (int f = 30; f < 34; ++f) run.frame(f, st);
  for (const auto& l : tc.radiance_lives()) {
    if (!l.estimated) continue;
    shortened += l.lifespan < 20;
    full += l.lifespan == 20;
  }
  ASSERT_GT(n, 10);
  std::printf("first coefficient: %.2f %% vs %.2f %%\n", 100 * err0_rep / n, 100 * err0_const / n);
  std::printf(
      "radiance records near the cube: coefficient error %.2f %% (reprojection) vs %.2f %% "
      "(constant), "
      "%d records; lives %d short, %d full\n",
      100 * err_rep / n, 100 * err_const / n, n, shortened, full);
  EXPECT_LT(err_rep, 1.1 * err_const);
  EXPECT_GT(shortened, 0);
  EXPECT_GT(full, 0);
}

TEST(TemporalRadiance, ReprojectionFollowsAPlateMovingAcrossTheLobe) {
  // A glossy floor seen from above, and over it a large grey plate, lit from
  // below, that slides 10 cm a frame: in each radiance record's hemisphere
  // the plate covers tens to hundreds of cells and moves by several a frame,
  // so the coefficients at t + 1 change by 15 %. Reprojection must predict
  // most of that change. Measured: 8.0 % against 15.3 % for the constant;
  // with one cell per moved hit (no footprint for the side the plate
  // approaches from) 14.8 %, and a reprojection that mislays moved hits is no
  // better than the constant. glossy_box's test above cannot tell them apart:
  // its changes are a few percent, mostly hole filling.
  std::string dir = temp_dir("trc_radiance_plate");
  GltfBuilder b;
  int glossy = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.05, 0.05, 0.05}}, {"ks", {0.6, 0.6, 0.6}}, {"exponent", 20}}}}}});
  int grey = b.lambert(0.8f);
  b.node({{"mesh", b.quad_y(1.5f, 0.f, glossy)}});
  int plate = b.node({{"mesh", b.quad_y(0.6f, 0.5f, grey, true)}, {"translation", {-0.6, 0, 0}}});
  b.light({{"type", "point"}, {"intensity", 200.0}}, {0, 0.25f, 0});
  b.camera({0, 2.f, 0}, 0.9f, {-0.7071068f, 0, 0, 0.7071068f});
  b.animate_translation(plate, {0, 1.2f}, {-0.6f, 0, 0, 0.6f, 0, 0});
  b.write(dir);
  auto sets = small_trc();
  sets.push_back({"/trc/delta_max", 20});
  // The gather hits' direct light alone: their further bounces (a path each)
  // would be drawn from other cells' streams once the plate moved, a noise
  // floor under both estimates.
  sets.push_back({"/path/max_bounces", 1});
  sets.push_back({"/ic/hemisphere_m", 32});
  sets.push_back({"/ic/hemisphere_n", 32});
  GlossyRun run(write_settings(dir, {{"scene", "scene.gltf"}, {"fps", 10}}), sets);
  double err_rep = 0, err_const = 0;
  int n = 0;
  run.each_newborn({2, 5, 8},
                   [&](const FrameContext&, const FrameChange&,
                       const TemporalCacheIntegrator::RadianceLife&, const std::vector<Color>& est,
                       const std::vector<Color>& before, const std::vector<Color>& truth) {
                     CoefficientErrors e = coefficient_errors(est, before, truth);
                     if (!(e.constant >= 0.1)) return;  // the plate is not (near) in view
                     err_rep += e.predicted;
                     err_const += e.constant;
                     ++n;
                   });
  ASSERT_GT(n, 20);
  std::printf(
      "plate across the lobe: coefficient error %.1f %% (reprojection) vs %.1f %% "
      "(constant), %d records\n",
      100 * err_rep / n, 100 * err_const / n, n);
  EXPECT_GT(err_const / n, 0.1);        // the change is large...
  EXPECT_LT(err_rep, 0.7 * err_const);  // ...and reprojection predicts most of it
}

TEST(TemporalRadiance, ShadingFromTheCacheFileMatchesTheOneProcessRun) {
  std::string file = temp_dir("trc_radiance_file") + "/r.trccache";
  auto sets = small_trc();
  sets.push_back({"/trc/gradients", "interpolated"});
  sets.push_back({"/trc/cache_file", file});
  sets.push_back({"/frames/start", 40});
  sets.push_back({"/frames/end", 51});
  sets.push_back({"/trc/delta_max", 5});
  TestJob one(kGlossy, sets);
  auto a = create_integrator(one.settings);
  std::vector<Film> all = one.render_all(*a);
  CacheFileData d = read_cache_file(file);
  ASSERT_GT(d.radiance.size(), 20u);
  int interpolated = 0;
  for (const RadianceVersion& v : d.radiance) interpolated += !v.g_lambda.empty();
  EXPECT_GT(interpolated, 0);
  // Frames 45-47 alone, from the file and the scene.
  auto part = sets;
  part.push_back({"/trc/cache_in", file});
  part.push_back({"/frames/start", 45});
  part.push_back({"/frames/end", 47});
  TestJob sub(kGlossy, part);
  auto b = create_integrator(sub.settings);
  std::vector<Film> some = sub.render_all(*b);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(some[size_t(i)].indirect, all[size_t(5 + i)].indirect) << "frame " << 45 + i;
    EXPECT_EQ(some[size_t(i)].beauty, all[size_t(5 + i)].beauty) << "frame " << 45 + i;
  }
  // The same file is refused by a job without radiance records.
  auto plain = part;
  plain.push_back({"/trc/radiance", false});
  TestJob other(kGlossy, plain);
  auto c = create_integrator(other.settings);
  EXPECT_THROW(other.render_all(*c), InputError);
}

TEST(TemporalRadiance, SamePixelsOnOneOrTwoThreads) {
  auto sets = small_trc();
  std::vector<Film> films[2];
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    GlossyRun run(kGlossy, sets);
    FrameStats st;
    for (int f = 40; f < 44; ++f) films[threads - 1].push_back(run.frame(f, st));
  }
  for (size_t f = 0; f < films[0].size(); ++f) {
    EXPECT_EQ(films[0][f].beauty, films[1][f].beauty) << "frame " << 40 + f;
    EXPECT_EQ(films[0][f].indirect, films[1][f].indirect) << "frame " << 40 + f;
  }
}
