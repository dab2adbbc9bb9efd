// The light tree (/lights/pick "tree"): its picks follow the pmf it reports
// (chi-square), the pmf sums to at most one and is never zero for an emitter that
// can light the point (no bias), the cones it unions hold their parts, and on
// a floor under many lamps it has far less noise than the power pick at the
// same spp, with the same mean (MIS weights included: the BSDF side asks the
// tree for the same pmf).
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gltf_builder.h"
#include "renderer/core/sampler.h"
#include "renderer/render/light_bvh.h"
#include "test_job.h"

namespace trc {
namespace {

using test::GltfBuilder;
using test::mean_luminance;
using test::random_unit;
using test::rmse_luminance;
using test::temp_dir;
using test::TestJob;
using test::write_settings;

struct Tri {
  V3f a, b, c, n;
  bool two_sided;
};

// n triangles scattered in a 4 m box, random sizes, facings and powers (some zero).
std::vector<Tri> random_triangles(int n, Sampler& s, std::vector<LightBounds>& bounds) {
  std::vector<Tri> tris;
  for (int i = 0; i < n; ++i) {
    V3f o(4.f * s.next() - 2.f, 4.f * s.next() - 2.f, 4.f * s.next() - 2.f);
    float size = 0.05f + 0.5f * s.next();
    Tri t{o, o + size * random_unit(s), o + size * random_unit(s), V3f(0), s.next() < 0.2f};
    t.n = normalize_or((t.b - t.a).cross(t.c - t.a), V3f(0, 0, 1));
    tris.push_back(t);
    LightBounds lb;
    lb.box.extendBy(t.a);
    lb.box.extendBy(t.b);
    lb.box.extendBy(t.c);
    lb.w = t.n;
    lb.phi = i % 11 == 3 ? 0.f : 0.1f + 10.f * s.next() * s.next();
    lb.two_sided = t.two_sided;
    bounds.push_back(lb);
  }
  return tris;
}

// Whether some point of triangle t can send light to p (normal n): in front
// of p and (one-sided) on the emitting side. Tested at a grid of barycentrics.
bool can_light(const Tri& t, const V3f& p, const V3f& n) {
  for (int i = 0; i <= 8; ++i)
    for (int j = 0; i + j <= 8; ++j) {
      V3f q = t.a + (t.b - t.a) * (float(i) / 8.f) + (t.c - t.a) * (float(j) / 8.f);
      V3f d = q - p;
      float front = t.two_sided ? std::abs(d.dot(t.n)) : -d.dot(t.n);
      if (d.dot(n) > 1e-5f && front > 1e-5f) return true;
    }
  return false;
}

TEST(LightTree, PmfSumsToOneAndIsNeverZeroWhereAnEmitterCanLight) {
  Sampler s(7);
  std::vector<LightBounds> bounds;
  std::vector<Tri> tris = random_triangles(300, s, bounds);
  LightBvh tree(bounds);
  ASSERT_FALSE(tree.empty());
  EXPECT_LE(tree.depth(), 20);  // 270 lit triangles: balanced, not a list
  int lit_points = 0;
  double total = 0;
  for (int k = 0; k < 200; ++k) {
    V3f p(6.f * s.next() - 3.f, 6.f * s.next() - 3.f, 6.f * s.next() - 3.f), n = random_unit(s);
    double sum = 0;
    bool any = false;
    for (size_t e = 0; e < tris.size(); ++e) {
      float pmf = tree.pmf(int(e), p, n);
      EXPECT_GE(pmf, 0.f);
      sum += pmf;
      if (bounds[e].phi == 0.f) {
        EXPECT_EQ(pmf, 0.f) << "a zero-power emitter is never picked";
      } else if (can_light(tris[e], p, n)) {
        EXPECT_GT(pmf, 0.f) << "emitter " << e << " lights point " << k << " but is never picked";
        any = true;
      }
    }
    // At most one: a walk may reach a node whose children both turn out
    // dark at p (their bounds are tighter than its own); that sample is lost,
    // which costs noise, not bias.
    EXPECT_LE(sum, 1.0 + 1e-4) << "point " << k;
    if (any) ++lit_points, total += sum;
  }
  EXPECT_GT(lit_points, 150);
  // Measured 0.77 here, with triangles facing every way around p.
  EXPECT_GT(total / lit_points, 0.7) << "most walks end at an emitter";
}

TEST(LightTree, PicksFollowTheReportedPmf) {
  Sampler s(11);
  std::vector<LightBounds> bounds;
  std::vector<Tri> tris = random_triangles(64, s, bounds);
  LightBvh tree(bounds);
  for (int k = 0; k < 4; ++k) {
    V3f p(0.5f * k - 1.f, -2.5f, 0.3f), n = normalize_or(V3f(0.2f * k, 1, 0.1f), V3f(0, 1, 0));
    const int draws = 200000;
    std::vector<double> count(tris.size(), 0), rescaled_hist(10, 0);
    double lost = 0, lost_expected = draws;
    Sampler u(100 + uint64_t(k));
    for (int i = 0; i < draws; ++i) {
      float pmf, r;
      int e = tree.pick(u.next(), p, n, pmf, &r);
      if (e < 0) {
        lost += 1;
        continue;
      }
      ASSERT_EQ(pmf, tree.pmf(e, p, n)) << "pick() and pmf() must give the same float";
      ASSERT_TRUE(r >= 0.f && r < 1.f);
      count[size_t(e)] += 1;
      rescaled_hist[size_t(r * 10.f)] += 1;
    }
    double chi2 = 0;
    int dof = -1;
    for (size_t e = 0; e < tris.size(); ++e) {
      double expected = draws * double(tree.pmf(int(e), p, n));
      if (expected == 0) {
        EXPECT_EQ(count[e], 0);
        continue;
      }
      chi2 += (count[e] - expected) * (count[e] - expected) / expected;
      lost_expected -= expected;
      ++dof;
    }
    if (lost_expected > 1) {  // walks that ended dark are a bin of their own
      chi2 += (lost - lost_expected) * (lost - lost_expected) / lost_expected;
      ++dof;
    }
    ASSERT_GE(dof, 20);
    // Chi-square with dof >= 20: mean dof, sd sqrt(2 dof); 5 sd is far beyond chance.
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof)) << "point " << k;
    // The rescaled number stays uniform (it places the point on the triangle).
    double c2 = 0;
    double per_bin = (draws - lost) / 10.0;
    for (double h : rescaled_hist) c2 += (h - per_bin) * (h - per_bin) / per_bin;
    EXPECT_LT(c2, 9 + 5 * std::sqrt(18.0));
  }
}

