// Lifespans without a hand-tuned cap (issue 16): a record whose one-frame
// estimate predicts a long life is re-estimated by reprojection at ages 2, 4,
// 8, ... and its life ends once the change measured since its birth reaches
// a_t. A light that rests while the records are born and then starts moving
// gives tau = 1 exactly at the first estimate: with the one-frame estimate
// alone the records would live to delta_max.
#include <gtest/gtest.h>

#include <functional>

#include "gltf_builder.h"
#include "integrators/temporal_cache.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

// A floor seen from above; a diffuse ceiling plate lit by a point light
// between them, at rest for the first second, then sliding 1 m a second.
std::string starting_light(const std::string& name, bool glossy_floor = false, int fps = 10) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int grey = b.lambert(0.8f);
  int floor =
      glossy_floor
          ? b.material(
                {{"extras",
                  {{"trc",
                    {{"kd", {0.05, 0.05, 0.05}}, {"ks", {0.6, 0.6, 0.6}}, {"exponent", 20}}}}}})
          : grey;
  b.node({{"mesh", b.quad_y(1.f, 0.f, floor)}});
  b.node({{"mesh", b.quad_y(2.f, 1.f, grey, true)}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"type", "point"}, {"intensity", 3000.0}}});
  int lamp = b.node(
      {{"translation", {-1, 0.6, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  b.camera({0, 0.9f, 0}, 0.8f, {-0.7071068f, 0, 0, 0.7071068f});
  b.animate_translation(lamp, {0, 1, 3}, {-1, 0.6f, 0, -1, 0.6f, 0, 1, 0.6f, 0});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}, {"fps", fps}, {"resolution", {16, 12}}});
}

// The same floor and lamp, the lamp fixed; the lit ceiling plate rests for
// the first second, then slides 1 m a second: the floor's light changes
// through a mover, under unchanged lights.
std::string sliding_ceiling(const std::string& name, int fps) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int grey = b.lambert(0.8f);
  b.node({{"mesh", b.quad_y(1.f, 0.f, grey)}});
  int plate = b.node({{"mesh", b.quad_y(2.f, 1.f, grey, true)}});
  b.light({{"type", "point"}, {"intensity", 3000.0}}, {-1, 0.6f, 0});
  b.camera({0, 0.9f, 0}, 0.8f, {-0.7071068f, 0, 0, 0.7071068f});
  b.animate_translation(plate, {0, 1, 3}, {0, 0, 0, 0, 0, 0, 2, 0, 0});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}, {"fps", fps}, {"resolution", {16, 12}}});
}

std::vector<std::pair<std::string, Json>> sets(bool recheck) {
  return {{"/integrator", "trc"},
          {"/spp", 1},
          {"/ic/hemisphere_m", 16},
          {"/ic/hemisphere_n", 16},
          {"/trc/gradients", "extrapolated"},
          {"/trc/delta_max", 1000},
          {"/trc/recheck", recheck}};
}

// Interpolated mode with re-checks over frames 0..last, its cache file in `dir`.
std::vector<std::pair<std::string, Json>> interpolated_sets(int last, const std::string& dir) {
  auto s = sets(true);
  s.push_back({"/trc/gradients", "interpolated"});
  s.push_back({"/trc/cache_file", temp_dir(dir) + "/r.trccache"});
  s.push_back({"/frames/start", 0});
  s.push_back({"/frames/end", last});
  return s;
}

// Frames 0..last as one sequence (the record pass first), each frame's stats to `each`.
std::vector<Film> run_frames(const std::string& file,
                             const std::vector<std::pair<std::string, Json>>& s, int last,
                             const std::function<void(int, const FrameStats&)>& each) {
  Seq seq(file, s);
  std::vector<int> frames;
  for (int f = 0; f <= last; ++f) frames.push_back(f);
  seq.integrator->begin_sequence(frames, [&](int f) { return seq.session->frame(f); });
  std::vector<Film> out;
  for (int f : frames) {
    FrameStats st;
    out.push_back(seq.frame(f, &st));
    each(f, st);
  }
  return out;
}

