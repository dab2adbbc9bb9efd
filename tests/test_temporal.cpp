// Temporal weights and lifespans against hand-computed values and the hard cases.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/temporal.h"

using namespace trc;

TEST(Temporal, RatioWeightAndLifespanByHand) {
  // E0 = 2, E1 = 2.021: tau = 1.0105; w(t) = 1 / (0.0105 (t - tK)); with a_t = 0.05
  // the record is used while t - tK < 4.76: ages 0..4, five frames.
  float tau = temporal_ratio(2.f, 2.021f);
  EXPECT_NEAR(tau, 1.0105f, 1e-6f);
  EXPECT_NEAR(temporal_weight(tau, 4), 1.f / (0.0105f * 4), 0.05f);
  EXPECT_EQ(lifespan(tau, 0.05f, 20), 5);
  EXPECT_EQ(lifespan(tau, 0.05f, 3), 3);  // delta_max caps it
  // Darkening counts like brightening: tau = 0.98 -> ages < 2.5 -> 3 frames.
  EXPECT_EQ(lifespan(temporal_ratio(1.f, 0.98f), 0.05f, 20), 3);
  // a_t / |tau - 1| exactly an integer: ages strictly below it.
  EXPECT_EQ(lifespan(1.25f, 0.5f, 20), 2);
}

TEST(Temporal, HardCases) {
  // E0 = 0 and E1 = 0: dark and static, delta_max decides.
  EXPECT_EQ(temporal_ratio(0.f, 0.f), 1.f);
  EXPECT_EQ(lifespan(temporal_ratio(0.f, 0.f), 0.05f, 20), 20);
  // tau = 1 exactly: infinite weight, delta_max decides.
  EXPECT_TRUE(std::isinf(temporal_weight(1.f, 7)));
  EXPECT_EQ(lifespan(1.f, 0.05f, 20), 20);
  // A light switching on: tau huge or infinite, one frame.
  EXPECT_TRUE(std::isinf(temporal_ratio(0.f, 3.f)));
  EXPECT_EQ(lifespan(temporal_ratio(0.f, 3.f), 0.05f, 20), 1);
  EXPECT_EQ(lifespan(temporal_ratio(1e-6f, 3.f), 0.05f, 20), 1);
  // Reprojected estimates that are NaN, infinite or negative: treated as change.
  for (float bad : {std::nanf(""), INFINITY, -1.f}) {
    float tau = temporal_ratio(1.f, bad);
    EXPECT_TRUE(std::isinf(tau)) << bad;
    EXPECT_EQ(lifespan(tau, 0.05f, 20), 1);
  }
  // delta_max = 1: per-frame computation whatever tau is.
  for (float tau : {1.f, 1.001f, 2.f}) EXPECT_EQ(lifespan(tau, 0.05f, 1), 1);
  // Weight at age 0 is infinite: a record is always usable in its own frame.
  EXPECT_TRUE(std::isinf(temporal_weight(1.5f, 0)));
}

TEST(Temporal, RadianceRatioIsBounded) {
  // Coefficients near zero or changing sign do not blow up the ratio.
  std::vector<float> l0 = {1.f, 1e-8f, -1e-8f, 0.f}, l1 = {1.f, -1e-8f, 1e-8f, 1e-9f};
  float tau = radiance_temporal_ratio(l0, l1);
  EXPECT_GE(tau, 1.f);
  EXPECT_LT(tau, 1.0001f);
  // The largest coefficient change over the norm: |0.3| / |(3, 4)| = 0.06.
  EXPECT_NEAR(radiance_temporal_ratio({3.f, 4.f}, {3.3f, 4.f}), 1.06f, 1e-5f);
  EXPECT_EQ(radiance_temporal_ratio({0.f, 0.f}, {0.f, 0.f}), 1.f);
  EXPECT_TRUE(std::isinf(radiance_temporal_ratio({0.f, 0.f}, {0.1f, 0.f})));
  EXPECT_TRUE(std::isinf(radiance_temporal_ratio({1.f, 0.f}, {std::nanf(""), 0.f})));
}

