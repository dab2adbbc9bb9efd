// The farm's plan and job scripts, without Slurm: segments and chunks cover
// the shot once and never straddle a seam; the scripts are plain bash that
// another scheduler (here: a loop) can run, giving the frames a one-process
// shading of each segment gives. tests/farm/test_farm.sh runs the real cluster.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "gltf_builder.h"
#include "renderer/core/error.h"
#include "renderer/farm/farm_job.h"
#include "renderer/film/image_io.h"
#include "test_job.h"

using namespace trc;
using namespace trc::farm;
namespace fs = std::filesystem;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";

FarmJob shot(int first, int last, int chunk, int segment, int overlap) {
  FarmJob j;
  j.scene = kCube;
  j.dir = "/farm";
  j.first = first;
  j.last = last;
  j.chunk = chunk;
  j.segment = segment;
  j.overlap = overlap;
  j.record = true;
  return j;
}

int sh(const std::string& cmd) {
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

}  // namespace

TEST(FarmPlan, SegmentsAndChunksCoverTheShotOnceWithoutStraddlingASeam) {
  FarmJob j = shot(0, 99, 15, 40, 10);
  auto segs = segments(j);
  ASSERT_EQ(segs.size(), 3u);
  EXPECT_EQ(segs[0].first, 0);
  EXPECT_EQ(segs[0].record_first, 0);  // the shot's start needs no warm-up
  EXPECT_EQ(segs[1].first, 40);
  EXPECT_EQ(segs[1].record_first, 30);
  EXPECT_EQ(segs[2].last, 99);
  EXPECT_EQ(segs[2].record_first, 70);
  EXPECT_EQ(segs[1].cache, "/farm/cache/segment_1.trccache");
  std::vector<int> seen(100, 0);
  for (const Chunk& c : chunks(j)) {
    const Segment& s = segs[size_t(c.segment)];
    EXPECT_GE(c.first, s.first);
    EXPECT_LE(c.last, s.last);
    EXPECT_LE(c.last - c.first + 1, 15);
    for (int f = c.first; f <= c.last; ++f) ++seen[size_t(f)];
  }
  for (int f = 0; f < 100; ++f) EXPECT_EQ(seen[size_t(f)], 1) << "frame " << f;
  EXPECT_EQ(chunks(j).size(), 8u);  // 40 = 15+15+10, twice, then 20 = 15+5

  // One segment: one cache file beside the others; an overlap larger than the
  // shot's start is clamped to it.
  FarmJob one = shot(5, 12, 4, 0, 10);
  ASSERT_EQ(segments(one).size(), 1u);
  EXPECT_EQ(segments(one)[0].cache, "/farm/cache/records.trccache");
  EXPECT_EQ(segments(one)[0].record_first, 5);
  EXPECT_EQ(segments(shot(5, 30, 4, 10, 20))[1].record_first, 5);
  one.record = false;
  EXPECT_EQ(segments(one)[0].cache, "");
}

TEST(FarmPlan, BadJobsAreRefusedByFlag) {
  auto refused = [](FarmJob j, const std::string& flag) {
    try {
      validate(j);
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), flag) << e.what();
      return;
    }
    ADD_FAILURE() << "no error for " << flag;
  };
  refused(shot(0, 9, 0, 0, 0), "--chunk");
  refused(shot(9, 0, 1, 0, 0), "--frames");
  refused(shot(0, 9, 1, 0, -1), "--overlap");
  FarmJob no_record = shot(0, 9, 1, 5, 0);
  no_record.record = false;
  refused(no_record, "--segment");
  EXPECT_NO_THROW(validate(shot(0, 9, 1, 5, 2)));
}

TEST(FarmPlan, ArrayListsAndQuoting) {
  EXPECT_EQ(array_list({0, 1, 2, 5, 7, 8}), "0-2,5,7-8");
  EXPECT_EQ(array_list({3}), "3");
  EXPECT_EQ(array_list({}), "");
  EXPECT_EQ(shell_quote("/a/b.exr"), "/a/b.exr");
  for (std::string s : {"f.####.exr", "a b", "it's", "$HOME;rm -rf x", "/set=[1,2]", ""}) {
    std::string out = testing::TempDir() + "/quoted.txt";
    ASSERT_EQ(sh("printf %s " + shell_quote(s) + " > " + out), 0) << s;
    EXPECT_EQ(slurp(out), s);
  }
}

TEST(FarmPlan, JobDescriptionRoundTripsAndBadOnesNameTheFile) {
  FarmJob j = shot(3, 40, 7, 10, 4);
  j.render_args = {"--resolution", "32x24"};
  j.sbatch = {"--mem=2G"};
  FarmJob k = farm_job_from_json(to_json(j), "farm.json");
  EXPECT_EQ(to_json(k), to_json(j));
  nlohmann::json bad = to_json(j);
  bad.erase("chunk");
  try {
    farm_job_from_json(bad, "/x/farm.json");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "/x/farm.json");
  }
}

