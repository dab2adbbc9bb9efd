// What the glTF loader builds: light units, materials, meshes, animation.
#include <gtest/gtest.h>

#include <cstring>

#include "gltf_builder.h"
#include "integrators/path.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/film/image_io.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;
using namespace trc::test;

namespace {
GltfBuilder basic() {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(1, 0, m)}});
  b.camera({0, 1, 3});
  return b;
}
}  // namespace

TEST(GltfLoader, PunctualLightUnitsAreRadiometric) {
  GltfBuilder b = basic();
  b.light({{"type", "point"}, {"intensity", 683.0}, {"color", {1, 0.5, 0.25}}}, {0, 2, 0});
  b.light({{"type", "directional"}, {"intensity", 1366.0}}, {0, 0, 0});
  b.light({{"type", "spot"},
           {"intensity", 68.3},
           {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
          {0, 3, 0});
  Scene s = load_gltf(b.write(temp_dir("lights")));
  ASSERT_EQ(s.lights.size(), 3u);
  // 683 cd -> 1 W/sr; 1366 lux -> 2 W/m^2; color multiplies.
  EXPECT_NEAR(s.lights[0].intensity.x, 1.0f, 1e-6f);
  EXPECT_NEAR(s.lights[0].intensity.y, 0.5f, 1e-6f);
  EXPECT_NEAR(s.lights[0].intensity.z, 0.25f, 1e-6f);
  EXPECT_EQ(s.lights[1].type, LightType::Directional);
  EXPECT_NEAR(s.lights[1].intensity.x, 2.0f, 1e-6f);
  EXPECT_EQ(s.lights[2].type, LightType::Spot);
  EXPECT_NEAR(s.lights[2].intensity.x, 0.1f, 1e-6f);
  EXPECT_NEAR(s.lights[2].cos_inner, std::cos(0.2f), 1e-6f);
  EXPECT_NEAR(s.lights[2].cos_outer, std::cos(0.5f), 1e-6f);
}

TEST(GltfLoader, EmissionIsRadianceTimesStrength) {
  GltfBuilder b = basic();
  int lamp = b.material(
      {{"emissiveFactor", {1.0, 0.5, 0.0}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 20.0}}}}}});
  b.node({{"mesh", b.quad_y(0.2f, 2, lamp, true)}});
  Scene s = load_gltf(b.write(temp_dir("emissive")));
  EXPECT_TRUE(s.lights.empty());
  EXPECT_EQ(s.emissive_triangle_count(), 2u);
  const Material& m = s.materials[size_t(lamp)];
  EXPECT_FLOAT_EQ(m.emission.x, 20.f);  // no 683 factor
  EXPECT_FLOAT_EQ(m.emission.y, 10.f);
  EXPECT_FLOAT_EQ(m.emission.z, 0.f);
}

TEST(GltfLoader, MetallicRoughnessMapping) {
  GltfBuilder b = basic();
  b.light({{"type", "point"}}, {0, 2, 0});
  int rough = b.material({{"pbrMetallicRoughness", {{"baseColorFactor", {0.5, 0.5, 0.5, 1}}}}});
  int glossy = b.material(
      {{"pbrMetallicRoughness",
        {{"baseColorFactor", {1, 0, 0, 1}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}}});
  int over = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.1, 0.2, 0.3}}, {"ks", {0.4, 0.4, 0.4}}, {"exponent", 42}}}}}});
  Scene s = load_gltf(b.write(temp_dir("materials")));
  // Default roughness 1 (and metallic 1 per glTF) : fully diffuse, F0 = base color folded in.
  const Material& r = s.materials[size_t(rough)];
  EXPECT_EQ(r.exponent, 0.f);
  EXPECT_TRUE(is_black(r.ks));
  EXPECT_NEAR(r.kd.x, 0.5f, 1e-6f);
  // roughness 0.5: e = 2 / 0.5^4 - 2 = 30; F0 = 0.04; kd = 0.96 * base.
  const Material& g = s.materials[size_t(glossy)];
  EXPECT_NEAR(g.exponent, 30.f, 1e-4f);
  EXPECT_NEAR(g.ks.x, 0.04f, 1e-6f);
  EXPECT_NEAR(g.kd.x, 0.96f, 1e-6f);
  EXPECT_NEAR(g.kd.y, 0.f, 1e-6f);
  const Material& o = s.materials[size_t(over)];
  EXPECT_NEAR(o.kd.z, 0.3f, 1e-6f);
  EXPECT_NEAR(o.ks.x, 0.4f, 1e-6f);
  EXPECT_EQ(o.exponent, 42.f);
}

