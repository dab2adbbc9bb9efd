// The material maps of real files (issue 15): normal maps, metallic-
// roughness textures, COLOR_0, texture coordinate sets and transforms, and
// alphaMode MASK cut-outs, each against hand values.
#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "renderer/accel/accel.h"
#include "renderer/film/image_io.h"
#include "renderer/render/lights.h"
#include "renderer/render/surface.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::temp_dir;

// A PNG of w x h texels (RGB in [0, 1], stored as 8-bit values as given).
void png(const std::string& path, const std::vector<float>& rgb, int w, int h) {
  std::string b = encode_png(path, rgb, w, h);
  std::ofstream(path, std::ios::binary).write(b.data(), std::streamsize(b.size()));
}

// A quad in y = 0 facing +y, u along +x and v along +z, with `extra`
// attributes and material `m`.
int uv_quad(GltfBuilder& b, int m, const Json& extra = Json::object()) {
  std::vector<float> p = {-1, 0, -1, -1, 0, 1, 1, 0, 1, 1, 0, -1};
  std::vector<float> uv = {0, 0, 0, 1, 1, 1, 1, 0};
  Json attrs = {{"POSITION", b.floats(p, "VEC3")}, {"TEXCOORD_0", b.floats(uv, "VEC2")}};
  for (auto& [k, v] : extra.items()) attrs[k] = v;
  b.doc["meshes"].push_back(
      {{"primitives", Json::array({{{"attributes", attrs},
                                    {"indices", b.indices({0, 1, 2, 0, 2, 3})},
                                    {"material", m}}})}});
  return b.node({{"mesh", b.doc["meshes"].size() - 1}});
}

int add_texture(GltfBuilder& b, const std::string& uri, bool nearest = true) {
  if (!b.doc.contains("images")) b.doc["images"] = Json::array();
  if (!b.doc.contains("textures")) b.doc["textures"] = Json::array();
  b.doc["samplers"] =
      Json::array({{{"magFilter", nearest ? 9728 : 9729}, {"wrapS", 33071}, {"wrapT", 33071}}});
  b.doc["images"].push_back({{"uri", uri}});
  b.doc["textures"].push_back({{"source", b.doc["images"].size() - 1}, {"sampler", 0}});
  return int(b.doc["textures"].size()) - 1;
}

// The surface seen straight down at (x, z) of the quad.
SurfacePoint surface_at(const Scene& scene, const Accel& accel, float x, float z) {
  Ray r;
  r.o = V3f(x, 1, z);
  r.d = V3f(0, -1, 0);
  Hit h = accel.intersect(r);
  EXPECT_TRUE(h.valid());
  return make_surface(scene, accel, r, h);
}

TEST(NormalMap, TiltsTheShadingNormalByTheTexelsAngle) {
  // A texel of (sin 30, 0, cos 30) in tangent space tilts the normal 30
  // degrees toward +u (+x); one of (0, sin 30, cos 30) toward the map's "up",
  // which is decreasing v (-z): glTF's v runs down the image.
  std::string dir = temp_dir("normal_map");
  float s = 0.5f, c = 0.8660254f;
  png(dir + "/tilt_u.png", {0.5f + 0.5f * s, 0.5f, 0.5f + 0.5f * c}, 1, 1);
  png(dir + "/tilt_v.png", {0.5f, 0.5f + 0.5f * s, 0.5f + 0.5f * c}, 1, 1);
  for (int which = 0; which < 2; ++which) {
    GltfBuilder b;
    int t = add_texture(b, which == 0 ? "tilt_u.png" : "tilt_v.png");
    int m = b.material({{"normalTexture", {{"index", t}}}});
    uv_quad(b, m);
    b.camera({0, 1, 3});
    Scene scene = load_gltf(b.write(dir));
    Accel accel(scene);
    SurfacePoint sp = surface_at(scene, accel, 0.3f, -0.2f);
    V3f toward = which == 0 ? V3f(1, 0, 0) : V3f(0, 0, -1);
    float angle = std::asin(std::clamp(sp.ns.dot(toward), -1.f, 1.f)) * 180.f / kPi;
    EXPECT_NEAR(angle, 30.f, 0.5f) << which;  // 8-bit texels: within half a degree
    EXPECT_NEAR(sp.ns.length(), 1.f, 1e-5f);
    EXPECT_EQ(sp.ng, V3f(0, 1, 0));  // the true normal is untouched
  }
}