// The indirect AOV's RMSE of `a` against `truth` over frames first..last.
double indirect_rmse(const std::vector<Film>& a, const std::vector<Film>& truth, int first,
                     int last) {
  double se = 0, n = 0;
  for (int f = first; f <= last; ++f)
    for (size_t i = 0; i < a[size_t(f)].indirect.size(); ++i) {
      Color d = a[size_t(f)].indirect[i] - truth[size_t(f)].indirect[i];
      se += double(d.dot(d)) / 3.0;
      n += 1;
    }
  return std::sqrt(se / n);
}

}  // namespace

TEST(Lifespans, ReChecksEndALifeTheOneFrameEstimateWouldKeep) {
  std::string file = starting_light("lifespans");
  for (bool recheck : {false, true}) {
    Seq seq(file, sets(recheck));
    const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
    int rechecks = 0, ended = 0, at_rest_long = 0, first = 0;
    for (int f = 0; f <= 24; ++f) {
      FrameStats st;
      seq.frame(f, &st);
      rechecks += int(stat(st, "rechecks"));
      ended += int(stat(st, "recheck_ended"));
      if (f == 0) first = int(stat(st, "records_created"));
      if (f == 5)  // the light is still at rest: nothing changed, the lives are long
        for (const auto& l : tc.lives()) at_rest_long += l.estimated && l.lifespan == 1000;
      if (f == 8 && recheck) {
        EXPECT_EQ(ended, 0) << "nothing changed yet";
      }
    }
    int born_first = 0;
    for (uint32_t id = 0; id < tc.store().id_bound(); ++id)
      born_first += tc.store().alive(id) && tc.lives()[id].born == 0;
    std::printf(
        "recheck %d: %d records at frame 0, %d of them still alive at frame 24; %d "
        "re-checks ended %d lives\n",
        recheck, first, born_first, rechecks, ended);
    ASSERT_GT(first, 5);
    EXPECT_EQ(at_rest_long, first);
    if (!recheck) {
      EXPECT_EQ(born_first, first);  // tau = 1 at age 1: they live to delta_max
      EXPECT_EQ(rechecks, 0);
    } else {
      // Checked at ages 2, 4 and 8 (at rest), then 16: the light moved.
      EXPECT_GE(rechecks, 3 * first);
      EXPECT_GT(ended, first / 2);
      EXPECT_LT(born_first, first / 2);
    }
  }
}

TEST(Lifespans, ASteadyChangeKeepsItsLifeWhereItsBendIsMeasured) {
  // After one second the lit ceiling slides at a steady speed: each record's
  // E moves along a nearly straight line, which interpolated mode draws from
  // a record to its successor. Re-checks that measure the bend from that
  // line (/trc/trend) keep those lives longer than the paper's rule (the
  // distance from E(t_K)): 124 replacements against 134. Where the plate's
  // edge passes, E bends; re-checks at 2, 4, 8, ... did not look there, and
  // the indirect light was 20 % further from per-frame records' (delta_max
  // 1) than under the paper's rule. The trend rule's denser schedule (2, 3,
  // 4, 6, 9, ...) sees it: 0.0357 against the paper's 0.0362 (bounded here
  // at 5 % more). Where the light itself slides the same way, the trend
  // rule is not used: the same lives, the same light.
  const int fps = 40, first = fps, last = 2 * fps;  // 2.5 cm a frame from frame 40
  std::string file = sliding_ceiling("lifespans_trend", fps);
  auto run = [&](std::vector<std::pair<std::string, Json>> extra, int* replaced) {
    auto s = interpolated_sets(last, "lifespans_trend_cache");
    s.push_back({"/trc/trend", true});
    for (auto& e : extra) s.push_back(e);
    return run_frames(file, s, last, [&](int f, const FrameStats& st) {
      if (replaced && f >= first) *replaced += int(stat(st, "records_replaced"));
    });
  };
  int by_trend = 0, by_distance = 0;
  auto trend = run({}, &by_trend);
  auto paper = run({{"/trc/trend", false}}, &by_distance);
  auto truth = run({{"/trc/delta_max", 1}}, nullptr);
  double e_trend = indirect_rmse(trend, truth, first, last);
  double e_paper = indirect_rmse(paper, truth, first, last);
  std::printf(
      "replacements: trend %d, paper %d; indirect RMSE against per-frame records: %.5f, %.5f\n",
      by_trend, by_distance, e_trend, e_paper);
  ASSERT_GT(by_distance, 20);
  EXPECT_LT(by_trend, by_distance * 19 / 20);
  EXPECT_LT(e_trend, 1.05 * e_paper);

  file = starting_light("lifespans_trend_light", false, fps);
  int light_trend = 0, light_paper = 0;
  auto a = run({}, &light_trend), b = run({{"/trc/trend", false}}, &light_paper);
  EXPECT_GT(light_paper, 20);
  EXPECT_EQ(light_trend, light_paper);
  for (int f = 0; f <= last; ++f) EXPECT_EQ(a[size_t(f)].indirect, b[size_t(f)].indirect) << f;
}

