// Embedded images (issue 15): a texture inside a .glb (bufferView) or a data
// URI is decoded and filtered by the same TextureSystem as the same image on
// disk, so the three files render the same pixels.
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

}  // namespace
}  // namespace trc
