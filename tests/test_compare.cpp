// Metrics against hand-computed values on small synthetic images, and
// `trc compare` end to end: summary, images, and refused inputs.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gltf_builder.h"
#include "renderer/film/compare.h"
#include "renderer/film/image_io.h"
#include "renderer/film/metrics.h"

using namespace trc;
using namespace trc::test;
namespace fs = std::filesystem;

namespace {
std::vector<Color> image(float v, size_t n = 16) {
  return std::vector<Color>(n, Color(v));
}

void write_frame(const std::string& path, int w, int h, float beauty, float indirect) {
  Film f(w, h);
  for (size_t i = 0; i < f.pixel_count(); ++i) {
    f.beauty[i] = Color(beauty + 0.01f * float(i % 3));
    f.indirect[i] = Color(indirect);
  }
  write_exr(path, f, {}, false);
}

int run(const std::string& args, const std::string& log) {
  int rc = std::system((std::string(TRC_BINARY) + " " + args + " > " + log + " 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string slurp(const std::string& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
}  // namespace

TEST(Metrics, KnownShiftGivesKnownRmse) {
  EXPECT_NEAR(metrics::rmse(image(0.6f), image(0.5f)), 0.1, 1e-6);
  EXPECT_NEAR(metrics::rel_mse(image(0.6f), image(0.5f)), 0.01 / (0.25 + 0.01), 1e-6);
  EXPECT_EQ(metrics::rmse(image(0.5f), image(0.5f)), 0.0);
}

TEST(Metrics, ConstantOffsetGivesNoFlicker) {
  std::vector<std::vector<Color>> r, x;
  for (int t = 0; t < 5; ++t) {
    r.push_back(image(0.5f + 0.1f * float(t)));
    x.push_back(image(0.7f + 0.1f * float(t)));  // off by 0.2 everywhere, every frame
  }
  EXPECT_NEAR(metrics::flicker(x, r), 0.0, 1e-6);
}

TEST(Metrics, AlternatingNoiseGivesItsFlicker) {
  // x_t = r + (-1)^t e: every difference is off by 2e; flicker = 2e / mean(r).
  const float e = 0.05f;
  std::vector<std::vector<Color>> r, x;
  for (int t = 0; t < 6; ++t) {
    r.push_back(image(0.5f));
    x.push_back(image(0.5f + (t % 2 ? e : -e)));
  }
  EXPECT_NEAR(metrics::flicker(x, r), 2 * e / 0.5, 1e-5);
}

TEST(Compare, SequenceSummaryAndImages) {
  std::string dir = temp_dir("compare");
  for (int f = 3; f <= 5; ++f) {
    write_frame(pattern_path(dir + "/res.####.exr", f), 6, 4, 0.6f, 0.3f + 0.01f * float(f));
    write_frame(pattern_path(dir + "/ref.####.exr", f), 6, 4, 0.5f, 0.3f);
  }
  ASSERT_EQ(run("compare " + dir + "/res.####.exr " + dir + "/ref.####.exr --frames 3-5 --out " +
                    dir + "/cmp",
                dir + "/log.txt"),
            0)
      << slurp(dir + "/log.txt");
  auto s = nlohmann::json::parse(slurp(dir + "/cmp/summary.json"));
  ASSERT_EQ(s["per_frame"].size(), 3u);
  EXPECT_NEAR(s["per_frame"][0]["beauty"]["rmse"].get<double>(), 0.1, 1e-5);
  EXPECT_NEAR(s["per_frame"][1]["indirect"]["rmse"].get<double>(), 0.04, 1e-5);
  // The indirect result drifts by 0.01 a frame against a still reference: flicker 0.01 / 0.3.
  EXPECT_NEAR(s["overall"]["indirect"]["flicker"].get<double>(), 0.01 / 0.3, 1e-4);
  EXPECT_NEAR(s["overall"]["beauty"]["flicker"].get<double>(), 0.0, 1e-6);
  for (int f = 3; f <= 5; ++f) {
    ImageData side = read_image(pattern_path(dir + "/cmp/side.####.png", f));
    EXPECT_EQ(side.width, 18);  // result | reference | difference
    EXPECT_TRUE(fs::exists(pattern_path(dir + "/cmp/diff.####.png", f)));
  }
}

TEST(Compare, RefusesBadInputWithoutWriting) {
  std::string dir = temp_dir("compare_bad");
  write_frame(dir + "/a.0001.exr", 6, 4, 0.5f, 0.2f);
  write_frame(dir + "/b.0001.exr", 6, 4, 0.5f, 0.2f);
  write_frame(dir + "/a.0002.exr", 6, 4, 0.5f, 0.2f);
  write_frame(dir + "/small.exr", 3, 2, 0.5f, 0.2f);
  std::ofstream(dir + "/broken.exr") << "not an exr";
  // A NaN pixel (trc never writes one; another renderer might): made with oiiotool.
  ASSERT_EQ(std::system(("oiiotool " + dir + "/b.0001.exr --ch R,G,B --mulc nan -d float -o " +
                         dir + "/nan.0001.exr > /dev/null 2>&1")
                            .c_str()),
            0);
  ASSERT_EQ(std::system(("oiiotool --pattern constant:color=0.5 6x4 1 --chnames Y -o " + dir +
                         "/y.0001.exr > /dev/null 2>&1")
                            .c_str()),
            0);
  struct Case {
    std::string args, where;
  };
  std::vector<Case> cases = {
      {dir + "/a.####.exr " + dir + "/b.####.exr --frames 1-2",
       "b.0002.exr"},  // missing on one side
      {dir + "/a.0001.exr " + dir + "/small.exr", "differs from the reference"},
      {dir + "/broken.exr " + dir + "/b.0001.exr", "broken.exr"},
      {dir + "/nan.0001.exr " + dir + "/b.0001.exr", "nan.0001.exr"},  // names the file
      {dir + "/nan.0001.exr " + dir + "/b.0001.exr", "is not finite"},
      {dir + "/y.0001.exr " + dir + "/b.0001.exr",
       "has no R, G, B channels"},                                     // another channel set
      {dir + "/a.####.exr " + dir + "/b.####.exr", "needs --frames"},  // not frame 0 alone
  };
  for (const Case& c : cases) {
    std::string out = dir + "/out";
    int rc = run("compare " + c.args + " --out " + out, dir + "/log.txt");
    EXPECT_EQ(rc, 2) << c.args;
    EXPECT_NE(slurp(dir + "/log.txt").find(c.where), std::string::npos) << slurp(dir + "/log.txt");
    EXPECT_FALSE(fs::exists(out)) << "nothing is written on bad input";
  }
}
