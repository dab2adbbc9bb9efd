// The secondary irradiance cache (/ic/further_bounces = "cache") against path
// continuation on the same transport: the white furnace's closed form,
// cube_in_a_box's indirect AOV against a path-traced reference within a
// stated bias, the same records and pixels on 1 or 2 threads and whatever
// frames a job holds, and a dark scene.
#include <gtest/gtest.h>

#include <cmath>

#include "integrators/irradiance_cache.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
const std::string kFurnace = std::string(TRC_SOURCE_DIR) + "/scenes/furnace/furnace.trc.json";

using Sets = std::vector<std::pair<std::string, Json>>;

Sets cube_ic(const std::string& bounces) {
  return {{"/integrator", "ic"},
          {"/resolution", Json::array({64, 48})},
          {"/spp", 4},
          {"/ic/hemisphere_m", 32},
          {"/ic/hemisphere_n", 32},
          {"/frames/start", 60},
          {"/frames/end", 60},
          {"/ic/further_bounces", bounces}};
}

double mean_channel(const std::vector<Color>& v) {
  double s = 0;
  for (const Color& c : v) s += (double(c.x) + c.y + c.z) / 3;
  return s / double(v.size());
}

}  // namespace

TEST(SecondaryCache, WhiteFurnaceMatchesTheClosedForm) {
  // Le = 1, rho = 0.5 everywhere: the indirect AOV is rho^2 Le / (1 - rho) =
  // 0.5 whatever the interpolation does, since the light is the same at every
  // point; a secondary cache that lost or doubled a bounce would miss it by
  // at least rho^2 Le = 0.25 (one bounce) or 0.125 (the further bounces).
  for (const char* mode : {"path", "cache"}) {
    FrameStats st;
    Film f = TestJob(kFurnace, {{"/integrator", "ic"},
                                {"/spp", 4},
                                {"/ic/hemisphere_m", 24},
                                {"/ic/hemisphere_n", 24},
                                {"/ic/further_bounces", mode}})
                 .render(&st);
    double ind = mean_channel(f.indirect);
    std::printf("%s: indirect %.5f, direct %.5f, secondary records %.0f\n", mode, ind,
                mean_channel(f.direct), stat(st, "secondary_records"));
    EXPECT_NEAR(ind, 0.5, 0.01) << mode;
    EXPECT_NEAR(mean_channel(f.direct), 1.5, 0.02) << mode;
    if (std::string(mode) == "cache") {
      EXPECT_GT(stat(st, "secondary_records"), 0) << "the cache was not used";
      EXPECT_GT(stat(st, "secondary_lookups"), stat(st, "secondary_made"));
    } else {
      EXPECT_EQ(stat(st, "secondary_records"), -1);
    }
  }
}

TEST(SecondaryCache, CubeIndirectWithinItsStatedBiasOfThePathTracer) {
  // The same transport, three ways: the path tracer at 2048 spp (reference),
  // ic with path continuation and ic with the secondary cache. Over the
  // smooth pixels (no depth jumps: the cache interpolates at pixel centres)
  // the cache's mean stays within 2 % of the reference's (README: the bias
  // the secondary records' interpolation adds), and its RMSE within 1.15
  // times that of path continuation.
  TestJob ref(kCube, {{"/resolution", Json::array({64, 48})},
                      {"/spp", 2048},
                      {"/frames/start", 60},
                      {"/frames/end", 60}});
  Film r = ref.render();
  std::vector<size_t> smooth = smooth_pixels(r);
  ASSERT_GT(smooth.size(), 1500u);
  auto mean_of = [&](const Film& f) {
    double s = 0;
    for (size_t i : smooth) s += (double(f.indirect[i].x) + f.indirect[i].y + f.indirect[i].z) / 3;
    return s / double(smooth.size());
  };
  auto rmse_of = [&](const Film& f) {
    double s = 0;
    for (size_t i : smooth)
      for (int c = 0; c < 3; ++c) s += std::pow(double(f.indirect[i][c]) - r.indirect[i][c], 2);
    return std::sqrt(s / (3.0 * double(smooth.size())));
  };
  FrameStats sp, sc;
  Film path = TestJob(kCube, cube_ic("path")).render(&sp);
  Film cache = TestJob(kCube, cube_ic("cache")).render(&sc);
  double mr = mean_of(r), mp = mean_of(path), mc = mean_of(cache);
  double ep = rmse_of(path), ec = rmse_of(cache);
  std::printf("mean indirect: reference %.5f, path %.5f (%+.2f %%), cache %.5f (%+.2f %%)\n", mr,
              mp, 100 * (mp / mr - 1), mc, 100 * (mc / mr - 1));
  std::printf("RMSE: path %.5f, cache %.5f; record rays %.0f against %.0f\n", ep, ec,
              stat(sc, "record_rays"), stat(sp, "record_rays"));
  EXPECT_NEAR(mc / mr, 1.0, 0.02);
  EXPECT_LT(ec, 1.15 * ep);
  // Each secondary record serves hundreds of gather hits (384,711 lookups for
  // 1,031 made here), so the records trace fewer rays even on this small
  // frame (1.65 M against 1.82 M; half at 160x120, docs/benchmarks.md).
  EXPECT_GT(stat(sc, "secondary_lookups"), 100 * stat(sc, "secondary_made"));
  EXPECT_LT(stat(sc, "record_rays"), stat(sp, "record_rays"));
}

