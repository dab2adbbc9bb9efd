// Pure cache math against hand-computed values: Ward's weight, S(p), the
// behind test, extrapolation with gradients, radius limits.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/interpolation.h"
#include "cache/radius.h"
#include "cache/record_store.h"
#include "cache/weighting.h"

using namespace trc;

namespace {
IrradianceRecord rec(V3f p, V3f n, float R, Color E) {
  IrradianceRecord r;
  r.p = p;
  r.n = n.normalized();
  r.R = R;
  r.E = E;
  for (int c = 0; c < 3; ++c) r.grad_r[c] = r.grad_p[c] = V3f(0);
  return r;
}
}  // namespace

TEST(Weighting, WardErrorAndRecordSet) {
  IrradianceRecord r = rec(V3f(0), V3f(0, 0, 1), 2, Color(1));
  EXPECT_FLOAT_EQ(ward_error(r, V3f(1, 0, 0), V3f(0, 0, 1)), 0.5f);     // |p - pK| / R
  V3f tilted(std::sin(float(M_PI / 3)), 0, std::cos(float(M_PI / 3)));  // n . nK = 0.5
  EXPECT_NEAR(ward_error(r, V3f(1, 0, 0), tilted), 0.5f + std::sqrt(0.5f), 1e-6f);
  float w;
  EXPECT_TRUE(record_weight(r, V3f(1, 0, 0), V3f(0, 0, 1), 0.6f, w));
  EXPECT_FLOAT_EQ(w, 2.f);
  EXPECT_FALSE(record_weight(r, V3f(1, 0, 0), V3f(0, 0, 1), 0.4f, w));  // e = 0.5 >= a
  EXPECT_FALSE(record_weight(r, V3f(1, 0, 0), tilted, 1.0f, w));        // e = 1.207
}

TEST(Weighting, BehindTest) {
  IrradianceRecord r = rec(V3f(0), V3f(0, 0, 1), 10, Color(1));
  float w;
  EXPECT_FALSE(record_weight(r, V3f(0, 0, -1), V3f(0, 0, 1), 1.f, w));  // below its plane
  EXPECT_TRUE(record_weight(r, V3f(0, 0, 0.05f), V3f(0, 0, 1), 1.f, w));
  EXPECT_TRUE(record_weight(r, V3f(1, 0, -0.05f), V3f(0, 0, 1), 1.f, w));  // within 1% of R
}

TEST(Weighting, GrazingAndOppositeNormalsAreRejectedWithoutNan) {
  IrradianceRecord r = rec(V3f(0), V3f(0, 0, 1), 1, Color(1));
  float w = -1;
  // n . nK = 0 (grazing), slightly negative, exactly opposite (thin plate, other side).
  for (V3f n : {V3f(1, 0, 0), V3f(1, 0, -1e-7f).normalized(), V3f(0, 0, -1)}) {
    float e = ward_error(r, V3f(0), n);
    EXPECT_TRUE(std::isfinite(e));
    EXPECT_GE(e, 1.f);
    EXPECT_FALSE(record_weight(r, V3f(0), n, 0.5f, w));
  }
  // A normal a hair past unit length (float rounding) must not produce NaN.
  EXPECT_EQ(ward_error(r, V3f(0), V3f(0, 0, 1.0000001f)), 0.f);
  EXPECT_TRUE(record_weight(r, V3f(0), V3f(0, 0, 1), 0.1f, w));
  EXPECT_TRUE(std::isfinite(w));  // at the record itself the weight is capped, not infinite
}

TEST(Weighting, ExtrapolationWithGradientsClampsAtZero) {
  IrradianceRecord r = rec(V3f(0), V3f(0, 0, 1), 1, Color(1, 1, 1));
  r.grad_p[0] = V3f(0.1f, 0, 0);
  r.grad_p[1] = V3f(-2, 0, 0);  // would go negative
  float eps = 0.1f;
  V3f n(std::sin(eps), 0, std::cos(eps));
  r.grad_r[2] = V3f(0, 0.5f, 0);  // (nK x n) = (0, sin eps, 0)
  Color e = extrapolate(r, V3f(1, 0, 0), n);
  EXPECT_NEAR(e.x, 1.1f, 1e-6f);
  EXPECT_EQ(e.y, 0.f);
  EXPECT_NEAR(e.z, 1.f + 0.5f * std::sin(eps), 1e-6f);
}

TEST(Weighting, InterpolationIsTheWeightedMean) {
  RecordStore store(Imath::Box3f(V3f(-5), V3f(5)), 0.5f);
  store.add(rec(V3f(0, 0, 0), V3f(0, 0, 1), 4, Color(1)), false);
  store.add(rec(V3f(1, 0, 0), V3f(0, 0, 1), 4, Color(3)), false);
  store.add(rec(V3f(4, 0, 0), V3f(0, 0, 1), 1, Color(100)), false);  // too far: not in S(p)
  std::vector<std::pair<uint32_t, float>> scratch;
  Interpolated in = interpolate(store, V3f(0.25f, 0, 0), V3f(0, 0, 1), scratch);
  // errors 0.0625 and 0.1875: weights 16 and 16/3; E = (16*1 + 16/3*3) / (16 + 16/3) = 1.5
  EXPECT_EQ(in.count, 2);
  EXPECT_NEAR(in.value.x, 1.5f, 1e-5f);
  EXPECT_NEAR(in.weight, 16.f + 16.f / 3.f, 1e-3f);
  EXPECT_EQ(in.strongest, 0u);
  EXPECT_FALSE(covered(store, V3f(3.5f, 0, 0), V3f(0, 0, 1)));  // errors 0.875, 0.625, 0.5
}

