// Interpolated temporal gradients: the record pass, its cache file and the
// shading pass. Shading from the file gives the one-process pixels for any
// subset of frames; bad files are refused without touching any frame; the
// gradients lower flicker against the path-traced reference; records keep
// their locations; long runs stay bounded.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "cache/cache_file.h"
#include "gltf_builder.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/error.h"
#include "renderer/film/image_io.h"
#include "renderer/film/metrics.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;
namespace fs = std::filesystem;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
const std::string kGlossy = std::string(TRC_SOURCE_DIR) + "/scenes/glossy_box/glossy_box.trc.json";

int run_trc(const std::string& args) {
  int rc = std::system((std::string(TRC_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string flags(const std::string& out) {
  return " --integrator trc --resolution 32x24 --spp 1 --set /ic/hemisphere_m=12 --set "
         "/ic/hemisphere_n=12"
         " --set /trc/delta_max=4 --no-preview --output " +
         out + "/f.####.exr";
}

}  // namespace

TEST(TemporalPasses, RecordsCommandMakesTheRadianceRecordsTheRenderAsksFor) {
  // `trc records` on a job with /trc/radiance: its file must serve `trc render --cache` of that
  // job.
  std::string d = temp_dir("trc_records_radiance");
  std::string job = kGlossy + " --frames 40-42" + flags(d) + " --set /trc/radiance=true";
  ASSERT_EQ(run_trc("records " + job), 0);
  ASSERT_EQ(run_trc("render " + job + " --cache " + d + "/records.trccache"), 0);
  EXPECT_TRUE(fs::exists(d + "/f.0042.exr"));
}

TEST(TemporalPasses, ShadingFromTheCacheFileMatchesTheOneProcessRun) {
  std::string a = temp_dir("trc_one") + "/not/yet",
              b = temp_dir("trc_file");  // folders made as needed
  ASSERT_EQ(run_trc("render " + kCube + " --frames 20-29" + flags(a)), 0);
  ASSERT_TRUE(fs::exists(a + "/records.trccache"));
  // Any subset of frames, from the file and the scene alone.
  ASSERT_EQ(run_trc("render " + kCube + " --frames 23-25" + flags(b) + " --cache " + a +
                    "/records.trccache"),
            0);
  // The record pass alone, from the CLI, writes the same file.
  std::string c = temp_dir("trc_records");
  ASSERT_EQ(run_trc("records " + kCube + " --frames 20-29" + flags(c)), 0);
  std::ifstream f1(a + "/records.trccache", std::ios::binary),
      f2(c + "/records.trccache", std::ios::binary);
  std::string s1((std::istreambuf_iterator<char>(f1)), {}),
      s2((std::istreambuf_iterator<char>(f2)), {});
  EXPECT_EQ(s1.substr(s1.find("\"records\"")), s2.substr(s2.find("\"records\"")));  // same records
  for (int f : {23, 24, 25}) {
    std::string name = "/f.00" + std::to_string(f) + ".exr";
    ImageData x = read_image(a + name), y = read_image(b + name);
    ASSERT_EQ(x.pixels.size(), y.pixels.size());
    EXPECT_EQ(x.pixels, y.pixels) << "frame " << f;
  }
  EXPECT_FALSE(fs::exists(b + "/f.0022.exr"));
}

TEST(TemporalPasses, BadCacheFilesAreRefusedAndNothingIsOverwritten) {
  std::string dir = temp_dir("trc_bad");
  ASSERT_EQ(run_trc("render " + kCube + " --frames 0-3" + flags(dir)), 0);
  std::string cache = dir + "/records.trccache";
  std::ifstream in(cache, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), {});
  auto expect_refused = [&](const std::string& file, const std::string& scene,
                            const std::string& what) {
    auto before = fs::last_write_time(dir + "/f.0002.exr");
    std::string log = dir + "/log.txt";
    std::string cmd = std::string(TRC_BINARY) + " render " + scene + " --frames 2-2" + flags(dir) +
                      " --set /trc/cache_in=" + file + " > " + log + " 2>&1";
    int rc = std::system(cmd.c_str());
    EXPECT_EQ(WEXITSTATUS(rc), 2) << what;
    std::ifstream l(log);
    std::string text((std::istreambuf_iterator<char>(l)), {});
    EXPECT_NE(text.find(file), std::string::npos) << text;
    EXPECT_NE(text.find(what), std::string::npos) << text;
    EXPECT_EQ(fs::last_write_time(dir + "/f.0002.exr"), before);  // the frame was not rewritten
  };
  std::ofstream(dir + "/truncated.trccache", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  expect_refused(dir + "/truncated.trccache", kCube, "truncated or corrupt");
  std::string other = bytes;
  other[8] = 7;  // version 7
  std::ofstream(dir + "/version.trccache", std::ios::binary) << other;
  expect_refused(dir + "/version.trccache", kCube, "version 7");
  expect_refused(cache, kGlossy, "another scene");
  std::ofstream(dir + "/junk.trccache") << "hello";
  expect_refused(dir + "/junk.trccache", kCube, "not a trc cache file");
  EXPECT_THROW(read_cache_file(dir + "/missing.trccache"), InputError);
}

TEST(TemporalPasses, ReferenceWithTheSameSamplesEveryFrameIsStillWhereTheSceneIs) {
  // Two frames of cube_in_a_box: with common random numbers, a pixel whose
  // paths never meet the moving cube is bit-equal in both; without, none is.
  auto equal_share = [](bool same) {
    TestJob j(kCube, {{"/integrator", "path"},
                      {"/resolution", Json::array({16, 12})},
                      {"/spp", 4},
                      {"/frames/start", 0},
                      {"/frames/end", 1},
                      {"/sampler/same_every_frame", same}});
    auto pt = create_integrator(j.settings);
    std::vector<Film> f = j.render_all(*pt);
    int equal = 0, lit = 0;  // among pixels with indirect light (not the background or the lamp)
    for (size_t i = 0; i < f[0].indirect.size(); ++i) {
      if (is_black(f[0].indirect[i])) continue;
      ++lit;
      equal += f[0].indirect[i] == f[1].indirect[i];
    }
    return double(equal) / double(std::max(1, lit));
  };
  double with = equal_share(true), without = equal_share(false);
  std::printf("pixels equal in frames 0 and 1: %.0f %% with the same samples, %.0f %% without\n",
              100 * with, 100 * without);
  EXPECT_GT(with, 0.3);
  EXPECT_LT(without, 0.05);
}

TEST(TemporalPasses, TemporalCachingLowersFlicker) {
  // 40 frames of cube_in_a_box at the paper's settings (25 fps, a_t 0.05,
  // delta_max 20), against a 512-spp path-traced reference drawn with the same
  // random numbers every frame (a still region is then still in the
  // reference, so its own noise does not swamp the metric); flicker on the
  // indirect AOV.
  std::vector<std::pair<std::string, Json>> base = {
      {"/resolution", Json::array({40, 30})},
      {"/frames/start", 100},
      {"/frames/end", 139},
      {"/spp", 1},
      {"/ic/hemisphere_m", 32},
      {"/ic/hemisphere_n", 32},
      {"/trc/delta_max", 20},
      {"/trc/a_t", 0.05},
      {"/trc/cache_file", temp_dir("trc_flicker") + "/r.trccache"}};
  // Indirect AOV averaged over 4x4 blocks: what is left of the reference's
  // noise where the cube changes the light.
  auto ind = [](const std::vector<Film>& films) {
    std::vector<std::vector<Color>> out;
    for (const Film& f : films) {
      std::vector<Color> blocks;
      for (int by = 0; by + 4 <= f.height; by += 4)
        for (int bx = 0; bx + 4 <= f.width; bx += 4) {
          Color s(0);
          for (int y = by; y < by + 4; ++y)
            for (int x = bx; x < bx + 4; ++x) s += f.indirect[f.index(x, y)];
          blocks.push_back(s / 16.f);
        }
      out.push_back(blocks);
    }
    return out;
  };
  auto sets = base;
  sets.push_back({"/spp", 512});
  sets.push_back({"/sampler/same_every_frame", true});
  TestJob ref(kCube, sets);
  auto pt = create_integrator(ref.settings);
  auto r = ind(ref.render_all(*pt));
  std::map<std::string, double> flick;
  for (const char* mode : {"none", "extrapolated", "interpolated"}) {
    auto s2 = base;
    s2.push_back({"/integrator", "trc"});
    s2.push_back({"/trc/gradients", mode});
    TestJob j(kCube, s2);
    auto in = create_integrator(j.settings);
    flick[mode] = metrics::flicker(ind(j.render_all(*in)), r);
  }
  for (bool same : {false, true}) {
    auto s3 = base;
    s3.push_back({"/integrator", "ic"});
    s3.push_back({"/sampler/same_every_frame", same});
    TestJob j(kCube, s3);
    auto in = create_integrator(j.settings);
    flick[same ? "ic same samples" : "per-frame ic"] = metrics::flicker(ind(j.render_all(*in)), r);
  }
  for (auto& [k, v] : flick) std::printf("flicker %-15s %.4f\n", k.c_str(), v);
  // Measured: per-frame ic (new samples every frame, the paper's) 0.0383, ic
  // with the same samples 0.0017, none 0.0017, extrapolated 0.0027,
  // interpolated 0.0014. Records that live across frames flicker far less
  // than records made anew with new samples every frame; interpolated
  // gradients follow the light between a record and its replacement, and
  // flicker less than none. Per-frame records drawn with the same stream
  // every frame are the same where nothing changed, and flicker as little.
  EXPECT_LT(flick["none"], 0.5 * flick["per-frame ic"]);
  EXPECT_LT(flick["interpolated"], 0.96 * flick["none"]);
  // (Before, ic's records took new streams every frame even with the same
  // samples: 0.0109, 0.28 of it.)
  EXPECT_LT(flick["ic same samples"], 0.1 * flick["per-frame ic"]);
}

TEST(TemporalPasses, ReplacementsKeepTheirLocationOnMovingObjects) {
  TestJob j(kCube, {{"/integrator", "trc"},
                    {"/resolution", Json::array({64, 48})},
                    {"/frames/start", 0},
                    {"/frames/end", 23},
                    {"/spp", 1},
                    {"/ic/hemisphere_m", 12},
                    {"/ic/hemisphere_n", 12},
                    {"/trc/delta_max", 3},
                    {"/trc/cache_file", ""},
                    {"/output/path", temp_dir("trc_loc") + "/f.####.exr"}});
  TemporalCacheIntegrator trc(ic_params(j.settings), trc_params(j.settings, j.job));
  Session session(j.scene, j.job, j.settings);
  trc.record_pass(0, 23, [&](int f) { return session.frame(f); });
  // Versions of one slot follow each other end to end, at one location (paper Fig. 5).
  std::map<uint32_t, std::vector<const RecordVersion*>> by_slot;
  for (const RecordVersion& v : trc.versions()) by_slot[v.slot].push_back(&v);
  int chains = 0, parts = 0;
  for (auto& [slot, vs] : by_slot) {
    std::sort(vs.begin(), vs.end(), [](auto* a, auto* b) { return a->born < b->born; });
    for (size_t i = 1; i < vs.size(); ++i) {
      EXPECT_GE(vs[i]->born, vs[i - 1]->end);  // one version of a slot at a time
      if (vs[i]->continues) {
        EXPECT_EQ(vs[i]->born, vs[i - 1]->end);
        EXPECT_EQ(vs[i]->record.p, vs[i - 1]->record.p);
        // The same life after neighbour clamping shrank it: smaller, and on the same line.
        EXPECT_LT(vs[i]->record.R, vs[i - 1]->record.R);
        EXPECT_NEAR(vs[i - 1]->at(vs[i]->born).E.x, vs[i]->record.E.x,
                    1e-5f + 1e-5f * vs[i]->record.E.x);
        EXPECT_EQ(vs[i]->gE, vs[i - 1]->gE);
        ++parts;
        continue;
      }
      if (!vs[i]->replaces) continue;  // the slot was freed and reused elsewhere
      EXPECT_EQ(vs[i]->born, vs[i - 1]->end);
      EXPECT_EQ(vs[i]->record.p, vs[i - 1]->record.p);
      EXPECT_EQ(vs[i]->record.n, vs[i - 1]->record.n);
      EXPECT_TRUE(std::isfinite(vs[i]->record.E.x + vs[i]->gE.x));
      // Interpolated gradients: the predecessor reaches its successor's value.
      const RecordVersion& k = *vs[i - 1];
      Color reached = k.at(vs[i]->born).E;
      EXPECT_NEAR(reached.x, vs[i]->record.E.x, 1e-4f + 1e-4f * vs[i]->record.E.x);
      ++chains;
    }
    for (auto* v : vs) EXPECT_LE(v->end - v->born, 3);
  }
  EXPECT_GT(chains, 10);
  std::printf("%d replacement chains, %d lives continued after shrinking\n", chains, parts);
}

TEST(TemporalPasses, SevenHundredFiftyFramesStayBounded) {
  TestJob j(kCube, {{"/integrator", "trc"},
                    {"/resolution", Json::array({16, 12})},
                    {"/frames/start", 0},
                    {"/frames/end", 749},
                    {"/spp", 1},
                    {"/ic/hemisphere_m", 6},
                    {"/ic/hemisphere_n", 6},
                    {"/trc/gradients", "extrapolated"}});
  auto in = create_integrator(j.settings);
  Session session(j.scene, j.job, j.settings);
  size_t lo = SIZE_MAX, hi = 0;
  double bytes_hi = 0;
  for (int f = 0; f < 750; ++f) {
    FrameStats st;
    session.render(*in, session.frame(f), st);
    double alive = 0, bytes = 0, hit_bytes = 0;
    for (auto& [k, v] : st.numbers) {
      if (k == "records_alive") alive = v;
      if (k == "record_bytes") bytes = v;
      if (k == "reprojection_hit_bytes") hit_bytes = v;
    }
    if (f >= 50)
      lo = std::min(lo, size_t(alive)), hi = std::max(hi, size_t(alive)),
      bytes_hi = std::max(bytes_hi, bytes);
    EXPECT_LT(hit_bytes, 1e7) << f;
  }
  EXPECT_LT(double(hi), 2.0 * double(lo) + 10);
  EXPECT_LT(bytes_hi,
            400.0 * double(hi) + 65536);  // memory follows the records alive, not the frame count
}
