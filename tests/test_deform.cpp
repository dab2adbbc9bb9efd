// Skins and morph targets (issue 15): vertices against hand values, and the
// temporal cache on a deforming mesh.
#include <gtest/gtest.h>

#include "gltf_builder.h"
#include "renderer/accel/accel.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::temp_dir;
using test::write_settings;

// A bar along x from 0 to 2 (two quads), skinned to joint 0 at the origin
// and joint 1 at x = 1 (its child); joint 1 turns 90 degrees about +Z over
// one second. The skinned node's own translation (5, 0, 0) is not applied.
// Vertices at x = 1 are shared half and half.
GltfBuilder bending_bar(int& mesh_node) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  std::vector<float> p = {0, 0, -0.1f, 0, 0, 0.1f,  1, 0, -0.1f,
                          1, 0, 0.1f,  2, 0, -0.1f, 2, 0, 0.1f};
  std::vector<uint32_t> idx = {0, 1, 3, 0, 3, 2, 2, 3, 5, 2, 5, 4};
  std::vector<uint16_t> joints = {0, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0,
                                  0, 1, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0};
  std::vector<float> weights = {1,    0,    0, 0, 1, 0, 0, 0, 0.5f, 0.5f, 0, 0,
                                0.5f, 0.5f, 0, 0, 1, 0, 0, 0, 1,    0,    0, 0};
  int pos = b.floats(p, "VEC3"), wts = b.floats(weights, "VEC4"), ind = b.indices(idx);
  std::vector<uint8_t> jb(joints.size() * 2);
  std::memcpy(jb.data(), joints.data(), jb.size());
  int jv = b.bytes_view(jb);
  b.doc["accessors"].push_back(
      {{"bufferView", jv}, {"componentType", 5123}, {"count", 6}, {"type", "VEC4"}});
  int jnt = int(b.doc["accessors"].size()) - 1;
  b.doc["meshes"].push_back(
      {{"primitives",
        Json::array({{{"attributes", {{"POSITION", pos}, {"JOINTS_0", jnt}, {"WEIGHTS_0", wts}}},
                      {"indices", ind},
                      {"material", m}}})}});
  int j1 = b.node({{"translation", {1, 0, 0}}}, false);
  int j0 = b.node({{"children", {j1}}});
  // Inverse bind matrices (column-major): identity, and a translation by -1 in x.
  std::vector<float> ibm = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0,  0, 0, 1,
                            1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, -1, 0, 0, 1};
  b.doc["skins"] =
      Json::array({{{"joints", {j0, j1}}, {"inverseBindMatrices", b.floats(ibm, "MAT4")}}});
  mesh_node = b.node({{"mesh", 0}, {"skin", 0}, {"translation", {5, 0, 0}}});
  int times = b.floats({0, 1}, "SCALAR");
  int rots = b.floats({0, 0, 0, 1, 0, 0, 0.70710678f, 0.70710678f}, "VEC4");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", rots}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", j1}, {"path", "rotation"}}}}}}}});
  b.camera({1, 1, 4});
  b.light({{"type", "point"}, {"intensity", 2000}}, {1, 3, 2});
  return b;
}

void expect_near(const V3f& a, const V3f& b, const std::string& what) {
  EXPECT_NEAR(a.x, b.x, 1e-5f) << what;
  EXPECT_NEAR(a.y, b.y, 1e-5f) << what;
  EXPECT_NEAR(a.z, b.z, 1e-5f) << what;
}

TEST(Skinning, TwoBoneBarBendsByTheJointsAngle) {
  std::string dir = temp_dir("skin_bar");
  int node;
  GltfBuilder b = bending_bar(node);
  Scene scene = load_gltf(b.write(dir));
  ASSERT_EQ(scene.instances.size(), 1u);
  EXPECT_TRUE(scene.instances[0].deformed);
  EXPECT_TRUE(scene.instance_animated(0));
  EXPECT_FALSE(scene.instance_rigid(0));  // no record rides on it
  Accel accel(scene);
  // At rest: the bind pose, without the node's (5, 0, 0).
  expect_near(accel.vertices(0)[4], V3f(2, 0, -0.1f), "rest tip");
  accel.update(scene.at(1.f));
  const std::vector<V3f>& v = accel.vertices(0);
  // Joint 1 turned 90 degrees: (2, 0, z) -> (1, 1, z); the shared vertex at
  // x = 1 stays (both joints agree there); the root's vertices stay.
  expect_near(v[0], V3f(0, 0, -0.1f), "root");
  expect_near(v[2], V3f(1, 0, -0.1f), "elbow");
  expect_near(v[4], V3f(1, 1, -0.1f), "tip");
  expect_near(v[5], V3f(1, 1, 0.1f), "tip");
  accel.update(scene.at(0.5f));  // 45 degrees: the tip at 1 + (cos 45, sin 45)
  expect_near(accel.vertices(0)[4], V3f(1 + 0.70710678f, 0.70710678f, -0.1f), "tip at 45");
}