TEST(GltfLoader, DropsDegenerateTrianglesWithAWarning) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  // Two triangles, the second with a repeated vertex.
  b.node({{"mesh", b.mesh({0, 0, 0, 1, 0, 0, 0, 0, 1}, {0, 2, 1, 0, 1, 1}, m)}});
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  int before = log::warning_count();
  Scene s = load_gltf(b.write(temp_dir("degenerate")));
  EXPECT_EQ(s.triangle_count(), 1u);
  EXPECT_EQ(log::warning_count(), before + 1);
}

TEST(GltfLoader, TriangleStripsAndNonIndexedMeshes) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  int strip = b.mesh({0, 0, 0, 1, 0, 0, 0, 0, 1, 1, 0, 1}, {}, m);
  b.doc["meshes"][size_t(strip)]["primitives"][0]["mode"] = 5;  // strip of 4 vertices: 2 triangles
  b.node({{"mesh", strip}});
  b.node({{"mesh", b.mesh({0, 1, 0, 1, 1, 0, 0, 1, 1}, {}, m)}});  // one non-indexed triangle
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  Scene s = load_gltf(b.write(temp_dir("strip")));
  EXPECT_EQ(s.triangle_count(), 3u);
}

TEST(GltfLoader, QuantizedAttributes) {
  // KHR_mesh_quantization (gltfpack's output): POSITION as plain shorts with
  // the node's scale dequantizing, NORMAL as normalized bytes, TEXCOORD_0 as
  // normalized unsigned shorts. Without the extension, integer positions are refused.
  auto file = [](bool declared) {
    GltfBuilder b;
    int m = b.lambert(0.5f);
    // 3 x VEC3 shorts, each element padded to 8 bytes (glTF aligns vertex attributes to 4).
    std::vector<int16_t> p = {0, 0, 0, 0, 1000, 0, 0, 0, 0, 0, -1000, 0};
    std::vector<int8_t> n = {0, 127, 0, 0, 0, 127, 0, 0, 0, 127, 0, 0};
    std::vector<uint16_t> t = {0, 0, 65535, 0, 0, 32768};
    auto view = [&](const void* d, size_t bytes) {
      std::vector<uint8_t> v(bytes);
      std::memcpy(v.data(), d, bytes);
      return b.bytes_view(v);
    };
    auto accessor = [&](int v, int type, const char* kind, bool normalized, size_t stride) {
      Json a = {{"bufferView", v},
                {"componentType", type},
                {"count", 3},
                {"type", kind},
                {"normalized", normalized}};
      b.doc["accessors"].push_back(a);
      if (stride) b.doc["bufferViews"][size_t(v)]["byteStride"] = stride;
      return int(b.doc["accessors"].size()) - 1;
    };
    int pos = accessor(view(p.data(), 24), 5122, "VEC3", false, 8);
    b.doc["accessors"][size_t(pos)]["min"] = {0, 0, -1000};
    b.doc["accessors"][size_t(pos)]["max"] = {1000, 0, 0};
    int nrm = accessor(view(n.data(), n.size()), 5120, "VEC3", true, 4);
    int uv = accessor(view(t.data(), 12), 5123, "VEC2", true, 0);
    b.doc["meshes"].push_back(
        {{"primitives",
          Json::array({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}, {"TEXCOORD_0", uv}}},
                        {"material", m}}})}});
    b.node({{"mesh", 0}, {"scale", {0.001, 0.001, 0.001}}});
    b.camera({0, 1, 3});
    b.light({{"type", "point"}}, {0, 2, 0});
    if (declared) {
      b.doc["extensionsUsed"].push_back("KHR_mesh_quantization");
      b.doc["extensionsRequired"] = {"KHR_mesh_quantization"};
    }
    return b.write(temp_dir(declared ? "quantized" : "quantized_undeclared"));
  };
  Scene s = load_gltf(file(true));
  ASSERT_EQ(s.meshes.size(), 1u);
  const Mesh& mesh = s.meshes[0];
  EXPECT_EQ(mesh.positions[1], V3f(1000, 0, 0));
  EXPECT_EQ(mesh.positions[2], V3f(0, 0, -1000));
  M44f world = s.at(0.f).world[size_t(s.instances[0].node)];
  V3f w = transform_point(world, mesh.positions[1]);
  EXPECT_NEAR(w.x, 1.f, 1e-6f);
  EXPECT_EQ(mesh.normals[0], V3f(0, 1, 0));  // 127 / 127
  EXPECT_NEAR(mesh.uvs[1].x, 1.f, 1e-6f);
  EXPECT_NEAR(mesh.uvs[2].y, 32768.f / 65535.f, 1e-6f);
  try {
    load_gltf(file(false));
    ADD_FAILURE() << "integer positions loaded without the extension";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("KHR_mesh_quantization"), std::string::npos) << e.what();
  }
}