// Issue 16, item 3: tau is colour-aware and no non-finite value propagates.
TEST(Temporal, RedToGreenAtEqualLuminanceShortensTheLife) {
  Color red(1, 0, 0);
  Color green(0, luminance(red) / luminance(Color(0, 1, 0)), 0);
  ASSERT_NEAR(luminance(red), luminance(green), 1e-6f);
  EXPECT_EQ(lifespan(temporal_ratio(luminance(red), luminance(green)), 0.05f, 20),
            20);  // the paper's rule
  EXPECT_EQ(lifespan(temporal_ratio(red, green), 0.05f, 20), 1);
  // Grey light: the luminance tau.
  EXPECT_NEAR(temporal_ratio(Color(2.f), Color(2.021f)), temporal_ratio(2.f, 2.021f), 1e-6f);
  // Noise in a nearly black channel is not a change of the record's light.
  float tau = temporal_ratio(Color(1, 1, 0.001f), Color(1, 1, 0.002f));
  EXPECT_LT(std::abs(tau - 1.f), 0.03f);
  // One channel dimming by 10 % while the others stay: a 10 % change.
  EXPECT_NEAR(temporal_ratio(Color(1, 0.5f, 0.5f), Color(1, 0.45f, 0.5f)), 0.9f, 1e-5f);
  EXPECT_EQ(lifespan(temporal_ratio(Color(1), Color(1, std::nanf(""), 1)), 0.05f, 20), 1);
}

TEST(Temporal, RadianceTauIsPerChannelAndGuardsBothFrames) {
  std::vector<Color> red = {Color(1, 0, 0), Color(0.2f, 0, 0)},
                     green = {Color(0, 1, 0), Color(0, 0.2f, 0)};
  EXPECT_EQ(lifespan(radiance_temporal_ratio(red, green), 0.05f, 20), 1);
  EXPECT_EQ(radiance_temporal_ratio(red, red), 1.f);
  std::vector<Color> bad = red;
  bad[1].y = std::nanf("");
  EXPECT_TRUE(
      std::isinf(radiance_temporal_ratio(bad, red)));  // NaN at t (was: tau NaN, life delta_max)
  EXPECT_TRUE(std::isinf(radiance_temporal_ratio(red, bad)));
  EXPECT_EQ(lifespan(radiance_temporal_ratio(bad, red), 0.05f, 20), 1);
  std::vector<float> lbad = {1.f, std::nanf("")};
  EXPECT_TRUE(std::isinf(radiance_temporal_ratio(lbad, std::vector<float>{1.f, 0.f})));
}

TEST(Temporal, ChordDeviationIsTheBendFromALine) {
  // A steady ramp, measured at ages 1 and 2, then at 4: on the line, no bend.
  const Color E0(1.f);
  std::vector<std::pair<int, Color>> seen = {{1, Color(1.1f)}, {2, Color(1.2f)}};
  EXPECT_NEAR(chord_deviation(E0, seen, 4, Color(1.4f)), 0.f, 1e-6f);
  // It stopped at age 1: the line from 1 to 1.2 passes 1.1 there, 1.0 is 9 % off.
  EXPECT_NEAR(chord_deviation(E0, {{1, Color(1.f)}}, 2, Color(1.2f)), 1.f - 1.f / 1.1f, 1e-6f);
  // The largest distance over the measurements decides; a channel alone is enough.
  seen = {{1, Color(1.f, 1.f, 1.05f)}, {2, Color(1.f, 1.f, 1.2f)}};
  EXPECT_NEAR(chord_deviation(E0, seen, 4, Color(1.f, 1.f, 1.2f)), 1.2f / 1.1f - 1.f, 1e-6f);
  EXPECT_NEAR(chord_deviation(E0, seen, 4, Color(1.f)), 0.2f, 1e-6f);
  // Dark and static: no bend; light from nothing mid-life, NaN or a negative value: infinite.
  EXPECT_EQ(chord_deviation(Color(0.f), {{1, Color(0.f)}}, 2, Color(0.f)), 0.f);
  EXPECT_TRUE(std::isinf(chord_deviation(Color(0.f), {{1, Color(1.f)}}, 2, Color(0.f))));
  EXPECT_TRUE(std::isinf(chord_deviation(E0, {{1, Color(NAN)}}, 2, Color(1.f))));
  EXPECT_TRUE(std::isinf(chord_deviation(E0, {{1, Color(1.f)}}, 2, Color(NAN))));
  EXPECT_TRUE(std::isinf(chord_deviation(E0, {{1, Color(-1.f)}}, 2, Color(1.f))));
  // Nothing measured between: nothing to bend.
  EXPECT_EQ(chord_deviation(E0, {}, 2, Color(3.f)), 0.f);
}