TEST(Lifespans, LightsThatStartToMoveReCheckTheLivesPredictedAtRest) {
  // The lamp rests for a second (40 frames), then slides: the lives born at
  // rest predicted no change. Re-checked only at ages 2, 4, 8, ..., a life
  // born at frame 9 was next looked at in frame 41 by chance, one born at 1
  // in frame 64; the indirect light over frames 40-80 was 0.107 from
  // per-frame records'. Re-checked when the lights start to move, at their
  // rate since then (the schedule restarting there): 0.0435.
  const int fps = 40, first = fps, last = 2 * fps;
  std::string file = starting_light("lifespans_light_start", false, fps);
  auto run = [&](int delta_max, int* born_first, int* rechecked) {
    auto s = interpolated_sets(last, "lifespans_light_start_cache");
    s.push_back({"/trc/delta_max", delta_max});
    return run_frames(file, s, last, [&](int f, const FrameStats& st) {
      if (born_first && f == 0) *born_first = int(stat(st, "records_created"));
      if (rechecked && f == first + 1) *rechecked = int(stat(st, "rechecks"));
    });
  };
  // Frame 0's records, all predicted at rest to live to delta_max, are due
  // in frame 41 (age 41, in no doubling schedule): at least as many re-checks
  // there (none before the fix).
  int born_first = 0, rechecked = 0;
  auto cached = run(1000, &born_first, &rechecked);
  double e = indirect_rmse(cached, run(1, nullptr, nullptr), first, last);
  std::printf("%d records at frame 0, %d re-checks the frame the lamp moved; RMSE %.5f\n",
              born_first, rechecked, e);
  ASSERT_GT(born_first, 10);
  EXPECT_GE(rechecked, born_first);
  EXPECT_LT(e, 0.06);
}

TEST(Lifespans, AStaticSceneIsReCheckedOnlyAtDoublingAges) {
  // Nothing moves before one second: the re-checks at 2, 4 and 8 find no
  // change, keep the life whole and hold the coarse hits no longer than the
  // next re-check; their cost is a reprojection of a quarter of the cells.
  Seq seq(starting_light("lifespans_static"), sets(true));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  std::vector<int> per_frame;
  for (int f = 0; f <= 9; ++f) {
    FrameStats st;
    seq.frame(f, &st);
    per_frame.push_back(int(stat(st, "rechecks")));
    EXPECT_EQ(stat(st, "records_replaced"), 0) << f;
    for (const auto& l : tc.lives())
      if (l.next_check > 0) {
        EXPECT_EQ(l.hits.M, 8);
      }
  }
  int n = per_frame[2];
  EXPECT_GT(n, 5);
  for (int f = 0; f <= 9; ++f)
    EXPECT_EQ(per_frame[size_t(f)], f == 2 || f == 4 || f == 8 ? n : 0) << f;
}

