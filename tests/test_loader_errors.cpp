// Every bad input names the file and the place in it, and the CLI exits 2
// before writing any frame.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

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