TEST(Temporal, RecheckByHand) {
  // Age 2, 6.25 % changed since birth, a_t = 0.25: tau = 1 + 1/32 a frame,
  // ages below 8 qualify: lives 8 frames, checked again at 4 (exact in floats).
  Recheck r = recheck_life(0.0625f, 2, 0.25f, 1000);
  EXPECT_FALSE(r.ended);
  EXPECT_EQ(r.tau, 1.03125f);
  EXPECT_EQ(r.lifespan, 8);
  EXPECT_EQ(r.next_check, 4);
  // Age 8 with 4.8 %: tau = 1.006, ages below 8.33: 9 frames, no re-check at 16.
  r = recheck_life(0.048f, 8, 0.05f, 1000);
  EXPECT_EQ(r.lifespan, 9);
  EXPECT_EQ(r.next_check, 0);
  // No change: delta_max bounds it; the next check comes if the life reaches it.
  r = recheck_life(0.f, 2, 0.05f, 1000);
  EXPECT_EQ(r.lifespan, 1000);
  EXPECT_EQ(r.next_check, 4);
  EXPECT_EQ(recheck_life(0.f, 16, 0.05f, 20).next_check, 0);
  // The trend rule's denser schedule: 2, 3, 4, 6, 9, 13, 19, ...
  std::vector<int> ages{2};
  while (ages.size() < 7)
    ages.push_back(recheck_life(0.f, ages.back(), 0.05f, 1000, true).next_check);
  EXPECT_EQ(ages, (std::vector<int>{2, 3, 4, 6, 9, 13, 19}));
  EXPECT_EQ(recheck_life(0.f, 13, 0.05f, 19, true).next_check, 0);
  // A change over the last 2 frames of 10 (lights that started to move): the
  // rate is 1/32 a frame from frame 8, a_t = 0.25 is reached 8 frames in,
  // and the next check doubles the span (the dense one adds half of it).
  r = recheck_life(0.0625f, 10, 0.25f, 1000, false, 2);
  EXPECT_EQ(r.tau, 1.03125f);
  EXPECT_EQ(r.lifespan, 16);
  EXPECT_EQ(r.next_check, 12);
  EXPECT_EQ(recheck_life(0.0625f, 10, 0.25f, 1000, true, 2).next_check, 11);
  // A span of the whole age is the rule above.
  EXPECT_EQ(recheck_life(0.0625f, 2, 0.25f, 1000, false, 2).lifespan, 8);
  // At least one frame more than its age, even where the rate says less.
  EXPECT_EQ(recheck_life(0.049f, 2, 0.05f, 1000).lifespan, 3);
  // a_t reached, or a NaN measurement: ends at this age.
  for (float total : {0.05f, 0.3f, std::nanf(""), INFINITY}) {
    r = recheck_life(total, 4, 0.05f, 1000);
    EXPECT_TRUE(r.ended) << total;
    EXPECT_EQ(r.lifespan, 4) << total;
    EXPECT_EQ(r.next_check, 0) << total;
  }
}

namespace {
// A 4 x 4 grid of radiance 1 everywhere, hits at distance 2.
HemisphereSamples flat_grid() {
  HemisphereSamples g;
  g.resize(4, 4);
  for (size_t i = 0; i < g.L.size(); ++i) g.L[i] = Color(1), g.dist[i] = 2.f;
  return g;
}
}  // namespace