TEST(Weighting, WidenedLookUpTakesTheRecordsWithinTwiceA) {
  // a = 0.25. At (2.5, 0, 0) every record's error is at least a: S(p) is empty.
  RecordStore store(Imath::Box3f(V3f(-5), V3f(5)), 0.25f);
  store.add(rec(V3f(0, 0, 0), V3f(0, 0, 1), 8, Color(2)), false);      // error 0.3125
  store.add(rec(V3f(4, 0, 0), V3f(0, 0, 1), 4, Color(10)), false);     // error 0.375
  store.add(rec(V3f(2.5f, 0, 0), V3f(1, 0, 0), 8, Color(50)), false);  // perpendicular: error 1
  std::vector<std::pair<uint32_t, float>> scratch;
  V3f p(2.5f, 0, 0), n(0, 0, 1);
  EXPECT_FALSE(covered(store, p, n));
  // The largest a R is 2: a reach of 2 finds every sphere within twice a.
  Interpolated in = interpolate_widened(store, p, n, 2.f, 2.f, scratch);
  EXPECT_EQ(in.count, 2);
  float w0 = 1 / 0.3125f, w1 = 1 / 0.375f;
  EXPECT_NEAR(in.value.x, (2 * w0 + 10 * w1) / (w0 + w1), 1e-4f);
  EXPECT_EQ(in.strongest, 0u);
  // Within 1.3 a only the first; no reach, none.
  EXPECT_EQ(interpolate_widened(store, p, n, 2.f, 1.3f, scratch).count, 1);
  EXPECT_EQ(interpolate_widened(store, p, n, 0.f, 2.f, scratch).count, 0);
}

TEST(Radius, GradientLimitAndClamps) {
  V3f g[3] = {V3f(0.5f, 0, 0), V3f(0), V3f(0)};
  // E / |grad| = 2 / 0.5 = 4 < harmonic 10: limited to 4.
  RadiusResult r = limit_radius(10, Color(2, 1, 1), g, 0.1f, 100);
  EXPECT_FLOAT_EQ(r.R, 4.f);
  EXPECT_FLOAT_EQ(r.gradient_scale, 1.f);
  // Raised by the minimum: the gradient is scaled down by R / R_min.
  r = limit_radius(0.5f, Color(2, 1, 1), g, 2.f, 100);
  EXPECT_FLOAT_EQ(r.R, 2.f);
  EXPECT_FLOAT_EQ(r.gradient_scale, 0.25f);
  // Corners: R -> 0 is clamped up.
  r = limit_radius(1e-9f, Color(1), g, 0.01f, 1);
  EXPECT_FLOAT_EQ(r.R, 0.01f);
  // Background only: R = inf is clamped down.
  V3f none[3] = {V3f(0), V3f(0), V3f(0)};
  r = limit_radius(INFINITY, Color(0), none, 0.01f, 3);
  EXPECT_FLOAT_EQ(r.R, 3.f);
  // Unlit with a gradient: R limited to 0, then clamped; the gradient is dropped; no NaN.
  r = limit_radius(1, Color(0), g, 0.01f, 3);
  EXPECT_FLOAT_EQ(r.R, 0.01f);
  EXPECT_EQ(r.gradient_scale, 0.f);
  float lo, hi;
  screen_radius_limits(0.01f, 0.2f, 1.5f, 20, lo, hi);
  EXPECT_FLOAT_EQ(lo, 0.075f);  // a R_min = 1.5 px of 0.01
  EXPECT_FLOAT_EQ(hi, 1.0f);
}

TEST(RecordStore, NeighbourClampingObeysTriangleInequality) {
  RecordStore store(Imath::Box3f(V3f(-5), V3f(5)), 0.5f);
  uint32_t big = store.add(rec(V3f(0), V3f(0, 0, 1), 4, Color(1)));
  uint32_t small = store.add(rec(V3f(1, 0, 0), V3f(0, 0, 1), 0.5f, Color(1)));
  EXPECT_FLOAT_EQ(store[big].R, 1.5f);  // shrunk to R_small + distance
  EXPECT_FLOAT_EQ(store[small].R, 0.5f);
  uint32_t third = store.add(rec(V3f(0.5f, 0, 0), V3f(0, 0, 1), 3, Color(1)));
  EXPECT_FLOAT_EQ(store[third].R, 1.0f);  // min(3, 1.5 + 0.5, 0.5 + 0.5)
}
