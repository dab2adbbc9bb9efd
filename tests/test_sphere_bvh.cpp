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

// Many movers give the answer of each mover alone, for both of
// direct_unchanged's tests (the cone to the lights' ball, and one estimate's
// shadow rays). With one mover the tree holds a single leaf, whose answers
// FrameChange.MoversNearAShadowRay... checks against the geometry.
TEST(FrameChange, ManyMoversAnswerAsEachAloneDoes) {
  Sampler rng(5);
  FrameChange many;
  many.usable = true;
  many.moved = {0};
  many.lights = {V3f(0, 4, 0), 0.5f};
  many.punctual.push_back(V3f(2, 4, 1));
  std::vector<BoundingSphere> movers(200);
  for (auto& m : movers) m = {in_box(rng, 4), 0.05f + 0.1f * rng.next()};
  many.set_movers(movers);
  std::vector<FrameChange> alone(movers.size(), many);
  for (size_t i = 0; i < movers.size(); ++i) alone[i].set_movers({movers[i]});
  int unchanged[2] = {0, 0};
  for (int q = 0; q < 2000; ++q) {
    V3f x = in_box(rng, 4), e = many.lights.c + in_box(rng, 0.3f);
    if (q % 5 == 0) e = V3f(NAN);  // no emitter sample: the point light's ray alone
    bool cone = true, rays = true;
    for (const FrameChange& a : alone) {
      cone = cone && a.direct_unchanged(0, x);
      rays = rays && a.direct_unchanged(0, x, e);
    }
    ASSERT_EQ(many.direct_unchanged(0, x), cone) << "query " << q;
    ASSERT_EQ(many.direct_unchanged(0, x, e), rays) << "query " << q;
    unchanged[0] += cone;
    unchanged[1] += rays;
  }
  EXPECT_GT(unchanged[0], 50);  // both answers occur
  EXPECT_LT(unchanged[0], 1950);
  EXPECT_GT(unchanged[1], 50);
  EXPECT_LT(unchanged[1], 1950);
}
