// Textures of real files (issue 15): a texture inside a .glb (bufferView) or
// a data URI is decoded and filtered by the same TextureSystem as the same
// image on disk, so the three files render the same pixels; an emissive
// texture emits, and is sampled as a light, only where it is lit.
#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "renderer/film/image_io.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::temp_dir;
using test::TestJob;
using test::write_settings;

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8 |
                 uint32_t(uint8_t(in[i + 2]));
    for (int k = 3; k >= 0; --k) out.push_back(t[(v >> (6 * k)) & 63]);
  }
  if (i + 1 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16;
    out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    uint32_t v = uint32_t(uint8_t(in[i])) << 16 | uint32_t(uint8_t(in[i + 1])) << 8;
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

// A floor textured with a 4x4 red/blue checker, under a point light, seen from above.
GltfBuilder textured_floor() {
  GltfBuilder b;
  std::vector<float> p = {-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1};
  std::vector<float> uv = {0, 0, 0, 1, 1, 1, 1, 0};
  int pos = b.floats(p, "VEC3"), tex = b.floats(uv, "VEC2"), idx = b.indices({0, 1, 2, 0, 2, 3});
  b.doc["samplers"] = Json::array({{{"magFilter", 9728}}});  // NEAREST: crisp squares
  b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
  int m = b.material(
      {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"roughnessFactor", 1.0}}}});
  b.doc["meshes"].push_back(
      {{"primitives", Json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", tex}}},
                                    {"indices", idx},
                                    {"material", m}}})}});
  b.node({{"mesh", 0}});
  b.camera({0, 2.5f, 0}, 0.8f, {-0.70710678f, 0, 0, 0.70710678f});
  b.light({{"type", "point"}, {"intensity", 683 * 4}}, {0, 2, 0});
  return b;
}

std::string checker_png(const std::string& dir) {
  std::vector<float> rgb;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 4; ++x) {
      bool red = (x + y) % 2 == 0;
      rgb.insert(rgb.end(), {red ? 0.9f : 0.1f, 0.1f, red ? 0.1f : 0.9f});
    }
  return encode_png(dir + "/checker.png", rgb, 4, 4);
}

Film render(const std::string& dir, const std::string& scene) {
  std::string s = write_settings(
      dir, {{"scene", scene}, {"resolution", {32, 32}}, {"spp", 4}, {"path", {{"max_bounces", 0}}}},
      scene + ".json");
  TestJob j(s, {});
  return j.render();
}

