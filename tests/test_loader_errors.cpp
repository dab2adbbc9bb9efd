// Every bad input names the file and the place in it, and the CLI exits 2
// before writing any frame.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>

#include "gltf_builder.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/render/job.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

GltfBuilder valid() {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  return b;
}

void expect_message(const std::string& msg, const std::string& file, const std::string& where) {
  EXPECT_NE(msg.find(file), std::string::npos) << msg;
  EXPECT_NE(msg.find(where), std::string::npos) << msg;
}

// Runs the trc binary; returns its exit status.
int run_trc(const std::string& args, const std::string& log) {
  std::string cmd = std::string(TRC_BINARY) + " " + args + " > " + log + " 2>&1";
  int rc = std::system(cmd.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

}  // namespace

TEST(LoaderErrors, MalformedJsonNamesLineAndColumn) {
  std::string dir = temp_dir("err_json");
  std::string p = dir + "/bad.gltf";
  std::ofstream(p) << "{\n  \"asset\": {\"version\": \"2.0\"},\n  \"nodes\": [ {,} ]\n}\n";
  expect_message(load_error(p), p, "/nodes/0 (line 3, column 15)");
}

TEST(LoaderErrors, MissingBinNamesBufferUri) {
  std::string dir = temp_dir("err_bin");
  std::string p = valid().write(dir);
  std::filesystem::remove(dir + "/scene.bin");
  expect_message(load_error(p), p, "/buffers/0/uri");
}

TEST(LoaderErrors, MissingTextureNamesImageUri) {
  GltfBuilder b = valid();
  b.doc["images"] = Json::array({{{"uri", "missing.png"}}});
  b.doc["textures"] = Json::array({{{"source", 0}}});
  b.doc["materials"][0]["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}}};
  std::string p = b.write(temp_dir("err_tex"));
  expect_message(load_error(p), p, "/images/0/uri");
}

TEST(LoaderErrors, UnreadableTextureNamesImageUri) {
  GltfBuilder b = valid();
  std::string dir = temp_dir("err_tex2");
  std::ofstream(dir + "/garbage.png") << "not a png";
  b.doc["images"] = Json::array({{{"uri", "garbage.png"}}});
  b.doc["textures"] = Json::array({{{"source", 0}}});
  b.doc["materials"][0]["pbrMetallicRoughness"] = {{"baseColorTexture", {{"index", 0}}}};
  std::string p = b.write(dir);
  expect_message(load_error(p), p, "/images/0/uri");
}

TEST(LoaderErrors, ZeroLengthQuaternion) {
  GltfBuilder b = valid();
  b.doc["nodes"][1]["rotation"] = {0, 0, 0, 0};
  std::string p = b.write(temp_dir("err_quat"));
  std::string msg = load_error(p);
  expect_message(msg, p, "/nodes/1/rotation");
  EXPECT_NE(msg.find("length 0"), std::string::npos);
}

TEST(LoaderErrors, NonFiniteMatrix) {
  GltfBuilder b = valid();
  std::string dir = temp_dir("err_matrix");
  std::string p = b.write(dir);
  // JSON has no NaN literal; an overflowing number is what a broken exporter writes.
  std::string text = slurp(p);
  Json j = Json::parse(text);
  j["nodes"][0]["matrix"] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  std::string s = j.dump(1);
  size_t at = s.find("\"matrix\"");
  size_t one = s.find('1', at);
  s.replace(one, 1, "1e999");
  std::ofstream(p) << s;
  std::string msg = load_error(p);
  expect_message(msg, p, "/nodes/0/matrix/0 (line");
  EXPECT_NE(msg.find("not finite"), std::string::npos) << msg;
}

TEST(LoaderErrors, SingularMatrix) {
  GltfBuilder b = valid();
  b.doc["nodes"][0]["matrix"] = std::vector<double>(16, 0.0);
  std::string p = b.write(temp_dir("err_singular"));
  expect_message(load_error(p), p, "/nodes/0/matrix");
}

TEST(LoaderErrors, IndexOutOfRange) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.mesh({0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 1, 7}, m)}});
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  std::string p = b.write(temp_dir("err_index"));
  std::string msg = load_error(p);
  expect_message(msg, p, "/meshes/0/primitives/0/indices");
  EXPECT_NE(msg.find("index 7"), std::string::npos) << msg;
}