// The shading normal a 1x1 normal map tilts 30 degrees toward +tangent
// (tilt_u) or +bitangent, on a uv_quad with NORMAL +y and a TANGENT when
// given (one per corner of the quad), under a node with `node_fields`;
// seen straight down at (0.3, -0.2).
V3f mapped_normal_at(const std::string& dir, bool tilt_u, const std::vector<float>& tangent,
                     const Json& node_fields = Json::object()) {
  float s = 0.5f, c = 0.8660254f;
  std::string image = tilt_u ? "tilt_u.png" : "tilt_v.png";  // one name per content: OIIO caches
  png(dir + "/" + image,
      tilt_u ? std::vector<float>{0.5f + 0.5f * s, 0.5f, 0.5f + 0.5f * c}
             : std::vector<float>{0.5f, 0.5f + 0.5f * s, 0.5f + 0.5f * c},
      1, 1);
  GltfBuilder b;
  int t = add_texture(b, image);
  int m = b.material({{"normalTexture", {{"index", t}}}});
  Json extra = {{"NORMAL", b.floats({0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0}, "VEC3")}};
  if (!tangent.empty()) {
    std::vector<float> all;
    for (int i = 0; i < 4; ++i) all.insert(all.end(), tangent.begin(), tangent.end());
    extra["TANGENT"] = b.floats(all, "VEC4");
  }
  int n = uv_quad(b, m, extra);
  for (auto& [k, v] : node_fields.items()) b.doc["nodes"][size_t(n)][k] = v;
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  SurfacePoint sp = surface_at(scene, accel, 0.3f, -0.2f);
  EXPECT_EQ(sp.ng, V3f(0, 1, 0));
  EXPECT_NEAR(sp.ns.length(), 1.f, 1e-5f);
  return sp.ns;
}

float degrees_toward(const V3f& n, const V3f& dir) {
  return std::asin(std::clamp(n.dot(dir), -1.f, 1.f)) * 180.f / kPi;
}

TEST(NormalMap, ReadsTheFilesTangents) {
  // TANGENT +z (sign +1) where the uvs' dp/du is +x: the map follows the
  // file, a tilt toward +u going toward +z and one toward the bitangent
  // (n x t = +x) toward +x. With sign -1 the bitangent turns to -x.
  std::string dir = temp_dir("normal_map_tangent");
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, true, {0, 0, 1, 1}), V3f(0, 0, 1)), 30.f, 0.5f);
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, false, {0, 0, 1, 1}), V3f(1, 0, 0)), 30.f, 0.5f);
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, false, {0, 0, 1, -1}), V3f(-1, 0, 0)), 30.f,
              0.5f);
  // Without TANGENT, MikkTSpace's: +x, and the bitangent toward -dp/dv (-z).
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, true, {}), V3f(1, 0, 0)), 30.f, 0.5f);
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, false, {}), V3f(0, 0, -1)), 30.f, 0.5f);
}

TEST(NormalMap, MirroredNodeKeepsItsFrontAndItsTangentFrame) {
  // Scale -1 in x mirrors the quad: glTF then takes clockwise winding as the
  // front, so the vertex normal (+y) is still the front and smooth shading
  // stays; +u now runs along -x and the frame's handedness turns with it,
  // so a tilt toward the map's "up" (-dp/dv, -z) still goes toward -z.
  std::string dir = temp_dir("normal_map_mirror");
  Json mirror = {{"scale", {-1, 1, 1}}};
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, true, {}, mirror), V3f(-1, 0, 0)), 30.f, 0.5f);
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, false, {}, mirror), V3f(0, 0, -1)), 30.f, 0.5f);
  EXPECT_NEAR(degrees_toward(mapped_normal_at(dir, false, {1, 0, 0, 1}, mirror), V3f(0, 0, -1)),
              30.f, 0.5f);
}