TEST(EmbeddedImages, GlbBufferViewAndDataUriRenderAsTheExternalFile) {
  std::string dir = temp_dir("embedded_images");
  std::string png = checker_png(dir);
  std::ofstream(dir + "/checker.png", std::ios::binary)
      .write(png.data(), std::streamsize(png.size()));

  GltfBuilder ext = textured_floor();
  ext.doc["images"] = Json::array({{{"uri", "checker.png"}}});
  ext.write(dir, "external");

  GltfBuilder glb = textured_floor();
  int view = glb.bytes_view(std::vector<uint8_t>(png.begin(), png.end()));
  glb.doc["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
  glb.write_glb(dir, "packed");

  GltfBuilder uri = textured_floor();
  uri.doc["images"] = Json::array({{{"uri", "data:image/png;base64," + base64(png)}}});
  uri.write(dir, "inline");

  Film a = render(dir, "external.gltf"), b = render(dir, "packed.glb"),
       c = render(dir, "inline.gltf");
  // The checker shows (not a white or untextured floor): red and blue squares.
  Color centre_left = a.beauty[a.index(12, 16)], centre_right = a.beauty[a.index(19, 16)];
  EXPECT_GT(std::abs(centre_left.x - centre_right.x), 0.05f);
  EXPECT_GT(std::abs(centre_left.z - centre_right.z), 0.05f);
  for (size_t i = 0; i < a.pixel_count(); ++i) {
    ASSERT_EQ(a.beauty[i], b.beauty[i]) << "glb, pixel " << i;
    ASSERT_EQ(a.beauty[i], c.beauty[i]) << "data URI, pixel " << i;
  }
}

TEST(EmbeddedImages, AViewPastItsBufferIsRefusedNotRead) {
  // tinygltf does not bound-check an image's bufferView: the loader does,
  // before a byte is copied.
  std::string dir = temp_dir("embedded_past_end");
  GltfBuilder glb = textured_floor();
  int view = glb.bytes_view({0x89, 'P', 'N', 'G', 1, 2, 3, 4});
  glb.doc["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
  glb.doc["bufferViews"][view]["byteLength"] = 1 << 20;
  std::string msg = test::load_error(glb.write_glb(dir, "past"));
  EXPECT_NE(msg.find("/bufferViews/" + std::to_string(view)), std::string::npos) << msg;
}

TEST(EmbeddedImages, UndecodableBytesNameTheImage) {
  std::string dir = temp_dir("embedded_bad");
  GltfBuilder glb = textured_floor();
  int view = glb.bytes_view({0x89, 'P', 'N', 'G', 1, 2, 3, 4, 5, 6, 7, 8});
  glb.doc["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
  std::string p = glb.write_glb(dir, "bad");
  std::string msg = test::load_error(p);
  EXPECT_NE(msg.find("/images/0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("bad.glb"), std::string::npos) << msg;
}

// A PNG cut short, or with a byte of its pixel data changed, is an error at
// load that names the image, embedded or on disk: never a texture that reads
// as OIIO's fill (white) in the middle of a render. (A truncated PNG once
// leaked inside OIIO's reader; the ASan build checks that it no longer does.)
TEST(EmbeddedImages, TruncatedOrCorruptPngsAreErrorsAtLoad) {
  std::string dir = temp_dir("embedded_truncated");
  std::string png = checker_png(dir);
  size_t idat = png.find("IDAT");
  ASSERT_NE(idat, std::string::npos);
  std::string cut = png.substr(0, idat + 8);  // the pixel data starts, then ends
  std::string corrupt = png;
  corrupt[idat + 6] = char(corrupt[idat + 6] ^ 0x5a);  // inside the compressed pixels
  struct Case {
    std::string name, bytes, says;
  };
  for (const Case& c : {Case{"cut", cut, "truncated"}, Case{"corrupt", corrupt, "cannot decode"}}) {
    GltfBuilder glb = textured_floor();
    int view = glb.bytes_view(std::vector<uint8_t>(c.bytes.begin(), c.bytes.end()));
    glb.doc["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/png"}}});
    std::string msg = test::load_error(glb.write_glb(dir, c.name));
    EXPECT_NE(msg.find(c.name + ".glb"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/images/0"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.says), std::string::npos) << msg;

    std::ofstream(dir + "/" + c.name + ".png", std::ios::binary)
        .write(c.bytes.data(), std::streamsize(c.bytes.size()));
    GltfBuilder ext = textured_floor();
    ext.doc["images"] = Json::array({{{"uri", c.name + ".png"}}});
    msg = test::load_error(ext.write(dir, c.name + "_external"));
    EXPECT_NE(msg.find(c.name + ".png"), std::string::npos) << msg;
    EXPECT_NE(msg.find("/images/0/uri"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.says), std::string::npos) << msg;
  }
}

// A JPEG cut inside its pixel data decodes without an error in libjpeg (the
// rest of the image grey): the loader refuses it by its missing end marker,
// and still takes the whole file, embedded and on disk.
TEST(EmbeddedImages, ACutJpegIsAnErrorAndAWholeOneLoads) {
  std::string dir = temp_dir("embedded_jpeg");
  std::vector<float> rgb;
  for (int i = 0; i < 32 * 32; ++i) rgb.insert(rgb.end(), {(i % 7) / 7.f, (i % 5) / 5.f, 0.5f});
  std::string jpg = encode_jpeg(dir + "/tex.jpg", rgb, 32, 32);
  size_t sos = jpg.rfind("\xff\xda");
  ASSERT_NE(sos, std::string::npos);
  std::string cut = jpg.substr(0, sos + (jpg.size() - sos) / 2);  // half its pixel data
  for (const auto& [name, bytes] : {std::pair{std::string("whole"), jpg}, {"cut", cut}}) {
    GltfBuilder glb = textured_floor();
    int view = glb.bytes_view(std::vector<uint8_t>(bytes.begin(), bytes.end()));
    glb.doc["images"] = Json::array({{{"bufferView", view}, {"mimeType", "image/jpeg"}}});
    std::string glb_path = glb.write_glb(dir, name);
    std::ofstream(dir + "/" + name + ".jpg", std::ios::binary)
        .write(bytes.data(), std::streamsize(bytes.size()));
    GltfBuilder ext = textured_floor();
    ext.doc["images"] = Json::array({{{"uri", name + ".jpg"}}});
    std::string ext_path = ext.write(dir, name + "_external");
    if (name == "whole") {
      EXPECT_NO_THROW(load_gltf(glb_path));
      EXPECT_NO_THROW(load_gltf(ext_path));
    } else {
      std::string embedded = test::load_error(glb_path), external = test::load_error(ext_path);
      EXPECT_NE(embedded.find("/images/0: embedded image is truncated"), std::string::npos)
          << embedded;
      EXPECT_NE(external.find("cut.jpg' is truncated"), std::string::npos) << external;
    }
  }
}

// A lamp of two squares side by side (u < 1/2 and u > 1/2), facing down at
// y = 1.5, over a floor; with `textured`, one emissive material over both
// with a texture black on the left half; else only the right square emits.
std::string half_lamp_scene(const std::string& dir, bool textured) {
  GltfBuilder b;
  int floor = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(3, 0, floor)}});
  // Two squares of 0.25 x 0.5, facing -y (wound clockwise seen from above).
  auto square = [&](float x0, float x1, float u0, float u1, int material) {
    std::vector<float> p = {x0, 1.5f, -0.25f, x1, 1.5f, -0.25f, x1, 1.5f, 0.25f, x0, 1.5f, 0.25f};
    std::vector<float> uv = {u0, 0, u1, 0, u1, 1, u0, 1};
    int pos = b.floats(p, "VEC3"), tex = b.floats(uv, "VEC2"), idx = b.indices({0, 1, 2, 0, 2, 3});
    b.doc["meshes"].push_back(
        {{"primitives", Json::array({{{"attributes", {{"POSITION", pos}, {"TEXCOORD_0", tex}}},
                                      {"indices", idx},
                                      {"material", material}}})}});
    b.node({{"mesh", b.doc["meshes"].size() - 1}});
  };
  Json emissive = {{"emissiveFactor", {1, 1, 1}},
                   {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 8}}}}},
                   {"extras", {{"trc", {{"kd", {0, 0, 0}}}}}}};
  int black = b.lambert(0.f);
  if (textured) {
    std::vector<float> rgb = {0, 0, 0, 1, 1, 1};  // 2 x 1: black, white
    std::string png = encode_png(dir + "/half.png", rgb, 2, 1);
    std::ofstream(dir + "/half.png", std::ios::binary)
        .write(png.data(), std::streamsize(png.size()));
    b.doc["images"] = Json::array({{{"uri", "half.png"}}});
    b.doc["samplers"] = Json::array({{{"magFilter", 9728}, {"wrapS", 33071}}});
    b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
    emissive["emissiveTexture"] = {{"index", 0}};
    int lamp = b.material(emissive);
    square(-0.5f, 0.f, 0.f, 0.5f, lamp);
    square(0.f, 0.5f, 0.5f, 1.f, lamp);
  } else {
    int lamp = b.material(emissive);
    square(-0.5f, 0.f, 0.f, 0.5f, black);
    square(0.f, 0.5f, 0.5f, 1.f, lamp);
  }
  b.camera({0, 3, 2}, 0.9f, {-0.3826834f, 0, 0, 0.9238795f});  // 45 degrees down
  std::string name = textured ? "textured" : "plain";
  b.write(dir, name);
  return write_settings(dir,
                        {{"scene", name + ".gltf"},
                         {"resolution", {32, 32}},
                         {"spp", 64},
                         {"path", {{"max_bounces", 0}}}},
                        name + ".json");
}

