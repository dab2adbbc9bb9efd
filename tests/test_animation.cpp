// Animation sampling against hand-computed keys.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/scene/animation.h"

using namespace trc;

namespace {
Track vec3_track(Interpolation in, std::vector<float> times, std::vector<float> values) {
  Track t;
  t.path = TrsPath::Translation;
  t.interpolation = in;
  t.times = std::move(times);
  t.values = std::move(values);
  return t;
}
Quatf axis_angle_y(float a) {
  return Quatf(std::cos(a / 2), 0, std::sin(a / 2), 0);
}
}  // namespace

TEST(Animation, LinearInterpolatesAndClamps) {
  Track t = vec3_track(Interpolation::Linear, {1, 3}, {0, 0, 0, 4, -2, 8});
  EXPECT_EQ(sample_vec3(t, 2), V3f(2, -1, 4));
  EXPECT_EQ(sample_vec3(t, 1.5f), V3f(1, -0.5f, 2));
  EXPECT_EQ(sample_vec3(t, 0), V3f(0, 0, 0));    // before the first key: hold it
  EXPECT_EQ(sample_vec3(t, 10), V3f(4, -2, 8));  // after the last: hold it
}

TEST(Animation, StepHoldsUntilNextKey) {
  Track t = vec3_track(Interpolation::Step, {0, 1, 2}, {1, 1, 1, 2, 2, 2, 3, 3, 3});
  EXPECT_EQ(sample_vec3(t, 0.99f), V3f(1, 1, 1));
  EXPECT_EQ(sample_vec3(t, 1.0f), V3f(2, 2, 2));
  EXPECT_EQ(sample_vec3(t, 1.7f), V3f(2, 2, 2));
  EXPECT_EQ(sample_vec3(t, 2.5f), V3f(3, 3, 3));
}

TEST(Animation, CubicSplineHermite) {
  // Keys at t=0 (value 0, out-tangent 1) and t=2 (value 1, in-tangent 0); x only.
  // p(s) = (2s^3-3s^2+1) v0 + td (s^3-2s^2+s) b0 + (-2s^3+3s^2) v1 + td (s^3-s^2) a1
  // s = 0.5, td = 2: 0 + 2 * 0.125 * 1 + 0.5 * 1 + 0 = 0.75
  Track t = vec3_track(Interpolation::CubicSpline, {0, 2},
                       {/*a0*/ 0, 0, 0, /*v0*/ 0, 0, 0, /*b0*/ 1, 0, 0,
                        /*a1*/ 0, 0, 0, /*v1*/ 1, 0, 0, /*b1*/ 0, 0, 0});
  EXPECT_NEAR(sample_vec3(t, 1).x, 0.75f, 1e-6f);
  EXPECT_NEAR(sample_vec3(t, 0).x, 0.f, 1e-6f);
  EXPECT_NEAR(sample_vec3(t, 2).x, 1.f, 1e-6f);
  // s = 0.25: 0.84375*0 + 2*(0.015625-0.125+0.25)*1 + (-0.03125+0.1875)*1 = 0.28125 + 0.15625
  EXPECT_NEAR(sample_vec3(t, 0.5f).x, 0.4375f, 1e-6f);
}

TEST(Animation, RotationSlerpHalfway) {
  Track t;
  t.path = TrsPath::Rotation;
  Quatf a = axis_angle_y(0), b = axis_angle_y(float(M_PI / 2));
  t.times = {0, 1};
  t.values = {a.v.x, a.v.y, a.v.z, a.r, b.v.x, b.v.y, b.v.z, b.r};
  Quatf q = sample_quat(t, 0.5f);
  Quatf e = axis_angle_y(float(M_PI / 4));
  EXPECT_NEAR(q.r, e.r, 1e-6f);
  EXPECT_NEAR(q.v.y, e.v.y, 1e-6f);
  // A quarter of the way: slerp, not normalized lerp (nlerp would give 22.02 deg).
  Quatf q4 = sample_quat(t, 0.25f);
  EXPECT_NEAR(2 * std::acos(q4.r), float(M_PI / 8), 1e-5f);
}

TEST(Animation, RotationTakesShortestArc) {
  Track t;
  t.path = TrsPath::Rotation;
  Quatf a = axis_angle_y(0), b = axis_angle_y(float(M_PI / 2));
  b = Quatf(-b.r, -b.v);  // the same rotation, other hemisphere
  t.times = {0, 1};
  t.values = {a.v.x, a.v.y, a.v.z, a.r, b.v.x, b.v.y, b.v.z, b.r};
  Quatf q = sample_quat(t, 0.5f);
  // 45 degrees about y, either sign.
  EXPECT_NEAR(std::abs(q.r), std::cos(float(M_PI / 8)), 1e-5f);
  EXPECT_NEAR(std::abs(q.v.y), std::sin(float(M_PI / 8)), 1e-5f);
}

TEST(Animation, CubicRotationIsNormalized) {
  Track t;
  t.path = TrsPath::Rotation;
  t.interpolation = Interpolation::CubicSpline;
  Quatf b = axis_angle_y(1.0f);
  t.times = {0, 1};
  t.values = {0, 0, 0, 0, 0,     0,     0,     1,   0, 0.5f, 0, 0,
              0, 0, 0, 0, b.v.x, b.v.y, b.v.z, b.r, 0, 0,    0, 0};
  for (float s : {0.1f, 0.5f, 0.9f}) EXPECT_NEAR(sample_quat(t, s).length(), 1.f, 1e-5f);
}