TEST(MirroredNode, OneSidedEmitterStillFacesItsWay) {
  // A one-sided lamp facing -y, mirrored in x: its mirror image still faces
  // -y (glTF: a negative determinant makes clockwise winding the front).
  std::string dir = temp_dir("mirrored_emitter");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(1, 2, b.lambert(0.5f, 4.f), true)}, {"scale", {-1, 1, 1}}});
  b.node({{"mesh", b.quad_y(3, 0, b.lambert(0.5f))}});
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  FrameLights lights(scene, scene.at(0.f), accel, nullptr);
  ASSERT_EQ(lights.emitters().size(), 2u);
  for (const Emitter& e : lights.emitters()) EXPECT_EQ(e.n, V3f(0, -1, 0));
  Ray up;
  up.o = V3f(0.2f, 1, 0.1f);
  up.d = V3f(0, 1, 0);
  Hit h = accel.intersect(up);
  ASSERT_TRUE(h.valid());
  EXPECT_EQ(make_surface(scene, accel, up, h).emission(), Color(4.f));  // seen from below: lit
  Ray down;
  down.o = V3f(0.2f, 3, 0.1f);
  down.d = V3f(0, -1, 0);
  h = accel.intersect(down);
  ASSERT_TRUE(h.valid());
  EXPECT_EQ(make_surface(scene, accel, down, h).emission(), Color(0.f));  // its back: dark
}

TEST(NormalMap, NonFiniteTangentIsAnErrorNamingItsAccessor) {
  std::string dir = temp_dir("normal_map_bad_tangent");
  float inf = std::numeric_limits<float>::infinity();
  try {
    mapped_normal_at(dir, true, {inf, 0, 0, 1});
    FAIL() << "loaded";
  } catch (const std::exception& e) {
    // Accessor 1 holds the tangents (0 is NORMAL); the reader checks every float.
    EXPECT_NE(std::string(e.what()).find("/accessors/1: element 0 is not a finite number"),
              std::string::npos)
        << e.what();
  }
}

TEST(MetallicRoughnessTexture, VariesTheLobesPerHit) {
  // Factors 1 and 1, texture G = roughness, B = metallic: the left texel
  // (G 0.5, B 0) is a dielectric of exponent 2 / 0.5^4 - 2 = 30 with ks 0.04;
  // the right (G 1, B 1) a rough metal, folded into kd = baseColor.
  std::string dir = temp_dir("mr_texture");
  png(dir + "/mr.png", {0, 0.5f, 0, 0, 1, 1}, 2, 1);
  GltfBuilder b;
  int t = add_texture(b, "mr.png");
  int m = b.material(
      {{"pbrMetallicRoughness",
        {{"baseColorFactor", {0.5, 0.6, 0.7, 1}}, {"metallicRoughnessTexture", {{"index", t}}}}}});
  uv_quad(b, m);
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  SurfacePoint left = surface_at(scene, accel, -0.5f, 0), right = surface_at(scene, accel, 0.5f, 0);
  float r = 128.f / 255.f;  // the 8-bit texel
  EXPECT_NEAR(left.exponent, 2.f / (r * r * r * r) - 2.f, 1e-2f);
  EXPECT_NEAR(left.ks.x, 0.04f, 1e-6f);
  EXPECT_NEAR(left.kd.y, 0.96f * 0.6f, 1e-5f);
  EXPECT_EQ(right.ks, Color(0));
  EXPECT_NEAR(right.kd.z, 0.7f, 1e-5f);
}