TEST(EmissiveTexture, OnlyTheLitHalfEmitsAndIsSampled) {
  std::string dir = temp_dir("emissive_texture");
  TestJob t(half_lamp_scene(dir, true), {}), p(half_lamp_scene(dir, false), {});
  // Light sampling: the black half's triangles are never picked.
  Session session(t.scene, t.job, t.settings);
  FrameContext ctx = session.frame(0);
  ASSERT_EQ(ctx.lights.emitters().size(), 4u);
  const V3f q(0.2f, 0, 0.1f), up(0, 1, 0);  // a floor point under the lamp
  EXPECT_EQ(ctx.lights.pmf(0, q, up) + ctx.lights.pmf(1, q, up), 0.f);
  EXPECT_NEAR(ctx.lights.pmf(2, q, up) + ctx.lights.pmf(3, q, up), 1.f, 1e-6f);
  // The floor is lit as by the right half alone (with the factor over the
  // whole lamp it was twice as bright), and the lamp looks half black.
  Film a = t.render(), b = p.render();
  double sa = 0, sb = 0;
  for (size_t i = 0; i < a.pixel_count(); ++i) sa += a.beauty[i].x, sb += b.beauty[i].x;
  EXPECT_NEAR(sa / sb, 1.0, 0.02);
  EXPECT_GT(sb, 0.0);
}