TEST(LightTree, ConeUnionHoldsBothCones) {
  Sampler s(3);
  for (int k = 0; k < 2000; ++k) {
    DirectionCone a{random_unit(s), std::cos(kPi * s.next() * s.next())};
    DirectionCone b{random_unit(s), std::cos(kPi * s.next() * s.next())};
    if (k % 10 == 0) b.w = a.w;  // nested cones
    // Axes nearly parallel or nearly opposite: their cross product is mostly rounding.
    if (k % 10 == 1) b.w = normalize_or(a.w + 1e-4f * random_unit(s), a.w);
    if (k % 10 == 2) b.w = normalize_or(-a.w + 1e-4f * random_unit(s), -a.w);
    DirectionCone u = cone_union(a, b);
    EXPECT_NEAR(u.w.length(), 1.f, 1e-5f);
    // Every direction on each cone's rim (the farthest from the union's axis).
    for (const DirectionCone& c : {a, b}) {
      V3f t = normalize_or(c.w.cross(std::abs(c.w.x) < 0.9f ? V3f(1, 0, 0) : V3f(0, 1, 0)),
                           V3f(0, 0, 1));
      V3f bt = c.w.cross(t);
      float sin_c = std::sqrt(std::max(0.f, 1.f - c.cos_theta * c.cos_theta));
      for (int j = 0; j < 64; ++j) {
        float phi = 2.f * kPi * float(j) / 64.f;
        V3f d = c.w * c.cos_theta + (t * std::cos(phi) + bt * std::sin(phi)) * sin_c;
        EXPECT_GE(d.dot(u.w), u.cos_theta - 1e-6f) << "cone " << k;
      }
    }
  }
  EXPECT_TRUE(cone_union(DirectionCone{}, DirectionCone{V3f(1, 0, 0), 0.5f}).cos_theta == 0.5f);
}