TEST(SpecularTextures, ScaleTheDielectricF0PerHit) {
  // KHR_materials_specular with both textures, 2 x 1 texels: specularTexture's
  // A is 0 on the left (no F0: a pure diffuse kd = baseColor) and 1 on the
  // right; specularColorTexture is red on the right. So the right texel's
  // F0 is (0.04, 0, 0) x specularColorFactor (1, 1, 1). Roughness 0.5.
  std::string dir = temp_dir("specular_textures");
  {  // RGBA: the specular map is read for its alpha alone
    std::string b = encode_png(dir + "/alpha.png", {1, 1, 1, 0, 1, 1, 1, 1}, 2, 1, 4);
    std::ofstream(dir + "/alpha.png", std::ios::binary).write(b.data(), std::streamsize(b.size()));
  }
  png(dir + "/color.png", {1, 1, 1, 1, 0, 0}, 2, 1);
  GltfBuilder b;
  int color = add_texture(b, "color.png");
  b.doc["images"].push_back({{"uri", "alpha.png"}});
  b.doc["textures"].push_back({{"source", b.doc["images"].size() - 1}, {"sampler", 0}});
  int alpha = int(b.doc["textures"].size()) - 1;
  int m = b.material({{"pbrMetallicRoughness",
                       {{"baseColorFactor", {0.5, 0.6, 0.7, 1}},
                        {"metallicFactor", 0.0},
                        {"roughnessFactor", 0.5}}},
                      {"extensions",
                       {{"KHR_materials_specular",
                         {{"specularTexture", {{"index", alpha}}},
                          {"specularColorTexture", {{"index", color}}}}}}}});
  uv_quad(b, m);
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  SurfacePoint left = surface_at(scene, accel, -0.5f, 0), right = surface_at(scene, accel, 0.5f, 0);
  EXPECT_EQ(left.ks, Color(0));
  EXPECT_NEAR(left.kd.y, 0.6f, 1e-5f);
  EXPECT_NEAR(right.ks.x, 0.04f, 1e-4f);
  EXPECT_NEAR(right.ks.y, 0.f, 1e-6f);
  EXPECT_NEAR(right.kd.x, 0.96f * 0.5f, 1e-4f);
  EXPECT_NEAR(right.kd.y, 0.6f, 1e-5f);  // (1 - F0) per channel: green has no F0
  EXPECT_NEAR(right.exponent, 2.f / 0.0625f - 2.f, 1e-3f);
}

TEST(TextureAlpha, IsNotPremultipliedIntoTheColor) {
  // One RGBA texel, red with alpha 0.5, packed as KHR_materials_specular
  // allows: the color map's RGB and the factor map's A from the same image.
  // F0 = 0.04 x red x 0.5, once. (Read premultiplied, the red would be 0.5
  // before its sRGB decode, and the factor applied twice.) As a base color,
  // the same texel gives kd's red at full strength.
  std::string dir = temp_dir("texture_alpha");
  std::string bytes = encode_png(dir + "/packed.png", {1, 0, 0, 0.5f}, 1, 1, 4);
  std::ofstream(dir + "/packed.png", std::ios::binary)
      .write(bytes.data(), std::streamsize(bytes.size()));
  float a = 128.f / 255.f;  // the 8-bit alpha
  GltfBuilder b;
  int t = add_texture(b, "packed.png");
  int m = b.material(
      {{"pbrMetallicRoughness",
        {{"baseColorTexture", {{"index", t}}}, {"metallicFactor", 0.0}, {"roughnessFactor", 0.5}}},
       {"extensions",
        {{"KHR_materials_specular",
          {{"specularTexture", {{"index", t}}}, {"specularColorTexture", {{"index", t}}}}}}}});
  uv_quad(b, m);
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  SurfacePoint sp = surface_at(scene, accel, 0.2f, 0.1f);
  EXPECT_NEAR(sp.ks.x, 0.04f * a, 1e-4f);
  EXPECT_NEAR(sp.ks.y, 0.f, 1e-6f);
  EXPECT_NEAR(sp.kd.x, 1.f - 0.04f * a, 1e-3f);  // (1 - F0) x red 1
}