TEST(Lifespans, RadianceRecordsAreReCheckedToo) {
  // The same light, over a glossy floor: radiance records (/trc/radiance)
  // are born while it rests (tau = 1: a one-frame estimate keeps them to
  // delta_max), pass their re-checks at ages 2, 4 and 8 unchanged, and the
  // re-check at 16, after the light started moving, ends most lives.
  std::string file = starting_light("lifespans_radiance", true);
  for (bool recheck : {false, true}) {
    auto s = sets(recheck);
    s.push_back({"/trc/radiance", true});
    Seq seq(file, s);
    const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
    int rechecks = 0, ended = 0, first = 0, ended_at_rest = 0;
    std::vector<int> checked;
    for (int f = 0; f <= 24; ++f) {
      FrameStats st;
      seq.frame(f, &st);
      int n = int(stat(st, "radiance_rechecks"));
      rechecks += n;
      ended += int(stat(st, "radiance_recheck_ended"));
      if (n > 0) checked.push_back(f);
      if (f == 0) first = int(stat(st, "radiance_records_created"));
      if (f == 9) ended_at_rest = ended;
    }
    int born_first = 0;  // alive and born at frame 0
    const auto& lives = tc.radiance_lives();
    for (uint32_t id = 0; id < lives.size(); ++id)
      born_first += tc.radiance_store()->alive(id) && lives[id].born == 0 && lives[id].estimated;
    std::printf(
        "radiance, recheck %d: %d records at frame 0, %d still alive at frame 24; %d "
        "re-checks ended %d lives\n",
        recheck, first, born_first, rechecks, ended);
    ASSERT_GT(first, 5);
    if (!recheck) {
      EXPECT_EQ(born_first, first);
      EXPECT_EQ(rechecks, 0);
    } else {
      EXPECT_EQ(ended_at_rest, 0) << "nothing changed before the light moved";
      EXPECT_EQ(checked.front(), 2);
      EXPECT_GE(rechecks, 3 * first);
      EXPECT_GT(ended, first / 2);
      EXPECT_LT(born_first, first / 2);
    }
  }
}