TEST(Materials, RoughnessZeroMirrorDropsNoSample) {
  // A metallic floor of roughness 0 under a lamp and its reflection: the
  // exponent was 2e12 and the path tracer dropped non-finite samples (energy
  // lost in every mirror); now it is a finite near-mirror lobe.
  std::string dir = temp_dir("mirror_floor");
  GltfBuilder b;
  int mirror = b.material({{"pbrMetallicRoughness",
                            {{"baseColorFactor", {0.9, 0.9, 0.9, 1}},
                             {"metallicFactor", 1.0},
                             {"roughnessFactor", 0.0}}}});
  b.node({{"mesh", b.quad_y(3, 0, mirror)}});
  int lamp = b.lambert(0.f, 5.f);
  b.node({{"mesh", b.quad_y(0.5f, 1.5f, lamp, true)}});
  int wall = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(3, 3, wall, true)}});
  b.camera({0, 1, 2.5f}, 0.9f, {-0.2588190f, 0, 0, 0.9659258f});  // 30 degrees down
  b.write(dir);
  std::string s =
      write_settings(dir, {{"scene", "scene.gltf"}, {"resolution", {24, 24}}, {"spp", 16}});
  Scene scene = load_gltf(s.substr(0, s.rfind('/')) + "/scene.gltf");
  EXPECT_TRUE(std::isfinite(scene.materials[size_t(mirror)].exponent));
  EXPECT_LE(scene.materials[size_t(mirror)].exponent, 1e5f);
  for (const char* integ : {"path", "ic"}) {
    TestJob j(s, {{"/integrator", integ}});
    FrameStats st;
    Film f = j.render(&st);
    EXPECT_EQ(st.dropped_samples, 0u) << integ;
    double sum = 0;
    for (const Color& c : f.beauty) sum += c.x;
    EXPECT_GT(sum, 0.0) << integ;
  }
}