TEST(Skinning, NormalMapTangentsFollowTheJoints) {
  // Every corner's tangent +x at rest; joint 1 turned 90 degrees about +Z:
  // the tip's tangents (joint 1 only) turn to +y, the root's stay, and the
  // elbow's (half and half) are the normalized blend. Signs are kept.
  std::string dir = temp_dir("skin_bar_tangents");
  int node;
  GltfBuilder b = bending_bar(node);
  Scene scene = load_gltf(b.write(dir));
  Mesh& mesh = scene.meshes[0];
  mesh.tangents.assign(mesh.indices.size(), V4f(1, 0, 0, -1));
  Accel accel(scene);
  accel.update(scene.at(1.f));
  const std::vector<V4f>& t = accel.tangents(0);
  ASSERT_EQ(t.size(), mesh.indices.size());
  const V3f expected[3] = {V3f(1, 0, 0), V3f(1, 1, 0).normalized(), V3f(0, 1, 0)};
  for (size_t c = 0; c < t.size(); ++c) {
    expect_near(V3f(t[c].x, t[c].y, t[c].z), expected[mesh.indices[c] / 2],
                "corner " + std::to_string(c));
    EXPECT_EQ(t[c].w, -1.f);
  }
}

TEST(Skinning, TheTemporalCacheRendersABendingBar) {
  // trc over a bend: records on the bar stay where they were born (no
  // riding on a deforming mesh), reprojection follows the deformed hits,
  // and every frame is finite and lit.
  std::string dir = temp_dir("skin_trc");
  int node;
  GltfBuilder b = bending_bar(node);
  b.node({{"mesh", b.quad_y(3, -0.5f, 0)}});
  b.write(dir);
  std::string s = write_settings(dir, {{"scene", "scene.gltf"},
                                       {"resolution", {24, 18}},
                                       {"spp", 2},
                                       {"integrator", "trc"},
                                       {"trc", {{"gradients", "extrapolated"}}},
                                       {"frames", {{"start", 0}, {"end", 3}}},
                                       {"fps", 4}});
  test::Seq q(s, {});
  for (int f = 0; f <= 3; ++f) {
    FrameStats st;
    Film film = q.frame(f, &st);
    EXPECT_EQ(film.find_non_finite(), "");
    EXPECT_EQ(test::stat(st, "records_riding"), 0) << f;
    double sum = 0;
    for (const Color& c : film.beauty) sum += c.x;
    EXPECT_GT(sum, 0.0) << f;
  }
}

TEST(MorphTargets, WeightHalfMovesHalfway) {
  // One target lifting a quad by 1: the node's weight 0.5 puts it at 0.5;
  // an animated weight 0 -> 1 over a second puts it at 0.25 at t = 0.25.
  std::string dir = temp_dir("morph");
  GltfBuilder b;
  int m = b.lambert(0.5f);
  int mesh = b.quad_y(1, 0, m);
  int lift = b.floats({0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1, 0}, "VEC3");
  b.doc["meshes"][mesh]["primitives"][0]["targets"] = Json::array({{{"POSITION", lift}}});
  b.doc["meshes"][mesh]["weights"] = {0.0};
  int held = b.node({{"mesh", mesh}, {"weights", {0.5}}});
  int moving = b.node({{"mesh", mesh}, {"translation", {3, 0, 0}}});
  int times = b.floats({0, 1}, "SCALAR"), w = b.floats({0, 1}, "SCALAR");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", w}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", moving}, {"path", "weights"}}}}}}}});
  b.camera({0, 1, 3});
  Scene scene = load_gltf(b.write(dir));
  ASSERT_EQ(scene.instances.size(), 2u);
  EXPECT_FALSE(scene.instances[0].deformed);
  EXPECT_TRUE(scene.instances[1].deformed);
  Accel accel(scene);
  accel.update(scene.at(0.25f));
  for (int k = 0; k < 4; ++k) {
    EXPECT_FLOAT_EQ(accel.vertices(0)[size_t(k)].y, 0.5f) << held;
    EXPECT_FLOAT_EQ(accel.vertices(1)[size_t(k)].y, 0.25f);
    EXPECT_FLOAT_EQ(accel.vertices(1)[size_t(k)].x, scene.meshes[0].positions[size_t(k)].x + 3);
  }
}

}  // namespace
}  // namespace trc