TEST(Lifespans, SmallMoversCrossingCellsAreTheEstimatesNoise) {
  // The floor under a lit plate, and 48 small dark tiles sliding across
  // between them at one height, each 0.1 m a frame: a record on the floor
  // sees a few cells darken and a few lighten each frame, about as many
  // each way. /trc/change_z 1 counts that part of its change only beyond
  // one standard error, so far fewer lives end than by the paper's rule
  // (its default, 0), and the moving light of the test above, where no
  // geometry moves, gives the same lives bit for bit.
  std::string dir = temp_dir("lifespans_tiles");
  GltfBuilder b;
  int grey = b.lambert(0.8f), dark = b.lambert(0.05f);
  b.node({{"mesh", b.quad_y(1.f, 0.f, grey)}});
  b.node({{"mesh", b.quad_y(2.f, 1.f, grey, true)}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"type", "point"}, {"intensity", 3000.0}}});
  b.node({{"translation", {0, 0.8, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
  int tile = b.quad_y(0.06f, 0.f, dark, true);
  for (int k = 0; k < 48; ++k) {  // rows of tiles 0.25 m apart, each row sliding its own way
    int row = k / 6;
    float z = -0.9f + 0.25f * float(row), x0 = -1.4f + 0.5f * float(k % 6) + 0.11f * float(row);
    float y = 0.45f + 0.03f * float(k % 4), dx = row % 2 ? 1.5f : -1.5f;
    int n = b.node({{"mesh", tile}, {"translation", {x0, y, z}}});
    b.animate_translation(n, {0, 1.5f}, {x0, y, z, x0 + dx, y, z});
  }
  b.camera({0, 0.45f, 0}, 1.2f, {-0.7071068f, 0, 0, 0.7071068f});
  b.write(dir);
  std::string file =
      write_settings(dir, {{"scene", "scene.gltf"}, {"fps", 10}, {"resolution", {24, 18}}});
  // Records made in frames 1-12, and the mean indirect light of frames 6-12.
  auto made = [&](const std::string& scene, float z, double* mean = nullptr) {
    auto s = sets(true);
    s.push_back({"/trc/change_z", z});
    Seq seq(scene, s);
    int n = 0;
    for (int f = 0; f <= 12; ++f) {
      FrameStats st;
      Film film = seq.frame(f, &st);
      if (f > 0) n += int(stat(st, "records_created") + stat(st, "records_replaced"));
      if (f >= 6 && mean)
        for (const Color& c : film.indirect)
          *mean += double(luminance(c)) / double(7 * film.pixel_count());
    }
    return n;
  };
  double m_paper = 0, m_noise = 0;
  int paper = made(file, 0.f, &m_paper), noise = made(file, 1.f, &m_noise);
  std::printf(
      "records made in frames 1-12: %d by the paper's rule, %d with change_z 1; mean indirect "
      "of frames 6-12 %.5f and %.5f\n",
      paper, noise, m_paper, m_noise);
  EXPECT_GT(paper, 40);
  EXPECT_LT(noise, 0.5 * paper);
  // The cost, and why it is not the default: the tiles' net cover of the
  // plate drifts as rows slide in and out, a little each frame, within the
  // noise, and the held records lag it (5 % over frames 6-12). The bound
  // keeps that lag from growing.
  EXPECT_NEAR(m_noise, m_paper, 0.08 * m_paper);
  std::string light = starting_light("lifespans_z");
  EXPECT_EQ(made(light, 0.f), made(light, 1.f));
}

TEST(Lifespans, TheRecordPassReportsItsKeepingWithEachFrame) {
  // Interpolated mode (the default) keeps records in a pass over the whole
  // range before shading. Each shaded frame reports what that pass did at
  // it: the same estimates, re-checks and ends of life as extrapolated
  // mode's one pass, frame by frame, and the pass's time and rays. A cache
  // file read in by another process carries no such figures: zeros. With
  // radiance records too (a glossy floor), whose keeping is reported the same way.
  // (The paper's re-check rule: /trc/trend is interpolated mode's alone.)
  std::string file = starting_light("lifespans_pass", true);
  const std::string cache = temp_dir("lifespans_pass_cache") + "/r.trccache";
  auto run = [&](const std::string& gradients, const std::string& in = "") {
    auto s = sets(true);
    s.push_back({"/trc/gradients", gradients});
    s.push_back({"/trc/trend", false});
    s.push_back({"/trc/radiance", true});
    s.push_back({"/frames/start", 0});
    s.push_back({"/frames/end", 20});
    s.push_back({in.empty() ? "/trc/cache_file" : "/trc/cache_in", in.empty() ? cache : in});
    Seq seq(file, s);
    std::vector<int> frames(21);
    for (int f = 0; f <= 20; ++f) frames[size_t(f)] = f;
    seq.integrator->begin_sequence(frames, [&](int f) { return seq.session->frame(f); });
    std::vector<FrameStats> out;
    for (int f : frames) {
      FrameStats st;
      seq.frame(f, &st);
      out.push_back(st);
    }
    return out;
  };
  std::vector<FrameStats> ex = run("extrapolated"), in = run("interpolated");
  int rechecks = 0, ended = 0;
  for (size_t f = 0; f < ex.size(); ++f) {
    for (const char* k :
         {"estimates", "rechecks", "recheck_ended", "records_deleted", "recheck_hit_bytes",
          "reprojection_hit_bytes", "radiance_estimates", "radiance_rechecks",
          "radiance_recheck_ended", "radiance_records_deleted", "radiance_reprojection_hit_bytes"})
      EXPECT_EQ(stat(in[f], k), stat(ex[f], k)) << k << " at frame " << f;
    if (stat(in[f], "estimates") > 0) {
      EXPECT_GT(stat(in[f], "estimate_seconds"), 0.0) << f;
    }
    EXPECT_GT(stat(in[f], "radiance_record_seconds"), 0.0) << "some, at frame " << f;
    // (The last frame's rays add the lives gathered again there, which only
    // interpolated mode does.)
    if (f + 1 < ex.size()) {
      EXPECT_EQ(stat(in[f], "record_pass_rays"), stat(ex[f], "record_rays")) << f;
    } else {
      EXPECT_GE(stat(in[f], "record_pass_rays"), stat(ex[f], "record_rays"));
    }
    EXPECT_GT(stat(in[f], "record_pass_seconds"), 0.0) << f;
    EXPECT_EQ(stat(in[f], "record_rays"), 0.0) << "the shading pass gathers nothing";
    EXPECT_EQ(stat(ex[f], "record_pass_seconds"), -1.0) << "no pass in extrapolated mode";
    rechecks += int(stat(in[f], "rechecks"));
    ended += int(stat(in[f], "recheck_ended"));
  }
  EXPECT_GT(stat(in[0], "record_pass_rays"), 1000.0);
  EXPECT_GT(rechecks, 10);  // at ages 2, 4, 8 and 16 (the light starts moving at frame 10)
  EXPECT_GT(ended, 5);
  int radiance_rechecks = 0;
  for (const FrameStats& st : in) radiance_rechecks += int(stat(st, "radiance_rechecks"));
  EXPECT_GT(radiance_rechecks, 10);
  for (const FrameStats& st : run("interpolated", cache)) {
    EXPECT_EQ(stat(st, "record_pass_seconds"), 0.0);
    EXPECT_EQ(stat(st, "rechecks"), 0.0);
  }
}

namespace {

// A floor under a lit ceiling plate; a black plate rests below the floor
// (where no floor record can see it) for the first second, rises beside the
// camera's view to 0.35 m above the floor in the next, and stays there.
std::string rising_occluder(const std::string& name) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int grey = b.lambert(0.8f), black = b.lambert(0.f);
  b.node({{"mesh", b.quad_y(1.f, 0.f, grey)}});
  b.node({{"mesh", b.quad_y(2.f, 1.f, grey, true)}});
  b.light({{"type", "point"}, {"intensity", 3000.0}}, {0, 0.6f, 0});
  int plate = b.node({{"mesh", b.quad_y(0.3f, 0.f, black)}, {"translation", {0.75, -3, 0}}});
  b.camera({0, 0.9f, 0}, 0.8f, {-0.7071068f, 0, 0, 0.7071068f});
  b.animate_translation(plate, {0, 1, 2}, {0.75f, -3, 0, 0.75f, -3, 0, 0.75f, 0.35f, 0});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}, {"fps", 10}, {"resolution", {16, 12}}});
}