// The scripts as another scheduler would run them: a loop setting
// SLURM_ARRAY_TASK_ID. Two record segments with a warm-up, four chunks.
TEST(FarmScripts, RunByHandTheyGiveTheFramesOfOneProcessPerSegment) {
  std::string dir = test::temp_dir("trc_farm_hand");
  std::string flags =
      " --integrator trc --resolution 32x24 --spp 1 --set /ic/hemisphere_m=12"
      " --set /ic/hemisphere_n=12 --set /trc/delta_max=4 --no-preview";
  std::string trc = std::string(TRC_BINARY);
  ASSERT_EQ(sh("cd " + dir + " && " + trc + " farm submit " + kCube +
               " --frames 0-9 --chunk 3 --segment 5" + " --overlap 2 --dir " + dir +
               "/farm --dry-run" + flags + " --output out/f.####.exr 2>/dev/null"),
            0);
  std::string jobs = dir + "/farm/jobs/";
  for (int s : {0, 1})
    ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=" + std::to_string(s) + " bash " + jobs +
                 "record.sbatch > /dev/null 2>&1"),
              0);
  nlohmann::json h1 = nlohmann::json::parse(slurp(dir + "/farm/farm.json"));
  EXPECT_TRUE(h1["submissions"].empty());  // a dry run submits nothing
  for (int t = 0; t < 4; ++t)
    ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=" + std::to_string(t) + " bash " + jobs +
                 "shade.sbatch > /dev/null 2>&1"),
              0);
  ASSERT_EQ(sh("bash " + jobs + "final.sbatch > /dev/null 2>&1"), 0);
  EXPECT_TRUE(fs::exists(dir + "/farm/tasks/final.ok"));
  EXPECT_NE(slurp(dir + "/farm/report.json").find("\"frames_done\": 10"), std::string::npos);
  // Segment 1 was recorded from frame 3 (two warm-up frames) and shades 5-9.
  ASSERT_EQ(sh(trc + " render " + kCube + " --frames 5-9 --cache " + dir +
               "/farm/cache/segment_1.trccache" + flags + " --output " + dir +
               "/one/f.####.exr > /dev/null 2>&1"),
            0);
  for (int f = 5; f <= 9; ++f) {
    ImageData a = read_image(pattern_path(dir + "/out/f.####.exr", f));
    ImageData b = read_image(pattern_path(dir + "/one/f.####.exr", f));
    EXPECT_EQ(a.pixels, b.pixels) << "frame " << f;
  }
  // A task whose frames are all there rewrites none of them (resume).
  auto before = fs::last_write_time(dir + "/out/f.0006.exr");
  ASSERT_EQ(sh("SLURM_ARRAY_TASK_ID=2 bash " + jobs + "shade.sbatch > /dev/null 2>&1"), 0);
  EXPECT_EQ(fs::last_write_time(dir + "/out/f.0006.exr"), before);
  // The check job fails, naming the frame, when one is lost.
  fs::remove(dir + "/out/f.0004.exr");
  EXPECT_EQ(sh(trc + " farm check " + dir + "/farm > " + dir + "/check.log 2>&1"), 1);
  EXPECT_NE(slurp(dir + "/check.log").find("f.0004.exr"), std::string::npos)
      << slurp(dir + "/check.log");
}

TEST(FarmScripts, SubmitRefusesWhatTheFarmOwnsAndAnotherJobInTheSameFolder) {
  std::string dir = test::temp_dir("trc_farm_refuse");
  std::string trc = std::string(TRC_BINARY);
  std::string base = trc + " farm submit " + kCube + " --frames 0-3 --dir " + dir +
                     "/farm --dry-run --output " + dir + "/f.####.exr";
  EXPECT_EQ(sh(base + " --resume 2>/dev/null"), 2);
  EXPECT_EQ(sh(base + " --threads 4 2>/dev/null"), 2);
  EXPECT_EQ(sh(base + " --set /frames/start=2 2>/dev/null"), 2);
  EXPECT_EQ(sh(base + " --chunk 0 2>/dev/null"), 2);
  EXPECT_EQ(sh(base + " --segment 2 --integrator path 2>/dev/null"), 2);
  ASSERT_EQ(sh(base + " --chunk 2 2>/dev/null"), 0);
  EXPECT_EQ(sh(base + " --chunk 2 2>/dev/null"), 0);  // the same job again
  EXPECT_EQ(sh(base + " --chunk 3 2> " + dir + "/err.txt"), 2);
  std::string err = slurp(dir + "/err.txt");
  EXPECT_NE(err.find(dir + "/farm/farm.json"), std::string::npos) << err;
  EXPECT_NE(err.find("/job/chunk"), std::string::npos) << err;
}