TEST(VertexColors, MultiplyTheBaseColor) {
  std::string dir = temp_dir("color_0");
  GltfBuilder b;
  int m = b.material({{"pbrMetallicRoughness",
                       {{"baseColorFactor", {0.5, 0.5, 0.5, 1}},
                        {"metallicFactor", 0.0},
                        {"roughnessFactor", 1.0}}}});
  // Red on the left edge (x = -1), blue on the right, as RGBA.
  int col = b.floats({1, 0, 0, 1, 1, 0, 0, 1, 0, 0, 1, 1, 0, 0, 1, 1}, "VEC4");
  uv_quad(b, m, {{"COLOR_0", col}});
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  Accel accel(scene);
  SurfacePoint left = surface_at(scene, accel, -0.5f, 0);  // a quarter of the way
  // The material's kd: 0.96 x 0.5 plus its folded 0.04 (roughness 1).
  float kd = 0.96f * 0.5f + 0.04f;
  EXPECT_NEAR(left.kd.x, kd * 0.75f, 1e-5f);
  EXPECT_NEAR(left.kd.z, kd * 0.25f, 1e-5f);
  EXPECT_NEAR(left.kd.y, 0.f, 1e-6f);
}

TEST(TextureCoordinates, SetOneAndTheTransformAreHonoured) {
  // A red | blue texture. TEXCOORD_0 is all u = 0.75 (blue), TEXCOORD_1 all
  // u = 0.25 (red): texCoord 1 reads red; KHR_texture_transform's offset of
  // 0.5 on it reads blue again; its rotation turns (u, v) as the extension's matrix does.
  std::string dir = temp_dir("texcoords");
  png(dir + "/rb.png", {1, 0, 0, 0, 0, 1}, 2, 1);
  auto kd_x = [&](const Json& info, float u1 = 0.25f, bool has_set_1 = true) {
    GltfBuilder b;
    int t = add_texture(b, "rb.png");
    Json ti = info;
    ti["index"] = t;
    int m = b.material(
        {{"pbrMetallicRoughness",
          {{"baseColorTexture", ti}, {"metallicFactor", 0.0}, {"roughnessFactor", 1.0}}}});
    int uv0 = b.floats({0.75f, 0.5f, 0.75f, 0.5f, 0.75f, 0.5f, 0.75f, 0.5f}, "VEC2");
    int uv1 = b.floats({u1, 0.75f, u1, 0.75f, u1, 0.75f, u1, 0.75f}, "VEC2");
    if (has_set_1)
      uv_quad(b, m, {{"TEXCOORD_0", uv0}, {"TEXCOORD_1", uv1}});
    else
      uv_quad(b, m, {{"TEXCOORD_0", uv0}});
    b.camera({0, 1, 3});
    Scene scene = load_gltf(b.write(dir));
    Accel accel(scene);
    return surface_at(scene, accel, 0.1f, 0.1f).kd.x;
  };
  // Set 1 asked for on a primitive without it: set 0 stands in (blue, and a
  // warning); reading no set at all would give the texel at (0, 0), red.
  EXPECT_LT(kd_x({{"texCoord", 1}}, 0.25f, false), 0.01f);
  EXPECT_LT(kd_x(Json::object()), 0.01f);    // set 0: blue
  EXPECT_GT(kd_x({{"texCoord", 1}}), 0.9f);  // set 1: red
  EXPECT_LT(
      kd_x({{"texCoord", 1}, {"extensions", {{"KHR_texture_transform", {{"offset", {0.5, 0}}}}}}}),
      0.01f);  // shifted to blue
  EXPECT_LT(kd_x({{"extensions", {{"KHR_texture_transform", {{"texCoord", 0}}}}}}), 0.01f);
  // A rotation of +pi/2 takes (0.25, 0.75) to (0.75, -0.25): blue (-pi/2 would give red).
  EXPECT_LT(
      kd_x({{"texCoord", 1}, {"extensions", {{"KHR_texture_transform", {{"rotation", kPi / 2}}}}}}),
      0.01f);
  EXPECT_GT(kd_x({{"texCoord", 1},
                  {"extensions", {{"KHR_texture_transform", {{"rotation", -kPi / 2}}}}}}),
            0.9f);
}