double mean_indirect(const Film& f) {
  double s = 0;
  for (const Color& c : f.indirect) s += luminance(c);
  return s / double(f.pixel_count());
}

}  // namespace

TEST(Lifespans, AMoverThatNoKeptHitSawEndsTheLivesItComesNear) {
  // The floor's records see the ceiling alone when they are born. The plate
  // then comes between them and it: no kept hit moved and no hit's direct
  // light changed, so the one-frame estimates and the re-checks see no
  // change (tau = 1), and without /trc/mover_cover the records live on,
  // too bright, to delta_max. The plate's bounding sphere, which covered none
  // of their weight, now covers up to a quarter of it: their lives end.
  std::string file = rising_occluder("lifespans_occluder");
  int ended_still = 0;  // in frames 22-25, the plate at rest since frame 20
  auto run = [&](std::vector<std::pair<std::string, Json>> s, int* alive_from_0, int* first,
                 int* ended) {
    Seq seq(file, s);
    const auto* tc = dynamic_cast<const TemporalCacheIntegrator*>(seq.integrator.get());
    Film last(1, 1);
    *ended = 0;
    for (int f = 0; f <= 25; ++f) {
      FrameStats st;
      last = seq.frame(f, &st);
      if (f == 0) *first = int(stat(st, "records_created"));
      if (tc) *ended += int(stat(st, "cover_ended"));
      if (tc && f >= 22) ended_still += int(stat(st, "cover_ended"));
    }
    *alive_from_0 = 0;
    if (tc)
      for (uint32_t id = 0; id < tc->store().id_bound(); ++id)
        *alive_from_0 += tc->store().alive(id) && tc->lives()[id].born == 0;
    return mean_indirect(last);
  };
  auto s = sets(true);
  int alive, first, ended, alive_off, first_off, ended_off, unused;
  double with = run(s, &alive, &first, &ended);
  s.push_back({"/trc/mover_cover", 0});
  double without = run(s, &alive_off, &first_off, &ended_off);
  s.back() = {"/trc/delta_max", 1};  // fresh records every frame: what the light is now
  double fresh = run(s, &unused, &unused, &unused);
  std::printf(
      "mean indirect at frame 25: fresh %.4f, mover_cover on %.4f (%d of %d first "
      "records alive, %d lives ended), 0 %.4f (%d of %d alive)\n",
      fresh, with, alive, first, ended, without, alive_off, first_off);
  ASSERT_GT(first, 5);
  EXPECT_EQ(alive_off, first_off);  // nothing the estimates see changed
  EXPECT_EQ(ended_off, 0);
  EXPECT_GT(without, 1.04 * fresh);  // so they are too bright (by 7 %)
  EXPECT_LT(alive, first);           // the ones far from the plate live on
  EXPECT_EQ(ended_still, 0);         // a mover at rest ends nothing, however much it covers
  EXPECT_GE(ended, first / 2);
  EXPECT_LT(std::abs(with - fresh), 0.2 * (without - fresh));
}