TEST(Materials, SpecularAndIorFeedF0) {
  // KHR_materials_specular 0 (a Blender export's "specular 0"): no F0 of
  // 0.04 added, kd = baseColor; KHR_materials_ior 2: f0 = (1/3)^2.
  std::string dir = temp_dir("specular_ior");
  GltfBuilder b;
  Json base = {
      {"baseColorFactor", {0.5, 0.6, 0.7, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.3}};
  int spec0 = b.material({{"pbrMetallicRoughness", base},
                          {"extensions", {{"KHR_materials_specular", {{"specularFactor", 0.0}}}}}});
  int ior2 = b.material(
      {{"pbrMetallicRoughness", base}, {"extensions", {{"KHR_materials_ior", {{"ior", 2.0}}}}}});
  int plain = b.material({{"pbrMetallicRoughness", base}});
  b.node({{"mesh", b.quad_y(1, 0, spec0)}});
  b.camera({0, 1, 3});
  std::string p = b.write(dir);
  Scene s = load_gltf(p);
  const Material &a = s.materials[size_t(spec0)], &c = s.materials[size_t(ior2)],
                 &d = s.materials[size_t(plain)];
  EXPECT_EQ(a.ks, Color(0));
  EXPECT_FLOAT_EQ(a.kd.x, 0.5f);
  EXPECT_FLOAT_EQ(a.kd.z, 0.7f);
  EXPECT_NEAR(c.ks.x, 1.f / 9.f, 1e-6f);
  EXPECT_NEAR(c.kd.y, 0.6f * (1 - 1.f / 9.f), 1e-6f);
  EXPECT_NEAR(d.ks.x, 0.04f, 1e-6f);
  // A bad value names its place.
  b.doc["materials"][0]["extensions"]["KHR_materials_specular"]["specularFactor"] = 2;
  p = b.write(dir);
  std::string msg = test::load_error(p);
  EXPECT_NE(msg.find("/materials/0/extensions/KHR_materials_specular/specularFactor"),
            std::string::npos)
      << msg;
}

TEST(AnimationClips, TheSettingPicksOneClip) {
  // Two clips drive one node (as Fox's Survey and Walk): by default both
  // play (the last winning, with a warning); /animation picks one by index
  // or name, and a wrong one names the setting and lists the clips.
  std::string dir = temp_dir("clips");
  GltfBuilder b;
  int m = b.lambert(0.5f);
  int node = b.node({{"mesh", b.quad_y(1, 0, m)}});
  b.animate_translation(node, {0, 1}, {0, 0, 0, 1, 0, 0});
  b.animate_translation(node, {0, 2}, {0, 0, 0, 0, 0, 4});
  b.doc["animations"][0]["name"] = "Walk";
  b.doc["animations"][1]["name"] = "Run";
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"}});
  auto at_half = [&](const Json& which) {
    TestJob j(s, {{"/animation", which}});
    return j.scene.at(0.5f).world[size_t(node)].translation();
  };
  EXPECT_EQ(at_half(""), V3f(0, 0, 1));  // both: the second clip wins
  EXPECT_EQ(at_half(0), V3f(0.5f, 0, 0));
  EXPECT_EQ(at_half("Run"), V3f(0, 0, 1));
  TestJob walk(s, {{"/animation", "Walk"}});
  EXPECT_EQ(walk.scene.anim_end, 1.f);
  EXPECT_EQ(walk.scene.tracks.size(), 1u);
  for (const Json& bad : {Json(2), Json("Fly")}) {
    try {
      TestJob j(s, {{"/animation", bad}});
      ADD_FAILURE() << "no error for " << bad;
    } catch (const InputError& e) {
      std::string msg = e.what();
      EXPECT_NE(msg.find("/animation"), std::string::npos) << msg;
      if (bad.is_string()) {
        EXPECT_NE(msg.find("Walk, Run"), std::string::npos) << msg;
      }
    }
  }
}

TEST(LoaderMessages, CompressedMeshesNameTheirExtensionAndNoPositionIsSkipped) {
  std::string dir = temp_dir("loader_messages");
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  b.camera({0, 1, 3});
  // A second primitive without POSITION: skipped, the file still loads.
  b.doc["meshes"][0]["primitives"].push_back({{"attributes", Json::object()}, {"material", m}});
  Scene s = load_gltf(b.write(dir));
  EXPECT_EQ(s.meshes.size(), 1u);
  b.doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
  b.doc["extensionsRequired"] = {"KHR_draco_mesh_compression"};
  b.doc["accessors"][0].erase("bufferView");  // as a Draco file's accessors are
  std::string msg = test::load_error(b.write(dir));
  EXPECT_NE(msg.find("/extensionsRequired/0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("KHR_draco_mesh_compression"), std::string::npos) << msg;
}

}  // namespace
}  // namespace trc
