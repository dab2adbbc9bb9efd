// TRS and matrix conventions, and the node hierarchy.
#include <gtest/gtest.h>

#include "renderer/scene/scene.h"

using namespace trc;

namespace {
void expect_near(const V3f& a, const V3f& b, float eps = 1e-5f) {
  EXPECT_NEAR(a.x, b.x, eps);
  EXPECT_NEAR(a.y, b.y, eps);
  EXPECT_NEAR(a.z, b.z, eps);
}
}  // namespace

TEST(Transform, TrsAppliesScaleThenRotationThenTranslation) {
  Trs trs;
  trs.translation = V3f(1, 2, 3);
  trs.rotation =
      Quatf(std::cos(float(M_PI / 4)), 0, 0, std::sin(float(M_PI / 4)));  // 90 deg about z
  trs.scale = V3f(2, 2, 2);
  // (1,0,0) -> scale (2,0,0) -> rotate (0,2,0) -> translate (1,4,3)
  expect_near(transform_point(trs_matrix(trs), V3f(1, 0, 0)), V3f(1, 4, 3));
}

TEST(Transform, GltfMatrixIsColumnMajor) {
  // Translation (5, 6, 7) sits in elements 12..14 of a glTF matrix.
  double m[16] = {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 5, 6, 7, 1};
  expect_near(transform_point(matrix_from_gltf(m), V3f(1, 1, 1)), V3f(6, 7, 8));
  // 90 degrees about z, column-major: first column is the image of x = (0, 1, 0).
  double r[16] = {0, 1, 0, 0, -1, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  expect_near(transform_point(matrix_from_gltf(r), V3f(1, 0, 0)), V3f(0, 1, 0));
}

TEST(Transform, ChildInheritsParent) {
  Scene s;
  s.nodes.resize(2);
  s.nodes[0].rest.translation = V3f(10, 0, 0);
  s.nodes[0].rest.rotation =
      Quatf(std::cos(float(M_PI / 4)), 0, std::sin(float(M_PI / 4)), 0);  // 90 about y
  s.nodes[0].children = {1};
  s.nodes[1].parent = 0;
  s.nodes[1].rest.translation = V3f(1, 0, 0);
  s.node_order = {0, 1};
  SceneState st = s.at(0);
  // Child origin: (1,0,0) rotated 90 deg about y is (0,0,-1), then + (10,0,0).
  expect_near(transform_point(st.world[1], V3f(0, 0, 0)), V3f(10, 0, -1));
}

TEST(Transform, AnimatedTrackOverridesRest) {
  Scene s;
  s.nodes.resize(1);
  s.node_order = {0};
  s.nodes[0].rest.scale = V3f(3, 3, 3);
  Track t;
  t.node = 0;
  t.times = {0, 2};
  t.values = {0, 0, 0, 2, 0, 0};
  s.tracks.push_back(t);
  SceneState st = s.at(1);
  // Translation from the track (1, 0, 0), scale from the rest pose.
  expect_near(transform_point(st.world[0], V3f(1, 0, 0)), V3f(4, 0, 0));
}
