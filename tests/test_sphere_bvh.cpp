// The movers' sphere tree answers as the loop over every mover does.
#include <gtest/gtest.h>

#include <vector>

#include "renderer/core/sampler.h"
#include "renderer/render/frame_change.h"
#include "renderer/render/sphere_bvh.h"

using namespace trc;

namespace {
V3f in_box(Sampler& rng, float h) {
  return V3f(h * (2 * rng.next() - 1), h * (2 * rng.next() - 1), h * (2 * rng.next() - 1));
}
float segment_distance(const V3f& q, const V3f& a, const V3f& b) {
  V3f ab = b - a;
  float s = std::clamp((q - a).dot(ab) / ab.length2(), 0.f, 1.f);
  return (q - (a + ab * s)).length();
}
}  // namespace

TEST(SphereBvh, AnyAnswersAsTheLoopOverEverySphere) {
  Sampler rng(11);
  for (int n : {0, 1, 3, 5, 17, 300}) {
    std::vector<BoundingSphere> s(static_cast<size_t>(n));
    for (auto& b : s) b = {in_box(rng, 5), 0.02f + 0.3f * rng.next()};
    SphereBvh tree(s, 1e-4f);
    EXPECT_EQ(tree.size(), size_t(n));
    int hits = 0;
    for (int q = 0; q < 3000; ++q) {
      V3f a = in_box(rng, 6), b = in_box(rng, 6);
      auto meets = [&](uint32_t i) { return segment_distance(s[i].c, a, b) <= s[i].r; };
      bool loop = false;
      for (uint32_t i = 0; i < uint32_t(n); ++i) loop = loop || meets(i);
      bool tree_says =
          tree.any([&](const Imath::Box3f& box) { return segment_meets_box(a, b, box); }, meets);
      ASSERT_EQ(tree_says, loop) << n << " spheres, query " << q;
      hits += loop;
    }
    if (n >= 17) {  // both answers occur
      EXPECT_GT(hits, 20) << n;
      EXPECT_LT(hits, 2980) << n;
    }
  }
}

TEST(SphereBvh, SegmentBoxTestIsClosedAndHandlesAxisParallelSegments) {
  Imath::Box3f box(V3f(0), V3f(1));
  EXPECT_TRUE(segment_meets_box(V3f(-1, 0.5f, 0.5f), V3f(2, 0.5f, 0.5f), box));
  EXPECT_TRUE(segment_meets_box(V3f(-1, 1, 1), V3f(0, 1, 1), box));  // touches a corner
  EXPECT_FALSE(segment_meets_box(V3f(-1, 1.01f, 0.5f), V3f(2, 1.01f, 0.5f), box));
  EXPECT_FALSE(segment_meets_box(V3f(-2, 0.5f, 0.5f), V3f(-0.1f, 0.5f, 0.5f), box));  // stops short
  EXPECT_TRUE(segment_meets_box(V3f(0.5f), V3f(0.5f), box));  // a point inside
}

// The tree gives the answers of the loop over every mover with the same
// exact tests, for both of direct_unchanged's queries (the cone to the
// lights' ball, and one estimate's shadow rays): at points near the scene,
// near the tests' margins, and 10 km away, where the tests round at the
// point's scale (found in review: a padding from the movers' coordinates
// alone skipped a mover the loop counted).
TEST(FrameChange, TheMoversTreeAnswersAsTheLoopOverEveryMover) {
  Sampler rng(5);
  FrameChange c;
  c.usable = true;
  c.moved = {0};
  c.lights = {V3f(0, 4, 0), 0.5f};
  c.punctual.push_back(V3f(2, 4, 1));
  std::vector<BoundingSphere> movers(200);
  for (auto& m : movers) m = {in_box(rng, 4), 0.05f + 0.1f * rng.next()};
  c.set_movers(movers);
  auto loop = [&](const V3f& x, const V3f* e) {
    for (const BoundingSphere& m : c.movers)
      if (e ? mover_near_segments(m, x, *e, c.punctual) : mover_near_cone(m, x, c.lights))
        return false;
    return true;
  };
  int unchanged[2] = {0, 0};
  for (int q = 0; q < 3000; ++q) {
    V3f x = in_box(rng, 4), e = c.lights.c + in_box(rng, 0.3f);
    if (q % 3 == 1) {  // beside a mover, at about its margin
      const BoundingSphere& m = movers[size_t(q) % movers.size()];
      V3f d = in_box(rng, 1);
      x = m.c + d / std::max(d.length(), 1e-3f) * (m.r + 1e-4f * (2 * rng.next() - 1));
    }
    if (q % 5 == 0) e = V3f(NAN);  // no emitter sample: the point light's ray alone
    ASSERT_EQ(c.direct_unchanged(0, x), loop(x, nullptr)) << "query " << q;
    ASSERT_EQ(c.direct_unchanged(0, x, e), loop(x, &e)) << "query " << q;
    unchanged[0] += loop(x, nullptr);
    unchanged[1] += loop(x, &e);
  }
  EXPECT_GT(unchanged[0], 50);  // both answers occur
  EXPECT_LT(unchanged[0], 2950);
  EXPECT_GT(unchanged[1], 50);
  EXPECT_LT(unchanged[1], 2950);
  // Far away: the review's case, and random ones 10 km out.
  FrameChange far;
  far.usable = true;
  far.moved = {0};
  far.lights = {V3f(0.33f, 0.3f, 0.3f), 0.f};
  far.set_movers({{V3f(0.3126f, 0.3f, 0.3f), 0.f}});
  V3f x(1e6f, 0.3f, 0.3f);
  EXPECT_EQ(far.direct_unchanged(0, x), !mover_near_cone(far.movers[0], x, far.lights));
  for (int q = 0; q < 3000; ++q) {
    far.lights = {in_box(rng, 1), 0.2f * rng.next()};
    far.punctual = {far.lights.c};
    BoundingSphere m = {in_box(rng, 1), 0.01f * rng.next()};
    far.set_movers({m});
    x = V3f(1e4f * (2 * rng.next() - 1), in_box(rng, 1).y, in_box(rng, 1).z);
    V3f e = far.lights.c;
    ASSERT_EQ(far.direct_unchanged(0, x), !mover_near_cone(m, x, far.lights)) << q;
    ASSERT_EQ(far.direct_unchanged(0, x, e), !mover_near_segments(m, x, e, far.punctual)) << q;
  }
}