TEST(LightTree, ALoneEmitterFacingAwayIsNotPicked) {
  LightBounds b;
  b.box.extendBy(V3f(-1, 1, -1));
  b.box.extendBy(V3f(1, 1, 1));
  b.w = V3f(0, 1, 0);  // faces up, away from the floor below it
  b.phi = 1;
  LightBvh tree({b});
  float pmf;
  EXPECT_EQ(tree.pick(0.5f, V3f(0, -3, 0), V3f(0, 1, 0), pmf), -1);
  EXPECT_EQ(tree.pmf(0, V3f(0, -3, 0), V3f(0, 1, 0)), 0.f);
  EXPECT_EQ(tree.pick(0.5f, V3f(0, 4, 0), V3f(0, -1, 0), pmf), 0);  // a ceiling above it
  EXPECT_EQ(pmf, 1.f);
}

// A 12 x 12 m floor under 64 small lamps in a grid, 1 m above it: the
// power pick spends 63 of 64 samples on lamps far from any floor point.
std::string many_lamps_scene(const std::string& dir) {
  GltfBuilder b;
  int floor = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(6, 0, floor)}});
  int lamp_mat = b.lambert(0.f, 40.f);
  int lamp = b.quad_y(0.1f, 0, lamp_mat, true);
  for (int i = 0; i < 8; ++i)
    for (int j = 0; j < 8; ++j)
      b.node({{"mesh", lamp}, {"translation", {-5.25f + 1.5f * i, 1.f, -5.25f + 1.5f * j}}});
  b.camera({0, 9, 0}, 1.2f, {-0.7071068f, 0, 0, 0.7071068f});  // straight down
  b.write(dir, "lamps");
  return write_settings(dir,
                        {{"scene", "lamps.gltf"},
                         {"resolution", {24, 24}},
                         {"spp", 4},
                         {"path", {{"max_bounces", 0}}}},
                        "lamps.json");
}

TEST(LightTree, ManyLampsSameMeanFarLessNoiseThanThePowerPick) {
  std::string file = many_lamps_scene(temp_dir("light_tree"));
  Film ref = TestJob(file, {{"/lights/pick", "tree"}, {"/spp", 1024}}).render();
  Film tree = TestJob(file, {{"/lights/pick", "tree"}}).render();
  Film power = TestJob(file, {{"/lights/pick", "power"}}).render();
  Film power_long = TestJob(file, {{"/lights/pick", "power"}, {"/spp", 1024}}).render();
  // The same light (the floor's mean, 576 pixels x 1024 samples each).
  EXPECT_NEAR(mean_luminance(power_long) / mean_luminance(ref), 1.0, 0.01);
  EXPECT_NEAR(mean_luminance(tree) / mean_luminance(ref), 1.0, 0.03);
  // At 4 spp the power pick's error is several times the tree's.
  double rt = rmse_luminance(tree, ref), rp = rmse_luminance(power, ref);
  // A pure function of the point: the same pixels on one thread.
  Film one = TestJob(file, {{"/lights/pick", "tree"}}).render(nullptr, 1);
  for (size_t i = 0; i < one.pixel_count(); ++i) ASSERT_EQ(one.beauty[i], tree.beauty[i]);
  EXPECT_GT(rp, 2.5 * rt) << "measured 3.3: tree " << rt << ", power " << rp;
}

}  // namespace
}  // namespace trc