TEST(LoaderErrors, NodeReferencesOutOfRange) {
  GltfBuilder b = valid();
  b.doc["nodes"][0]["mesh"] = 9;
  std::string p = b.write(temp_dir("err_mesh_ref"));
  expect_message(load_error(p), p, "/nodes/0/mesh");
  GltfBuilder c = valid();
  c.doc["nodes"][0]["children"] = {42};
  p = c.write(temp_dir("err_child_ref"));
  expect_message(load_error(p), p, "/nodes/0/children/0");
}

TEST(LoaderErrors, AccessorPastBufferEnd) {
  GltfBuilder b = valid();
  b.doc["accessors"][0]["count"] = 1000;
  std::string p = b.write(temp_dir("err_accessor"));
  expect_message(load_error(p), p, "/accessors/0");
}

TEST(LoaderErrors, NoCameraNoLightStillLoads) {
  // Most exported models have neither: a default camera frames them and the
  // environment lights them (tests/test_environment.cpp).
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  std::string p = b.write(temp_dir("err_nocam"));
  Scene s = load_gltf(p);
  EXPECT_EQ(s.cameras.size(), 1u);
  EXPECT_EQ(s.cameras[0].name, "(default camera)");
  EXPECT_FALSE(s.has_light());
}

TEST(LoaderErrors, TheDefaultCameraFramesWhatMoves) {
  // A quad that slides from x = 0 to x = 10 over a second: the default
  // camera looks at the middle of its path, not at where it rests.
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  int times = b.floats({0, 1}, "SCALAR");
  int values = b.floats({0, 0, 0, 10, 0, 0}, "VEC3");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", values}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}});
  Scene s = load_gltf(b.write(temp_dir("default_cam_moving")));
  ASSERT_EQ(s.cameras.size(), 1u);
  V3f eye = s.nodes[size_t(s.cameras[0].node)].rest.translation;
  EXPECT_NEAR(eye.x, 5.f, 1e-4f);
  // Far enough that the path's bounding sphere (radius about 5.1) fits the view.
  EXPECT_GT(eye.z, 5.f / std::sin(0.5f * 0.6911f));
}

TEST(LoaderErrors, BadAnimationKeys) {
  GltfBuilder b = valid();
  int times = b.floats({1, 0.5f}, "SCALAR");  // decreasing
  int values = b.floats({0, 0, 0, 1, 0, 0}, "VEC3");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", values}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", 0}, {"path", "translation"}}}}}}}});
  std::string p = b.write(temp_dir("err_anim"));
  expect_message(load_error(p), p, "/animations/0/samplers/0/input");
}

TEST(LoaderErrors, EmptyFrameRange) {
  std::string dir = temp_dir("err_frames");
  valid().write(dir);
  std::string s =
      write_settings(dir, {{"scene", "scene.gltf"}, {"frames", {{"start", 5}, {"end", 2}}}});
  try {
    Job::from(Settings::load(all_settings(), s));
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    expect_message(e.what(), s, "/frames");
    EXPECT_NE(std::string(e.what()).find("empty frame range"), std::string::npos);
  }
}

