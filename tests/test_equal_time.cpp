// The bench's equal-time ratios rest on two pieces of math: the path tracer's
// error at another time, read off its points in log-log, and the Pareto front.
#include <gtest/gtest.h>

#include <cmath>

#include "renderer/bench/equal_time.h"

using namespace trc;

TEST(EqualTime, ThePathTracersErrorBetweenItsPointsFollowsItsPowerLaw) {
  // error = 0.1 / sqrt(t): a power law is a straight line in log-log, so the
  // value between (and beyond) the points is the law's own, whatever their order.
  std::vector<std::pair<double, double>> pts = {{4.0, 0.05}, {1.0, 0.1}, {16.0, 0.025}};
  EXPECT_NEAR(loglog_at(pts, 2.0), 0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(loglog_at(pts, 9.0), 0.1 / 3.0, 1e-12);
  EXPECT_NEAR(loglog_at(pts, 0.25), 0.2, 1e-12);     // before the first: the first segment's slope
  EXPECT_NEAR(loglog_at(pts, 64.0), 0.0125, 1e-12);  // after the last: the last segment's
  EXPECT_DOUBLE_EQ(loglog_at(pts, 4.0), 0.05);
  // A kink: each side uses its own segment, not a fit through all three.
  std::vector<std::pair<double, double>> kink = {{1.0, 0.1}, {4.0, 0.05}, {16.0, 0.05}};
  EXPECT_NEAR(loglog_at(kink, 2.0), 0.1 / std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(loglog_at(kink, 8.0), 0.05, 1e-12);
  // Nothing to read it from.
  EXPECT_TRUE(std::isnan(loglog_at({{1.0, 0.1}}, 2.0)));
  EXPECT_TRUE(std::isnan(loglog_at(pts, 0.0)));
}

TEST(EqualTime, TheParetoFrontKeepsThePointsNoOtherBeatsInBoth) {
  std::vector<std::pair<double, double>> p = {
      {1.0, 0.5},   // fastest
      {2.0, 0.2},   // on the front
      {3.0, 0.3},   // beaten by (2, 0.2)
      {4.0, 0.1},   // most accurate
      {2.0, 0.2}};  // a tie with another point: neither beats the other
  std::vector<bool> f = pareto(p);
  EXPECT_EQ(f, (std::vector<bool>{true, true, false, true, true}));
}