TEST(Lifespans, AReplacementTakesTheCellsNoMoverCameNear) {
  // The rising plate ends lives (mover_cover, re-checks); each replacement
  // takes from its predecessor's gather the cells whose rays the plate came
  // near neither then nor now, and traces the rest. The images are the same
  // bit for bit as with every cell traced again, in fewer rays.
  std::string file = rising_occluder("lifespans_reuse");
  auto run = [&](bool reuse, std::vector<Film>& frames, double* reused, double* replaced,
                 double* rays) {
    auto s = sets(true);
    s.push_back({"/trc/reuse_paths", reuse});
    Seq seq(file, s);
    *reused = *replaced = *rays = 0;
    for (int f = 0; f <= 25; ++f) {
      FrameStats st;
      frames.push_back(seq.frame(f, &st));
      *reused += stat(st, "reused_cells");
      *replaced += stat(st, "replaced_cells");
      *rays += stat(st, "record_rays");
    }
  };
  std::vector<Film> on, off;
  double reused, replaced, rays, reused_off, replaced_off, rays_off;
  run(true, on, &reused, &replaced, &rays);
  run(false, off, &reused_off, &replaced_off, &rays_off);
  std::printf("replaced cells %.0f, %.0f of them taken; record rays %.0f against %.0f\n", replaced,
              reused, rays, rays_off);
  ASSERT_EQ(replaced, replaced_off);
  ASSERT_GT(replaced, 0.);
  EXPECT_EQ(reused_off, 0.);
  // The lives the plate ended saw it: most of their cells' rays (to the
  // ceiling, and the shadow rays to the lamp above it) pass where it rose.
  EXPECT_GT(reused, 0.05 * replaced);
  EXPECT_LT(reused, 0.5 * replaced);
  EXPECT_LT(rays, rays_off);
  for (size_t f = 0; f < on.size(); ++f) {
    ASSERT_EQ(on[f].beauty, off[f].beauty) << "frame " << f;
    ASSERT_EQ(on[f].indirect, off[f].indirect) << "frame " << f;
  }
}

TEST(Lifespans, AReplacementTakesNoCellWhereTheLightsMoved) {
  // The point light slides after the first second: every path's light
  // samples change, so no replacement may take a cell.
  std::string file = starting_light("lifespans_reuse_light");
  auto s = sets(true);
  Seq seq(file, s);
  double reused = 0, replaced = 0, paths = 0;
  for (int f = 8; f <= 20; ++f) {
    FrameStats st;
    seq.frame(f, &st);
    reused += stat(st, "reused_cells");
    replaced += stat(st, "replaced_cells");
    paths += stat(st, "path_bytes");
  }
  EXPECT_GT(replaced, 0.);
  EXPECT_GT(paths, 0.);  // the short lives kept their paths: the lights refused them
  EXPECT_EQ(reused, 0.);
}