TEST(LoaderErrors, CliExitsTwoBeforeWritingAnyFrame) {
  struct Case {
    std::string name;
    std::function<void(GltfBuilder&, Json&)> breakit;
    std::string where;
  };
  std::vector<Case> cases = {
      {"unknown_key", [](GltfBuilder&, Json& s) { s["path"]["sp"] = 4; }, "/path/sp"},
      {"bad_type", [](GltfBuilder&, Json& s) { s["resolution"] = "big"; }, "/resolution"},
      {"quat",
       [](GltfBuilder& b, Json&) {
         b.doc["nodes"][1]["rotation"] = {0, 0, 0, 0};
       },
       "/nodes/1/rotation"},
      {"no_light", [](GltfBuilder& b, Json&) { b.doc.erase("extensions"); },
       "/extensions/KHR_lights_punctual"},
      {"frames",
       [](GltfBuilder&, Json& s) {
         s["frames"] = {{"start", 3}, {"end", 1}};
       },
       "/frames"},
      {"camera", [](GltfBuilder&, Json& s) { s["camera"] = 3; }, "/camera"},
  };
  for (const Case& c : cases) {
    std::string dir = temp_dir("cli_" + c.name);
    GltfBuilder b = valid();
    Json s = {{"scene", "scene.gltf"},
              {"resolution", {8, 6}},
              {"output", {{"path", dir + "/out/f.####.exr"}}}};
    c.breakit(b, s);
    b.write(dir);
    std::string settings = write_settings(dir, s);
    int rc = run_trc("render " + settings, dir + "/log.txt");
    EXPECT_EQ(rc, 2) << c.name;
    std::string log = slurp(dir + "/log.txt");
    EXPECT_NE(log.find(c.where), std::string::npos) << c.name << ": " << log;
    EXPECT_FALSE(std::filesystem::exists(dir + "/out")) << c.name;
  }
}

TEST(LoaderErrors, AnIndexPastTheEndNamesItsArray) {
  // tinygltf's own message ("accessor[0] invalid bufferView") names no place.
  GltfBuilder b = valid();
  b.doc["accessors"][0]["bufferView"] = 99;
  std::string p = b.write(temp_dir("err_view_ref"));
  std::string msg = load_error(p);
  expect_message(msg, p, "/accessors/0/bufferView");
  size_t views = b.doc["bufferViews"].size();
  EXPECT_NE(msg.find("index 99, but the file has " + std::to_string(views) + " bufferViews"),
            std::string::npos)
      << msg;
  GltfBuilder c = valid();
  c.doc["scenes"][0]["nodes"] = {0, 5};
  p = c.write(temp_dir("err_scene_ref"));
  expect_message(load_error(p), p, "/scenes/0/nodes/1");
}

namespace {
std::string base64(const std::string& in) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    if (i + 1 < in.size()) v |= uint32_t(uint8_t(in[i + 1])) << 8;
    if (i + 2 < in.size()) v |= uint32_t(uint8_t(in[i + 2]));
    out += k[(v >> 18) & 63];
    out += k[(v >> 12) & 63];
    out += i + 1 < in.size() ? k[(v >> 6) & 63] : '=';
    out += i + 2 < in.size() ? k[v & 63] : '=';
  }
  return out;
}
// The builder's file with its buffer as a data URI (`edit` may spoil it).
std::string with_data_uri(const std::string& name, const std::function<void(Json& buffer)>& edit) {
  std::string dir = temp_dir(name);
  std::string p = valid().write(dir);
  Json doc = Json::parse(slurp(p));
  std::string bin = slurp(dir + "/scene.bin");
  doc["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64(bin);
  edit(doc["buffers"][0]);
  std::filesystem::remove(dir + "/scene.bin");
  std::ofstream(p) << doc.dump();
  return p;
}
}  // namespace

TEST(LoaderErrors, DataUriBuffersAreCheckedWithTheirPlace) {
  // The well-formed file loads.
  EXPECT_EQ(load_gltf(with_data_uri("data_uri_ok", [](Json&) {})).meshes.size(), 1u);
  // A byteLength one off: the place and both sizes, not the URI (tinygltf
  // quoted the whole payload, a line as long as the file).
  std::string p = with_data_uri("data_uri_len",
                                [](Json& b) { b["byteLength"] = b["byteLength"].get<int>() - 1; });
  std::string msg = load_error(p);
  expect_message(msg, p, "/buffers/0/byteLength");
  EXPECT_NE(msg.find("but its data URI holds"), std::string::npos) << msg;
  EXPECT_LT(msg.size(), 300u) << msg;
  p = with_data_uri("data_uri_char", [](Json& b) {
    std::string u = b["uri"];
    u[u.size() - 8] = '!';
    b["uri"] = u;
  });
  msg = load_error(p);
  expect_message(msg, p, "/buffers/0/uri");
  EXPECT_NE(msg.find("not valid base64"), std::string::npos) << msg;
  p = with_data_uri("data_uri_kind", [](Json& b) { b["uri"] = "data:text/plain,abc"; });
  expect_message(load_error(p), p, "/buffers/0/uri");
  // A media type tinygltf would take for a file name: named here.
  p = with_data_uri("data_uri_type", [](Json& b) {
    std::string u = b["uri"];
    b["uri"] = "data:image/webp;base64," + u.substr(u.find(',') + 1);
  });
  expect_message(load_error(p), p, "/buffers/0/uri");
  // Whitespace after the data is ignored, as tinygltf ignores it.
  p = with_data_uri("data_uri_space",
                    [](Json& b) { b["uri"] = b["uri"].get<std::string>() + "\n"; });
  EXPECT_EQ(load_gltf(p).meshes.size(), 1u);
}

