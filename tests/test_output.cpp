// Output files: EXR layers and metadata, atomic writes, NaN refusal, resume,
// and the built-in OCIO display transform.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "gltf_builder.h"
#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/film/color.h"
#include "renderer/film/image_io.h"
#include "renderer/render/session.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;
namespace fs = std::filesystem;

namespace {
int run_trc(const std::string& args) {
  int rc = std::system((std::string(TRC_BINARY) + " " + args + " > /dev/null 2>&1").c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}
std::string cube() {
  return std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
}
}  // namespace

TEST(Output, NonFiniteFilmIsRefusedAndNothingIsWritten) {
  std::string dir = temp_dir("out_nan");
  Film film(4, 4);
  film.indirect[5] = Color(0, std::nanf(""), 0);
  try {
    write_exr(dir + "/f.exr", film, {}, true);
    ADD_FAILURE() << "no error";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("indirect (1, 1)"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::is_empty(dir));  // neither the frame nor a temporary
}

TEST(Output, ExrRoundTripWithLayersAndMetadata) {
  std::string dir = temp_dir("out_exr");
  Film film(3, 2);
  film.beauty[4] = Color(1, 2, 3);
  film.direct[4] = Color(0.5f, 1, 1.5f);
  film.depth[4] = 12345.678f;
  ImageMetadata meta;
  meta.strings = {{"trc/scene", "x.gltf"}};
  meta.floats = {{"trc/frame", 7}};
  write_exr(dir + "/f.exr", film, meta, true);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()),
            1);  // no temporary left
  ImageData img = read_image(dir + "/f.exr");
  EXPECT_EQ(img.width, 3);
  for (const char* c : {"R", "G", "B", "direct.R", "indirect.G", "albedo.B", "normal.X", "depth.Z"})
    EXPECT_GE(img.channel(c), 0) << c;
  EXPECT_EQ(img.at(1, 1, img.channel("B")), 3.f);
  EXPECT_EQ(img.at(1, 1, img.channel("direct.R")), 0.5f);
  EXPECT_EQ(img.at(1, 1, img.channel("depth.Z")), 12345.678f);  // depth stays float in a half file
  EXPECT_EQ(img.attributes["trc/scene"], "x.gltf");
  EXPECT_EQ(img.attributes["trc/frame"], "7");
}

TEST(Output, BuiltinDisplayTransformIsSrgb) {
  DisplayTransform t;
  std::vector<float> rgb = {0.18f, 1.0f, 4.0f, 0.0f, 0.0031308f, 0.5f};
  t.apply(rgb, 2, 1);
  EXPECT_NEAR(rgb[0], 0.4614f, 2e-3f);  // sRGB encoding of 18% grey
  EXPECT_NEAR(rgb[1], 1.0f, 1e-4f);
  EXPECT_NEAR(rgb[2], 1.0f, 1e-4f);  // clipped
  EXPECT_NEAR(rgb[3], 0.0f, 1e-6f);
  EXPECT_NEAR(rgb[4], 0.04045f, 2e-3f);  // the linear segment's end
  EXPECT_NEAR(rgb[5], 0.7354f, 2e-3f);
}

TEST(Output, TinyCubeRenderThroughCli) {
  std::string dir = temp_dir("out_cube");
  ASSERT_EQ(run_trc("render " + cube() + " --frames 3-4 --resolution 32x24 --spp 2 --output " +
                    dir + "/c.####.exr"),
            0);
  for (int f : {3, 4}) {
    std::string p = dir + "/c.000" + std::to_string(f) + ".exr";
    ASSERT_TRUE(fs::exists(p)) << p;
    EXPECT_TRUE(fs::exists(dir + "/c.000" + std::to_string(f) + ".png"));
    ImageData img = read_image(p);
    EXPECT_EQ(img.width, 32);
    EXPECT_EQ(img.height, 24);
    std::vector<std::string> want = {"R",          "G",        "B",          "direct.R",
                                     "direct.G",   "direct.B", "indirect.R", "indirect.G",
                                     "indirect.B", "albedo.R", "albedo.G",   "albedo.B",
                                     "normal.X",   "normal.Y", "normal.Z",   "depth.Z"};
    for (const std::string& c : want) EXPECT_GE(img.channel(c), 0) << c;
    double sum = 0, ind = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        for (size_t c = 0; c < img.channels.size(); ++c)
          ASSERT_TRUE(std::isfinite(img.at(x, y, int(c))));
        sum += img.at(x, y, img.channel("R"));
        ind += img.at(x, y, img.channel("indirect.G"));
      }
    EXPECT_GT(sum / (32 * 24), 0.05);  // lit, not black
    EXPECT_GT(ind, 0.0);               // light bounces
    EXPECT_EQ(img.attributes["trc/frame"], std::to_string(f));
    EXPECT_EQ(img.attributes["trc/integrator"], "path");
  }
}

TEST(Output, ResumeSkipsFinishedFramesWithoutRewriting) {
  std::string dir = temp_dir("out_resume");
  std::string out = " --resolution 16x12 --spp 1 --no-preview --output " + dir + "/r.####.exr";
  ASSERT_EQ(run_trc("render " + cube() + " --frames 0-0" + out), 0);
  auto t0 = fs::last_write_time(dir + "/r.0000.exr");
  auto size0 = fs::file_size(dir + "/r.0000.exr");
  ASSERT_EQ(run_trc("render " + cube() + " --frames 0-2 --resume --seed 9" + out), 0);
  EXPECT_EQ(fs::last_write_time(dir + "/r.0000.exr"), t0);
  EXPECT_EQ(fs::file_size(dir + "/r.0000.exr"), size0);
  EXPECT_TRUE(fs::exists(dir + "/r.0001.exr"));
  EXPECT_TRUE(fs::exists(dir + "/r.0002.exr"));
}

