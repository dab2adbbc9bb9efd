// Settings: validation, overrides, and documentation of every key.
#include <gtest/gtest.h>

#include <fstream>

#include "gltf_builder.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/render/job.h"

using namespace trc;
using namespace trc::test;

namespace {
std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(Settings, UnknownKeyIsAnErrorWithSuggestion) {
  std::string dir = temp_dir("settings_unknown");
  std::string p = write_settings(dir, {{"scene", "x.gltf"}, {"path", {{"max_bounce", 4}}}});
  std::string msg = error_of([&] { Settings::load(all_settings(), p); });
  EXPECT_NE(msg.find(p + ": /path/max_bounce: unknown setting"), std::string::npos) << msg;
  EXPECT_NE(msg.find("did you mean /path/max_bounces"), std::string::npos) << msg;
}

TEST(Settings, MovedSettingsNameTheirNewPlace) {
  std::string dir = temp_dir("settings_moved");
  std::string p = write_settings(dir, {{"scene", "x.gltf"}, {"path", {{"spp", 4}}}});
  std::string msg = error_of([&] { Settings::load(all_settings(), p); });
  EXPECT_NE(msg.find(p + ": /path/spp: setting moved to /spp"), std::string::npos) << msg;
  Settings s(all_settings(), "t.json");
  EXPECT_NE(error_of([&] { s.set("/ic/spp", 4, "t.json"); }).find("moved to /spp"),
            std::string::npos);
}

TEST(Settings, TypesAndRangesAreChecked) {
  Settings s(all_settings(), "t.json");
  EXPECT_NE(error_of([&] { s.set("/spp", 0, "t.json"); }).find("/spp: must be"), std::string::npos);
  EXPECT_NE(error_of([&] { s.set("/spp", 1.5, "t.json"); }).find("expected an integer"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.set("/output/pixel", "int8", "t.json"); }).find("not one of"),
            std::string::npos);
  EXPECT_NE(error_of([&] {
              s.set("/resolution", Json::array({0, 4}), "t.json");
            }).find("/resolution"),
            std::string::npos);
  EXPECT_NE(error_of([&] { s.set("/integrator", "magic", "t.json"); }).find("not one of"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { s.set("/spp", 64, "t.json"); }), "");
  EXPECT_EQ(s.get_int("/spp"), 64);
}

TEST(Settings, MissingSceneIsRequired) {
  Settings s(all_settings(), "t.json");
  EXPECT_NE(error_of([&] { Job::from(s); }).find("/scene: required setting is missing"),
            std::string::npos);
}

TEST(Settings, CommandLineTextOverridesFile) {
  std::string dir = temp_dir("settings_override");
  std::string p =
      write_settings(dir, {{"scene", "x.gltf"}, {"spp", 4}, {"output", {{"path", "a.####.exr"}}}});
  Settings s = Settings::load(all_settings(), p);
  s.set_text("/spp", "32", "command line");
  s.set_text("/output/path", "b/####.exr", "command line");
  s.set_text("/resolution", "[64,48]", "command line");
  Job j = Job::from(s);
  EXPECT_EQ(s.get_int("/spp"), 32);
  EXPECT_EQ(j.width, 64);
  EXPECT_EQ(j.frame_path(7), "b/0007.exr");
  EXPECT_EQ(j.scene, dir + "/x.gltf");  // relative to the settings file
}

TEST(Settings, FramePathPadsAndKeepsWiderNumbers) {
  Settings s(all_settings(), "t.json");
  s.set("/scene", "x.gltf", "t");
  s.set("/output/path", "out/f.##.exr", "t");
  s.set("/frames/end", 3, "t");
  Job j = Job::from(s);
  EXPECT_EQ(j.frame_path(3), "out/f.03.exr");
  EXPECT_EQ(j.frame_path(123), "out/f.123.exr");
  EXPECT_EQ(j.preview_path(3), "out/f.03.png");
  s.set("/output/path", "out/f.exr", "t");
  EXPECT_NE(error_of([&] { Job::from(s); }).find("/output/path"),
            std::string::npos);  // several frames, no '#'
}

TEST(Settings, ReadmeAndHelpDocumentEverySetting) {
  std::ifstream in(std::string(TRC_SOURCE_DIR) + "/README.md");
  std::string readme((std::istreambuf_iterator<char>(in)), {});
  ASSERT_FALSE(readme.empty());
  std::string help = all_settings().help_text();
  for (const SettingSpec& s : all_settings().all()) {
    EXPECT_NE(readme.find("`" + s.pointer + "`"), std::string::npos)
        << s.pointer << " missing from README";
    EXPECT_NE(help.find(s.pointer), std::string::npos) << s.pointer;
    EXPECT_FALSE(s.doc.empty()) << s.pointer;
  }
}