TEST(Temporal, GridChangeSplitsTheCellsWhereGeometryMoved) {
  HemisphereSamples a = flat_grid(), b = flat_grid();
  const float cell = kPi / 16.f;       // one cell's share of E
  b.L[0] = Color(3);                   // its light changed, the hit stayed
  b.L[5] = Color(0), b.dist[5] = 1.f;  // a mover came: darker, nearer
  b.L[6] = Color(2), b.dist[6] = 5.f;  // one left: the wall behind
  GridChange g = grid_change(a, b);
  EXPECT_NEAR(g.fixed.x, 2 * cell, 1e-6);
  EXPECT_NEAR(g.moved.x, 0.f, 1e-6);                          // -1 + 1
  EXPECT_NEAR(g.moved_noise.x, std::sqrt(2.f) * cell, 1e-6);  // sqrt(1 + 1)
  EXPECT_EQ(g.moved_cells, 2);
  EXPECT_NEAR((g.fixed + g.moved).y, hemisphere_irradiance(b).y - hemisphere_irradiance(a).y, 1e-6);
  // Grids of different sizes: all of the change is the movers' and counts.
  HemisphereSamples c;
  c.resize(2, 2);
  GridChange h = grid_change(a, c);
  EXPECT_EQ(h.moved_cells, 0);
  Color E1 = hemisphere_irradiance(c);
  EXPECT_EQ(significant_change(hemisphere_irradiance(a), E1, h, 2.f), E1);
}

TEST(Temporal, OnlyTheMoversChangeBeyondItsNoiseCounts) {
  const Color E0(1), sigma(0.02f);
  // Movers' change within 2 standard errors: none of it; the fixed cells' all of it.
  GridChange noise{Color(0.01f), Color(0.03f, -0.03f, 0.f), sigma, 40};
  Color e = significant_change(E0, E0 + noise.fixed + noise.moved, noise, 2.f);
  EXPECT_FLOAT_EQ(e.x, 1.01f);
  EXPECT_FLOAT_EQ(e.y, 1.01f);
  EXPECT_FLOAT_EQ(e.z, 1.01f);
  EXPECT_FLOAT_EQ(temporal_ratio(E0, e), 1.01f);  // a life of 5 frames at a_t 0.05, not 1
  // Beyond them (an object filling many cells one way): all of it.
  GridChange big{Color(0), Color(-0.1f), sigma, 40};
  e = significant_change(E0, E0 + big.moved, big, 2.f);
  EXPECT_FLOAT_EQ(e.x, 0.9f);
  // Too few moved cells to tell (one bright mover entering one cell: its
  // change is its own standard error): all of it counts.
  GridChange one{Color(0), Color(0.03f), Color(0.03f), 1};
  EXPECT_FLOAT_EQ(significant_change(E0, E0 + one.moved, one, 1.f).x, 1.03f);
  // z = 0 (the paper): E1 itself; NaN passes through to temporal_ratio.
  e = significant_change(E0, E0 + noise.fixed + noise.moved, noise, 0.f);
  EXPECT_FLOAT_EQ(e.x, 1.04f);
  e = significant_change(E0, Color(NAN), noise, 2.f);
  EXPECT_TRUE(std::isnan(e.x));
  EXPECT_TRUE(std::isinf(temporal_ratio(E0, e)));
}