TEST(GltfLoader, UnsupportedFeaturesWarnOnceEach) {
  GltfBuilder b = basic();
  b.light({{"type", "point"}}, {0, 2, 0});
  b.doc["extensionsUsed"].push_back("KHR_materials_clearcoat_test_only");
  // Two materials with an occlusion texture: one warning for the feature.
  b.doc["images"] = Json::array({{{"uri", "n.png"}}});
  b.doc["textures"] = Json::array({{{"source", 0}}});
  std::ofstream(temp_dir("unsupported") + "/n.png")
      << "x";  // never decoded: occlusion maps are ignored
  b.material({{"occlusionTexture", {{"index", 0}}}});
  b.material({{"occlusionTexture", {{"index", 0}}}});
  int before = log::warning_count();
  std::string dir = std::filesystem::temp_directory_path() / "trc_test_unsupported";
  load_gltf(b.write(dir));
  int after = log::warning_count();
  load_gltf(b.write(dir));
  EXPECT_EQ(after - before, 2);            // the extension, occlusionTexture
  EXPECT_EQ(log::warning_count(), after);  // once per process, by name
}

TEST(GltfLoader, AnimatedNodesAndRange) {
  GltfBuilder b = basic();
  b.light({{"type", "point"}}, {0, 2, 0});
  int parent = b.node({{"children", {int(b.doc["nodes"].size()) + 1}}});
  int child = b.node({{"mesh", 0}}, false);
  int times = b.floats({0.5f, 2.5f}, "SCALAR");
  int values = b.floats({0, 0, 0, 1, 0, 0}, "VEC3");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", values}}}},
        {"channels",
         {{{"sampler", 0}, {"target", {{"node", parent}, {"path", "translation"}}}}}}}});
  Scene s = load_gltf(b.write(temp_dir("anim")));
  EXPECT_TRUE(s.nodes[size_t(parent)].animated);
  EXPECT_TRUE(s.nodes[size_t(child)].animated);  // through its parent
  EXPECT_FALSE(s.nodes[0].animated);
  EXPECT_FLOAT_EQ(s.anim_start, 0.5f);
  EXPECT_FLOAT_EQ(s.anim_end, 2.5f);
  SceneState st = s.at(1.5f);
  EXPECT_NEAR(transform_point(st.world[size_t(child)], V3f(0)).x, 0.5f, 1e-6f);
}

TEST(GltfLoader, BaseColorTextureThroughOiio) {
  // A 2x1 texture, left texel sRGB 255/0/0, right 0/128/0, clamped; the
  // camera looks straight down at a unit quad with uv (0,0)-(1,1).
  std::string dir = temp_dir("texture");
  write_png(dir + "/tex.png", {1, 0, 0, 0, 128.f / 255, 0}, 2, 1);
  GltfBuilder b;
  int pos = b.floats({-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1}, "VEC3");
  int uv = b.floats({0, 0, 0, 1, 1, 1, 1, 0}, "VEC2");
  int idx = b.indices({0, 1, 2, 0, 2, 3});
  b.doc["images"] = Json::array({{{"uri", "tex.png"}}});
  b.doc["samplers"] = Json::array({{{"magFilter", 9728}, {"wrapS", 33071}, {"wrapT", 33071}}});
  b.doc["textures"] = Json::array({{{"source", 0}, {"sampler", 0}}});
  int mat = b.material(
      {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}, {"metallicFactor", 0.0}}}});
  Json prim = {
      {"attributes", {{"POSITION", pos}, {"TEXCOORD_0", uv}}}, {"indices", idx}, {"material", mat}};
  b.doc["meshes"].push_back({{"primitives", Json::array({prim})}});
  b.node({{"mesh", 0}});
  b.camera({0, 2, 0}, 1.2f, {-0.70710678f, 0, 0, 0.70710678f});
  b.light({{"type", "point"}}, {0, 2, 0});
  b.write(dir);
  std::string settings =
      write_settings(dir, {{"scene", "scene.gltf"}, {"resolution", {16, 16}}, {"spp", 1}});
  Settings st = Settings::load(all_settings(), settings);
  Job job = Job::from(st);
  Scene scene = load_gltf(job.scene);
  ASSERT_EQ(scene.textures.size(), 1u);
  PathIntegrator pt(path_params(st));
  Session session(scene, job, st);
  FrameStats stats;
  Film film = session.render(pt, session.frame(0), stats);
  // Image left is world -x, which is u = 0 (the red texel); right is green.
  // kd = (1 - 0.04) * base for a dielectric.
  Color left = film.albedo[film.index(2, 8)], right = film.albedo[film.index(13, 8)];
  EXPECT_NEAR(left.x, 1.0f, 0.01f);
  EXPECT_NEAR(left.y, 0.0f, 0.01f);
  EXPECT_NEAR(right.x, 0.0f, 0.01f);
  EXPECT_NEAR(right.y, 0.2158f, 0.01f);  // sRGB 128 decoded to linear
}