TEST(AlphaMask, CutOutsLetEveryRayThroughAndShadowsHaveTheHole) {
  // A floor under an occluder of two squares, both MASK: the left with base
  // alpha 0.2 (below the cutoff 0.5: a hole), the right 0.9 (opaque). A ray
  // down through the hole reaches the floor, through the rest it stops;
  // shadow rays and packets (the gathers) see the same.
  std::string dir = temp_dir("alpha_mask");
  GltfBuilder b;
  int floor = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(3, 0, floor)}});
  auto square = [&](float x0, float alpha) {
    int m = b.material(
        {{"alphaMode", "MASK"}, {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, alpha}}}}});
    std::vector<float> p = {x0, 1, -0.5f, x0, 1, 0.5f, x0 + 1, 1, 0.5f, x0 + 1, 1, -0.5f};
    b.node({{"mesh", b.mesh(p, {0, 1, 2, 0, 2, 3}, m)}});
  };
  square(-1.f, 0.2f);
  square(0.f, 0.9f);
  b.camera({0, 3, 3});
  Scene scene = load_gltf(b.write(dir));
  EXPECT_TRUE(scene.materials[1].mask);
  Accel accel(scene);
  auto down = [](float x) {
    Ray r;
    r.o = V3f(x, 2, 0);
    r.d = V3f(0, -1, 0);
    return r;
  };
  EXPECT_NEAR(accel.intersect(down(-0.5f)).t, 2.f, 1e-4f);  // through the hole to the floor
  EXPECT_NEAR(accel.intersect(down(0.5f)).t, 1.f, 1e-4f);   // stopped by the opaque square
  Ray shadow_hole = spawn_ray(V3f(-0.5f, 0, 0), V3f(0, 1, 0), V3f(0, 1, 0));
  Ray shadow_solid = spawn_ray(V3f(0.5f, 0, 0), V3f(0, 1, 0), V3f(0, 1, 0));
  shadow_hole.tfar = shadow_solid.tfar = 1.5f;
  EXPECT_FALSE(accel.occluded(shadow_hole));
  EXPECT_TRUE(accel.occluded(shadow_solid));
  Ray rays[2] = {down(-0.5f), down(0.5f)};
  Hit hits[2];
  accel.intersect16(rays, 2, hits);
  EXPECT_NEAR(hits[0].t, 2.f, 1e-4f);
  EXPECT_NEAR(hits[1].t, 1.f, 1e-4f);
}

TEST(AlphaMask, ACutOutEmitsNothing) {
  // An emissive MASK square whose alpha (0.2) is below the cutoff is all
  // hole: light sampling finds no light there, as BSDF rays find none.
  std::string dir = temp_dir("alpha_mask_lamp");
  GltfBuilder b;
  int floor = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(3, 0, floor)}});
  int lamp = b.material({{"alphaMode", "MASK"},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.2}}}},
                         {"emissiveFactor", {1, 1, 1}}});
  b.node({{"mesh", b.quad_y(0.5f, 1, lamp, true)}});
  b.light({{"type", "point"}, {"intensity", 1}}, {5, 5, 5});
  b.camera({0, 3, 3});
  std::string path = b.write(dir);
  std::string s = test::write_settings(dir, {{"scene", "scene.gltf"}});
  test::TestJob j(s, {});
  Session session(j.scene, j.job, j.settings);
  FrameContext ctx = session.frame(0);
  ASSERT_EQ(ctx.lights.emitters().size(), 2u);
  for (const Emitter& e : ctx.lights.emitters())
    EXPECT_EQ(ctx.lights.radiance(e, V2f(0.3f, 0.3f)), Color(0));
}

}  // namespace
}  // namespace trc