TEST(LoaderErrors, WhatWasSkippedIsWarnedAboutEvenWhenTheFileFails) {
  // A BLEND material, then an accessor past its buffer: the warning still
  // comes, before the error it may explain.
  GltfBuilder b = valid();
  b.doc["materials"][0]["alphaMode"] = "BLEND";
  b.doc["accessors"][0]["count"] = 1000;
  std::string dir = temp_dir("warn_then_fail");
  std::string p = b.write(dir);
  EXPECT_EQ(run_trc("info " + p, dir + "/log.txt"), 2);
  std::string log = slurp(dir + "/log.txt");
  size_t warned = log.find("alphaMode BLEND"), failed = log.find("/accessors/0");
  EXPECT_NE(warned, std::string::npos) << log;
  EXPECT_NE(failed, std::string::npos) << log;
  EXPECT_LT(warned, failed) << log;
  // An index into something that is not an array: that array's own type error.
  GltfBuilder c = valid();
  c.doc["meshes"] = Json::object();
  p = c.write(temp_dir("err_not_array"));
  std::string msg = load_error(p);
  EXPECT_NE(msg.find("/meshes: expected an array"), std::string::npos) << msg;
}

TEST(LoaderErrors, SkippedFeaturesAreWarnedOnceEachWithTheirPlace) {
  GltfBuilder b = valid();
  b.doc["extensionsUsed"] = {"KHR_materials_sheen"};
  for (const char* name : {"Glass", "Tint"}) {
    int m = b.material({{"name", name},
                        {"alphaMode", "BLEND"},
                        {"extensions", {{"KHR_materials_sheen", Json::object()}}}});
    b.node({{"mesh", b.quad_y(1, 0.5f, m)}});
  }
  b.doc["cameras"].push_back(
      {{"type", "orthographic"},
       {"name", "Top"},
       {"orthographic", {{"xmag", 1}, {"ymag", 1}, {"znear", 0.1}, {"zfar", 9}}}});
  std::string dir = temp_dir("warn_places");
  std::string p = b.write(dir);
  ASSERT_EQ(run_trc("info " + p, dir + "/log.txt"), 0);
  std::string log = slurp(dir + "/log.txt");
  EXPECT_NE(log.find("alphaMode BLEND (rendered opaque) not supported; ignored (2 places, the "
                     "first /materials/1 ('Glass'))"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("orthographic cameras not supported; ignored (at /cameras/1 ('Top'))"),
            std::string::npos)
      << log;
  // The extension is listed and used on two materials: one warning, at its first use.
  size_t first = log.find("KHR_materials_sheen");
  ASSERT_NE(first, std::string::npos) << log;
  EXPECT_EQ(log.find("KHR_materials_sheen", first + 1), std::string::npos) << log;
  EXPECT_NE(log.find("/materials/1/extensions ('Glass')"), std::string::npos) << log;
  // Selecting the skipped camera says why it is not there.
  Json s = {{"scene", p},           {"camera", 1}, {"frames", {{"start", 0}, {"end", 0}}},
            {"resolution", {8, 6}}, {"spp", 1},    {"output", {{"path", dir + "/out/f.####.exr"}}}};
  std::string settings = write_settings(dir, s);
  EXPECT_EQ(run_trc("render " + settings, dir + "/render.txt"), 2);
  EXPECT_NE(slurp(dir + "/render.txt").find("orthographic camera(s) are not rendered"),
            std::string::npos)
      << slurp(dir + "/render.txt");
}

TEST(LoaderErrors, AnimationChannelsWithoutATargetNodeAreWarnedAboutAndCounted) {
  // Channel 0 has no target node (legal: an extension may name its target),
  // which tinygltf drops; the channels after it keep their places in the file.
  auto file = [](const std::string& name, const std::string& path) {
    GltfBuilder b = valid();
    b.animate_translation(0, {0, 1}, {0, 0, 0, 1, 0, 0});
    Json& an = b.doc["animations"][0];
    an["name"] = "Walk";
    Json moving = an["channels"][0];
    an["channels"] = Json::array({{{"sampler", 0}, {"target", {{"path", "translation"}}}}, moving});
    an["channels"][1]["target"]["path"] = path;
    return b.write(temp_dir(name));
  };
  std::string ok = file("anim_untargeted", "translation");
  std::string log_file = std::filesystem::path(ok).parent_path().string() + "/log.txt";
  ASSERT_EQ(run_trc("info " + ok, log_file), 0);
  std::string log = slurp(log_file);
  EXPECT_NE(log.find("animation channels without a target node (an extension's target) not "
                     "supported; ignored (at /animations/0/channels/0 (of 'Walk'))"),
            std::string::npos)
      << log;
  Scene s = load_gltf(ok);
  EXPECT_TRUE(s.instance_animated(0));
  // An error in the channel after it names that channel's own place.
  std::string bad = file("anim_untargeted_bad", "colour");
  expect_message(load_error(bad), bad, "/animations/0/channels/1/target/path");
  // Required fields tinygltf would drop the channel for without a word.
  for (const char* field : {"sampler", "target"}) {
    GltfBuilder b = valid();
    b.animate_translation(0, {0, 1}, {0, 0, 0, 1, 0, 0});
    b.doc["animations"][0]["channels"][0].erase(field);
    std::string p = b.write(temp_dir(std::string("anim_no_") + field));
    expect_message(load_error(p), p,
                   "/animations/0/channels/0/" + std::string(field) + ": missing");
  }
  GltfBuilder b = valid();
  b.animate_translation(0, {0, 1}, {0, 0, 0, 1, 0, 0});
  b.doc["animations"][0]["channels"][0]["target"].erase("path");
  std::string p = b.write(temp_dir("anim_no_path"));
  expect_message(load_error(p), p, "/animations/0/channels/0/target/path: missing");
}

TEST(LoaderErrors, ACamerasOtherAspectRatioIsWarnedAboutWithTheResolutionThatMatchesIt) {
  // trc frames the view with the image's aspect ratio (the vertical field of
  // view is the camera's): a file's camera that asked for another is named,
  // with the resolution that would match it; a matching image gives no warning.
  GltfBuilder b = valid();
  b.doc["cameras"][0]["name"] = "Wide";
  b.doc["cameras"][0]["perspective"]["aspectRatio"] = 16.0 / 9.0;
  std::string dir = temp_dir("camera_aspect");
  std::string p = b.write(dir);
  for (int height : {6, 9}) {
    Json s = {{"scene", p},
              {"frames", {{"start", 0}, {"end", 0}}},
              {"resolution", {16, height}},
              {"spp", 1},
              {"output", {{"path", dir + "/out" + std::to_string(height) + "/f.####.exr"}}}};
    std::string settings = write_settings(dir, s, "s" + std::to_string(height) + ".trc.json");
    std::string log = dir + "/render" + std::to_string(height) + ".txt";
    ASSERT_EQ(run_trc("render " + settings + " --no-preview", log), 0) << slurp(log);
    std::string text = slurp(log);
    EXPECT_EQ(text.find("camera 'Wide' has aspectRatio") != std::string::npos, height == 6) << text;
    if (height == 6) {
      EXPECT_NE(text.find("camera 'Wide' has aspectRatio 1.78, the image 16x6 has 2.67"),
                std::string::npos)
          << text;
      EXPECT_NE(text.find("/resolution [16, 9] would match it"), std::string::npos) << text;
    }
  }
}