TEST(SecondaryCache, SameRecordsAndPixelsOnOneOrTwoThreads) {
  TestJob j(kCube, cube_ic("cache"));
  FrameStats s1, s2;
  Film a = j.render(&s1, 1), b = j.render(&s2, 2);
  EXPECT_GT(stat(s1, "secondary_records"), 10);
  EXPECT_EQ(stat(s1, "secondary_records"), stat(s2, "secondary_records"));
  EXPECT_EQ(stat(s1, "secondary_made"), stat(s2, "secondary_made"));
  EXPECT_EQ(stat(s1, "records_created"), stat(s2, "records_created"));
  for (size_t i = 0; i < a.pixel_count(); ++i) ASSERT_EQ(a.beauty[i], b.beauty[i]) << "pixel " << i;
}

TEST(SecondaryCache, TrcGivesTheSamePixelsOnOneOrTwoThreadsAndAFrameAloneAsInItsJob) {
  // trc across frames (its replacements merge in batches too), and ic's frame
  // 61 alone as in a job of frames 60-61: the cache is emptied every frame.
  Sets sets = cube_ic("cache");
  sets.push_back({"/integrator", "trc"});
  sets.push_back({"/trc/gradients", "extrapolated"});
  sets.push_back({"/frames/end", 63});
  std::vector<std::vector<Film>> runs;
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    TestJob j(kCube, sets);
    auto in = create_integrator(j.settings);
    runs.push_back(j.render_all(*in));
  }
  ASSERT_EQ(runs[0].size(), 4u);
  for (size_t f = 0; f < 4; ++f)
    for (size_t i = 0; i < runs[0][f].pixel_count(); ++i)
      ASSERT_EQ(runs[0][f].beauty[i], runs[1][f].beauty[i]) << "frame " << 60 + f << " pixel " << i;

  Sets two = cube_ic("cache");
  two.push_back({"/frames/end", 61});
  TestJob both(kCube, two);
  auto in = create_integrator(both.settings);
  std::vector<Film> seq = both.render_all(*in);
  Sets one = cube_ic("cache");
  one.push_back({"/frames/start", 61});
  one.push_back({"/frames/end", 61});
  Film alone = TestJob(kCube, one).render();
  for (size_t i = 0; i < alone.pixel_count(); ++i)
    ASSERT_EQ(alone.beauty[i], seq[1].beauty[i]) << "pixel " << i;
}

TEST(SecondaryCache, DarkSceneStaysBlackAndFinite) {
  // No light at all: E = 0 in every secondary record, no NaN from their
  // radius limit or gradients.
  Sets sets = cube_ic("cache");
  sets.push_back({"/path/max_bounces", 3});
  sets.push_back({"/environment/kind", "none"});
  TestJob j(kCube, sets);
  for (PunctualLight& l : j.scene.lights) l.intensity = Color(0);
  for (Material& m : j.scene.materials) m.emission = Color(0);
  FrameStats st;
  Film f = j.render(&st);
  EXPECT_EQ(f.find_non_finite(), "");
  for (const Color& c : f.beauty) ASSERT_EQ(c, Color(0));
  EXPECT_GT(stat(st, "secondary_records"), 0);
}

namespace {
// trc in extrapolated mode (one pass) over frames [first, last]; each frame's stats.
std::vector<FrameStats> trc_frames(const std::string& file, int first, int last, Sets sets) {
  sets.push_back({"/integrator", "trc"});
  sets.push_back({"/trc/gradients", "extrapolated"});
  sets.push_back({"/ic/further_bounces", "cache"});
  sets.push_back({"/frames/start", first});
  sets.push_back({"/frames/end", last});
  Seq seq(file, sets);
  std::vector<FrameStats> out;
  for (int f = first; f <= last; ++f) {
    out.emplace_back();
    seq.frame(f, &out.back());
  }
  return out;
}
}  // namespace

TEST(SecondaryCache, TrcCarriesEveryRecordWhenNothingChanges) {
  // The furnace does not move: re-estimated from its kept hits, every
  // secondary record's E is the one it was born with (tau = 1 exactly), so
  // all of them are carried, none ends and none is made again.
  std::vector<FrameStats> st =
      trc_frames(kFurnace, 0, 2, {{"/spp", 2}, {"/ic/hemisphere_m", 16}, {"/ic/hemisphere_n", 16}});
  ASSERT_GT(stat(st[0], "secondary_records"), 10);
  for (int f : {1, 2}) {
    EXPECT_EQ(stat(st[size_t(f)], "secondary_carried"), stat(st[0], "secondary_records"));
    EXPECT_EQ(stat(st[size_t(f)], "secondary_ended"), 0);
    EXPECT_EQ(stat(st[size_t(f)], "secondary_made"), 0);
  }
}

TEST(SecondaryCache, TrcEndsTheRecordsWhoseLightMoved) {
  // moving_light: the lamp moves every frame, so records whose light changed
  // by a_t end and are made again where a gather needs them; far ones stay.
  const std::string kMovingLight =
      std::string(TRC_SOURCE_DIR) + "/scenes/moving_light/moving_light.trc.json";
  std::vector<FrameStats> st = trc_frames(kMovingLight, 40, 41,
                                          {{"/resolution", Json::array({48, 36})},
                                           {"/spp", 2},
                                           {"/ic/hemisphere_m", 16},
                                           {"/ic/hemisphere_n", 16}});
  double born = stat(st[0], "secondary_records");
  ASSERT_GT(born, 10);
  EXPECT_GT(stat(st[1], "secondary_ended"), 0.1 * born);
  EXPECT_EQ(stat(st[1], "secondary_ended") + stat(st[1], "secondary_carried"), born);
}