TEST(Temporal, SphereCoverIsTheProjectedAreaOfTheSpheresCap) {
  // (1 / pi) of the integral of cos over the directions that meet the
  // sphere, above the horizon, by a fine grid on the hemisphere.
  auto integral = [](const V3f& c, float r) {
    const int n = 1200;
    double s = 0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < 2 * n; ++j) {
        double th = (i + 0.5) * (kPi / 2) / n, ph = (j + 0.5) * kPi / n;
        V3f d(float(std::sin(th) * std::cos(ph)), float(std::sin(th) * std::sin(ph)),
              float(std::cos(th)));
        float b = d.dot(c), disc = b * b - (c.length2() - r * r);
        if (disc >= 0.f && b > 0.f) s += std::cos(th) * std::sin(th) * (kPi / 2 / n) * (kPi / n);
      }
    return float(s / kPi);
  };
  const V3f p(0), n(0, 0, 1);
  for (V3f c : {V3f(0, 0, 2), V3f(1, 0, 1.5f), V3f(0.3f, -0.4f, 3)}) {
    float exact = integral(c, 0.5f);
    EXPECT_NEAR(sphere_cover(p, n, c, 0.5f), exact, 0.01f * exact) << c;
  }
  // Across the horizon the bound holds; below it, nothing; inside, all.
  for (V3f c : {V3f(2, 0, 0.2f), V3f(2, 0, -0.2f), V3f(1, 1, 0)})
    EXPECT_GE(sphere_cover(p, n, c, 0.5f), integral(c, 0.5f)) << c;
  EXPECT_EQ(sphere_cover(p, n, V3f(0, 0, -2), 0.5f), 0.f);
  // No jump where a sphere touches the horizon (a cube sliding on a floor):
  // just above and just below the tangent give the same cover to 0.1 %.
  const float d = 2.f, r = 0.5f, ct = r / d;
  for (float e : {1e-4f, 1e-3f}) {
    float above = sphere_cover(p, n, d * V3f(std::sqrt(1.f - (ct + e) * (ct + e)), 0, ct + e), r);
    float below = sphere_cover(p, n, d * V3f(std::sqrt(1.f - (ct - e) * (ct - e)), 0, ct - e), r);
    EXPECT_NEAR(above, below, 0.001f * above + 2.f * e) << e;
  }
  // Degenerate spheres: a point covers nothing; NaN gives no NaN change.
  EXPECT_EQ(sphere_cover(p, n, V3f(0, 0, 2), 0.f), 0.f);
  BoundingSphere bad{V3f(NAN), 0.3f};
  EXPECT_FALSE(std::isnan(cover_change(p, n, bad, BoundingSphere{V3f(0, 0, 2), 0.3f})));
  EXPECT_EQ(sphere_cover(p, n, V3f(0, 0, 0.2f), 0.5f), 1.f);
}

TEST(Temporal, CoverChangeSeesASphereSlideAcrossTheView) {
  const V3f p(0), n(0, 0, 1);
  BoundingSphere a{V3f(0, 0, 2), 0.3f}, none{V3f(0), -1.f};
  float f = sphere_cover(p, n, a.c, a.r);
  EXPECT_EQ(cover_change(p, n, a, a), 0.f);
  EXPECT_FLOAT_EQ(cover_change(p, n, none, a), f);  // came into view
  EXPECT_FLOAT_EQ(cover_change(p, n, a, none), f);  // left it
  // Slid sideways past its own width, at about the same cover: what it hides is new.
  BoundingSphere side{V3f(1.2f, 0, 2), 0.3f};
  float g = sphere_cover(p, n, side.c, side.r);
  EXPECT_NEAR(cover_change(p, n, a, side), f + g, 1e-6f);
  // Nudged, but asked only whether it passed more than the two covers: their sum.
  BoundingSphere nudged{V3f(0.2f, 0, 2), 0.3f};
  EXPECT_EQ(cover_change(p, n, a, nudged, 1.f), f + sphere_cover(p, n, nudged.c, nudged.r));
  EXPECT_LT(cover_change(p, n, a, nudged), f);
  // Came nearer along its direction: the larger cap holds the smaller one.
  BoundingSphere near{V3f(0, 0, 1), 0.3f};
  EXPECT_NEAR(cover_change(p, n, a, near), sphere_cover(p, n, near.c, near.r) - f, 1e-6f);
  // A small shift changes it a little, continuously.
  BoundingSphere nudge{V3f(0.05f, 0, 2), 0.3f};
  float c = cover_change(p, n, a, nudge);
  EXPECT_GT(c, 0.f);
  EXPECT_LT(c, 0.3f * f);
}