namespace {
// A 3-frame path-traced job writing into `dir`, on `threads` threads.
TestJob three_frames(const std::string& dir, int threads) {
  return TestJob(cube(), {{"/integrator", "path"},
                          {"/resolution", Json::array({16, 12})},
                          {"/spp", 1},
                          {"/frames/start", 0},
                          {"/frames/end", 2},
                          {"/threads", threads},
                          {"/output/preview", false},
                          {"/output/path", dir + "/w.####.exr"}});
}
std::vector<float> pixels(const std::string& path) {
  ImageData img = read_image(path);
  return img.pixels;
}
}  // namespace

TEST(Output, FramesWrittenWhileTheNextRendersAreTheOnesOneThreadWrites) {
  // Two threads: each frame's files are written while the next one renders.
  std::string a = temp_dir("out_overlap"), b = temp_dir("out_serial");
  for (const auto& [dir, threads] : {std::pair{a, 2}, std::pair{b, 1}}) {
    TestJob j = three_frames(dir, threads);
    auto in = create_integrator(j.settings);
    Session session(j.scene, j.job, j.settings);
    EXPECT_EQ(session.run(*in, true), 3);
  }
  for (const char* f : {"/w.0000.exr", "/w.0001.exr", "/w.0002.exr"}) {
    std::vector<float> pa = pixels(a + f), pb = pixels(b + f);
    ASSERT_EQ(pa.size(), 16u * 12u * 16u) << f;
    EXPECT_EQ(pa, pb) << f;
  }
  EXPECT_NE(pixels(a + "/w.0000.exr"), pixels(a + "/w.0001.exr"));  // the cube moved
}

TEST(Output, AFailedWriteStopsTheJobAndKeepsTheFramesBefore) {
  // Frame 1's temporary file cannot be created (a folder holds its name), so
  // its write fails on the writer thread while frame 2 renders: the job
  // throws naming frame 1, frame 0 stays whole, and frame 2 is not published.
  std::string dir = temp_dir("out_failed_write");
  TestJob j = three_frames(dir, 2);
  fs::create_directories(temporary_name(dir + "/w.0001.exr"));
  auto in = create_integrator(j.settings);
  Session session(j.scene, j.job, j.settings);
  std::string msg;
  try {
    session.run(*in, true);
  } catch (const RenderError& e) {
    msg = e.what();
  }
  EXPECT_NE(msg.find("w.0001.exr"), std::string::npos) << msg;
  EXPECT_EQ(pixels(dir + "/w.0000.exr").size(), 16u * 12u * 16u);
  EXPECT_FALSE(fs::exists(dir + "/w.0001.exr"));
  EXPECT_FALSE(fs::exists(dir + "/w.0002.exr"));
}

TEST(Output, OcioEnvironmentOverridesTheBuiltinConfig) {
  // A config whose default view is Raw: values pass through unchanged.
  std::string dir = temp_dir("ocio_env");
  std::string cfg = builtin_ocio_config();
  size_t at = cfg.find("    - !<View> {name: Standard, colorspace: sRGB}\n");
  ASSERT_NE(at, std::string::npos);
  cfg.erase(at, std::string("    - !<View> {name: Standard, colorspace: sRGB}\n").size());
  cfg.replace(cfg.find("active_views: [Standard, Raw]"), 29, "active_views: [Raw]");
  std::ofstream(dir + "/raw.ocio") << cfg;
  setenv("OCIO", (dir + "/raw.ocio").c_str(), 1);
  DisplayTransform t;
  unsetenv("OCIO");
  std::vector<float> rgb = {0.18f, 0.5f, 2.0f};
  t.apply(rgb, 1, 1);
  EXPECT_FLOAT_EQ(rgb[0], 0.18f);
  EXPECT_FLOAT_EQ(rgb[2], 2.0f);
  EXPECT_NE(t.description().find("raw.ocio"), std::string::npos);
}

TEST(Output, InfoDescribesTheScene) {
  std::string dir = temp_dir("info");
  int rc = std::system(
      (std::string(TRC_BINARY) + " info " + cube() + " > " + dir + "/info.txt 2>&1").c_str());
  ASSERT_TRUE(WIFEXITED(rc) && WEXITSTATUS(rc) == 0);
  std::ifstream in(dir + "/info.txt");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  for (const char* want : {"triangles   24 (2 emissive)", "materials   5", "lights      0 punctual",
                           "cameras     1", "animated    1 nodes cube", "frames 0-400 at 25 fps",
                           "job         frames 0-399, 320x240, integrator path"})
    EXPECT_NE(text.find(want), std::string::npos) << want << "\n" << text;
  // Whether a GPU context can be made, said once (not also as the context's log line).
  size_t gpu = text.find("\ngpu         ");
  EXPECT_NE(gpu, std::string::npos) << text;
  EXPECT_EQ(text.find("\ngpu         ", gpu + 1), std::string::npos) << text;
  EXPECT_EQ(text.find("GPU: "), std::string::npos) << text;
}
