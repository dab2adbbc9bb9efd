// The facing pick (/lights/pick "facing"): one-sided emitters are paired with
// the most nearly opposite triangle of their mesh, and a draw of an emitter
// whose back the point sees goes to its partner. Tested: the pairs (an
// involution, opposite normals, never across meshes, never two-sided or
// dark emitters); the pmf it reports sums to one, is never zero for an
// emitter the point can see the front of, and is what pick() returns
// (chi-square); on a floor under an emissive ball, the same mean as the
// power pick with less noise, and the same pixels on one thread or two;
// with no pairs (a quad lamp), the same pixels as the power pick.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "gltf_builder.h"
#include "renderer/core/sampler.h"
#include "renderer/render/emitter_pairs.h"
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

// A UV ball of radius r about c, triangles wound counter-clockwise seen from
// outside (glTF's front), no degenerate ones at the poles.
void ball(float r, const V3f& c, int stacks, int slices, std::vector<float>& pos,
          std::vector<uint32_t>& idx) {
  auto vertex = [&](int i, int j) {
    float th = kPi * float(i) / float(stacks), ph = 2.f * kPi * float(j) / float(slices);
    V3f v = c + r * V3f(std::sin(th) * std::cos(ph), std::cos(th), std::sin(th) * std::sin(ph));
    pos.insert(pos.end(), {v.x, v.y, v.z});
    return uint32_t(pos.size() / 3 - 1);
  };
  auto tri = [&](uint32_t a, uint32_t b, uint32_t d) {
    auto at = [&](uint32_t k) { return V3f(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]); };
    V3f n = (at(b) - at(a)).cross(at(d) - at(a));
    if (n.dot((at(a) + at(b) + at(d)) / 3.f - c) < 0.f) std::swap(b, d);  // outward
    idx.insert(idx.end(), {a, b, d});
  };
  for (int i = 0; i < stacks; ++i)
    for (int j = 0; j < slices; ++j) {
      // Separate corners per triangle keep the test free of shared-vertex assumptions.
      if (i > 0) tri(vertex(i, j), vertex(i, j + 1), vertex(i + 1, j));
      if (i + 1 < stacks) tri(vertex(i, j + 1), vertex(i + 1, j + 1), vertex(i + 1, j));
    }
}

// The triangles' unit normals.
std::vector<V3f> normals(const std::vector<float>& pos, const std::vector<uint32_t>& idx) {
  std::vector<V3f> out;
  auto at = [&](uint32_t k) { return V3f(pos[3 * k], pos[3 * k + 1], pos[3 * k + 2]); };
  for (size_t t = 0; t < idx.size() / 3; ++t) {
    V3f a = at(idx[3 * t]);
    out.push_back((at(idx[3 * t + 1]) - a).cross(at(idx[3 * t + 2]) - a).normalized());
  }
  return out;
}

TEST(FacingPartners, PairOppositeNormalsWithinAMeshOnly) {
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  ball(1.f, V3f(0), 12, 24, pos, idx);
  std::vector<V3f> n = normals(pos, idx);
  std::vector<PairCandidate> c;
  for (int group = 0; group < 2; ++group)
    for (size_t t = 0; t < n.size(); ++t)
      c.push_back({n[t], group, !(group == 1 && t % 7 == 0)});  // some two-sided or dark
  // A flat lamp of four coplanar triangles in a third mesh: nothing to pair.
  for (int k = 0; k < 4; ++k) c.push_back({V3f(0, -1, 0), 2, true});
  std::vector<int> p = facing_partners(c);
  ASSERT_EQ(p.size(), c.size());
  const size_t per = idx.size() / 3;
  int paired = 0;
  for (size_t i = 0; i < c.size(); ++i) {
    if (!c[i].pairable || c[i].group == 2) {
      EXPECT_EQ(p[i], -1) << i;
      continue;
    }
    if (p[i] < 0) continue;
    ++paired;
    ASSERT_EQ(p[size_t(p[i])], int(i)) << "an involution";
    EXPECT_EQ(c[size_t(p[i])].group, c[i].group);
    EXPECT_TRUE(c[size_t(p[i])].pairable);
    EXPECT_LT(c[i].n.dot(c[size_t(p[i])].n), -0.9f) << "near antipodes on a ball";
  }
  // Ball 0: every triangle has an antipode (the ball's count is even); ball 1
  // loses the ones left out and some of their antipodes.
  int in_first = 0;
  for (size_t i = 0; i < per; ++i) in_first += p[i] >= 0;
  EXPECT_EQ(in_first, int(per));
  EXPECT_GT(paired, int(per + per / 2));
}

TEST(FacingPartners, ADenseBallAndFullBucketsStillPair) {
  // About 40,000 small triangles (the cube map grows with the count), a NaN
  // normal that is left alone, and in a second mesh two sheets of 600
  // triangles facing up and down: full buckets, so the bounded look and the
  // skipped prefix of paired entries are used.
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  ball(1.f, V3f(0), 100, 200, pos, idx);
  std::vector<PairCandidate> c;
  for (const V3f& n : normals(pos, idx)) c.push_back({n, 0, true});
  c[123].n = V3f(NAN, 0, 1);
  const size_t on_ball = c.size();
  for (int k = 0; k < 1200; ++k) c.push_back({V3f(0, k % 2 ? 1.f : -1.f, 0), 1, true});
  std::vector<int> p = facing_partners(c);
  EXPECT_EQ(p[123], -1);
  for (size_t i = on_ball; i < c.size(); ++i) {
    ASSERT_GE(p[i], int(on_ball)) << "every sheet triangle pairs, in its own mesh";
    ASSERT_EQ(p[size_t(p[i])], int(i));
    ASSERT_EQ(c[size_t(p[i])].n.dot(c[i].n), -1.f);
  }
  size_t paired = 0, near_antipodes = 0;
  for (size_t i = 0; i < on_ball; ++i) {
    if (p[i] < 0) continue;
    ++paired;
    ASSERT_EQ(p[size_t(p[i])], int(i)) << "an involution";
    float d = c[i].n.dot(c[size_t(p[i])].n);
    ASSERT_LT(d, -0.5f) << i;
    near_antipodes += d < -0.99f;
  }
  // Measured: 99.6 % paired, all of them within 8 degrees of opposite.
  EXPECT_GT(double(paired), 0.99 * double(on_ball));
  EXPECT_GT(double(near_antipodes), 0.99 * double(paired));
}

TEST(FacingPartners, ACacheReusesPairsUntilTheCandidatesChange) {
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  ball(1.f, V3f(0), 8, 16, pos, idx);
  std::vector<PairCandidate> c;
  for (const V3f& n : normals(pos, idx)) c.push_back({n, 0, true});
  PairCache cache;
  std::vector<int> first = cache.partners(c);
  EXPECT_EQ(first, facing_partners(c));
  EXPECT_EQ(cache.partners(c), first);
  EXPECT_EQ(cache.builds(), 1);
  c[5].pairable = false;  // a triangle's power went to zero
  std::vector<int> second = cache.partners(c);
  EXPECT_EQ(cache.builds(), 2);
  EXPECT_EQ(second[5], -1);
  EXPECT_EQ(second, facing_partners(c));
}

// A floor beside an emissive ball (one-sided, facing out) and a dim one-sided
// quad lamp high above; the camera looks down at the floor, and sees neither
// lamp's front (their edges' pixel noise would hide the light's).
const V3f kBall(3.5f, 0.8f, 0.f);
std::string ball_scene(const std::string& dir) {
  GltfBuilder b;
  int floor = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(6, 0, floor)}});
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  ball(0.3f, kBall, 10, 20, pos, idx);
  b.node({{"mesh", b.mesh(pos, idx, b.lambert(0.f, 20.f))}});
  b.node(
      {{"mesh", b.quad_y(0.2f, 3.f, b.lambert(0.f, 2.f), true)}, {"translation", {-1.5f, 0, 0}}});
  b.camera({0, 5, 0}, 1.0f, {-0.7071068f, 0, 0, 0.7071068f});  // straight down
  b.write(dir, "ball");
  return write_settings(dir,
                        {{"scene", "ball.gltf"},
                         {"resolution", {24, 24}},
                         {"spp", 8},
                         {"path", {{"max_bounces", 0}}}},
                        "ball.json");
}

TEST(FacingPick, PmfSumsToOneAndPicksFollowIt) {
  std::string file = ball_scene(temp_dir("facing_pick"));
  TestJob job(file, {{"/lights/pick", "facing"}});
  Session session(job.scene, job.job, job.settings);
  FrameContext ctx = session.frame(0);
  const FrameLights& L = ctx.lights;
  const std::vector<Emitter>& em = L.emitters();
  ASSERT_GT(em.size(), 300u);
  Sampler s(5);
  for (int k = 0; k < 300; ++k) {
    // Points all around the ball, near and far, and on the floor.
    V3f p = k % 3 == 0 ? V3f(6.f * s.next() - 3.f, 0.f, 6.f * s.next() - 3.f)
                       : kBall + (0.32f + 3.f * s.next()) * random_unit(s);
    V3f n = random_unit(s);
    double total = 0;
    for (size_t e = 0; e < em.size(); ++e) {
      float pmf = L.pmf(int(e), p, n);
      total += pmf;
      bool front = (p - em[e].p0).dot(em[e].n) > 0.f;
      if (front) {
        EXPECT_GT(pmf, 0.f) << "an emitter the point sees the front of";
      }
    }
    EXPECT_NEAR(total, 1.0, 1e-5) << k;
  }
  // The power pick's share of draws that land on an emitter the point sees the back of.
  TestJob pj(file, {{"/lights/pick", "power"}});
  Session ps(pj.scene, pj.job, pj.settings);
  FrameContext pctx = ps.frame(0);
  auto power_waste = [&](const V3f& p) {
    double w = 0;
    for (size_t e = 0; e < em.size(); ++e)
      if (!((p - em[e].p0).dot(em[e].n) > 0.f)) w += pctx.lights.pmf(int(e), p, V3f(0, 1, 0));
    return w;
  };
  // Chi-square of picks against the reported pmf at a near and a far point.
  for (V3f p : {kBall - V3f(0, 0.5f, 0), V3f(-1.f, 0.f, 2.f)}) {
    const int draws = 400000;
    std::vector<double> count(em.size(), 0);
    double wasted = 0;
    Sampler u(9);
    for (int i = 0; i < draws; ++i) {
      float pmf, r;
      int e = L.pick(u.next(), p, V3f(0, 1, 0), pmf, &r);
      ASSERT_GE(e, 0);
      ASSERT_EQ(pmf, L.pmf(e, p, V3f(0, 1, 0))) << "pick() and pmf() must give the same float";
      ASSERT_TRUE(r >= 0.f && r < 1.f);
      count[size_t(e)] += 1;
      if (!((p - em[size_t(e)].p0).dot(em[size_t(e)].n) > 0.f)) wasted += 1;
    }
    double chi2 = 0;
    int dof = -1;
    for (size_t e = 0; e < em.size(); ++e) {
      double expected = draws * double(L.pmf(int(e), p, V3f(0, 1, 0)));
      if (expected == 0) {
        EXPECT_EQ(count[e], 0);
        continue;
      }
      chi2 += (count[e] - expected) * (count[e] - expected) / expected;
      ++dof;
    }
    ASSERT_GE(dof, 100);
    EXPECT_LT(chi2, dof + 5 * std::sqrt(2.0 * dof));
    // Where the point sees little more than a hemisphere of the ball, the
    // pairs give the far side's draws to the near side. Close to the ball a
    // band around its rim faces away from the point on both sides of a pair.
    double pw = power_waste(p), fw = wasted / draws;
    // Measured: 0.783 to 0.591 near the ball, 0.520 to 0.086 far from it.
    if (p.y > 0.f)
      EXPECT_LT(fw, pw - 0.1) << "power " << pw << ", facing " << fw;
    else
      EXPECT_LT(fw, 0.3 * pw) << "power " << pw << ", facing " << fw;
  }
}

// A floor near a big emissive ball that stands behind the camera: the floor
// points see it over a large solid angle, so BSDF samples that hit it carry
// a large share of the MIS weight, and a wrong pmf on either side would move
// the mean (with the BSDF side's pmf replaced by the power slot, this test
// fails and the far-floor one below does not: tried).
std::string near_ball_scene(const std::string& dir) {
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(6, 0, b.lambert(0.5f))}});
  std::vector<float> pos;
  std::vector<uint32_t> idx;
  ball(0.5f, V3f(0, 0.6f, 2.1f), 10, 20, pos, idx);
  b.node({{"mesh", b.mesh(pos, idx, b.lambert(0.f, 5.f))}});
  b.camera({0, 1.2f, 1.2f}, 0.9f, {-0.3826834f, 0, 0, 0.9238795f});  // 45 degrees down, toward -z
  b.write(dir, "near_ball");
  return write_settings(dir,
                        {{"scene", "near_ball.gltf"},
                         {"resolution", {24, 24}},
                         {"spp", 8},
                         {"path", {{"max_bounces", 0}}}},
                        "near_ball.json");
}

TEST(FacingPick, SameMeanWithMisNearABigLamp) {
  std::string file = near_ball_scene(temp_dir("facing_pick_near"));
  Film ref = TestJob(file, {{"/lights/pick", "power"}, {"/spp", 2048}}).render();
  for (const char* integ : {"path", "ic"}) {
    Film facing = TestJob(file, {{"/integrator", integ}, {"/spp", 512}}).render();
    EXPECT_NEAR(mean_luminance(facing) / mean_luminance(ref), 1.0, 0.005) << integ;
  }
}

TEST(FacingPick, SameMeanLessNoiseThanThePowerPick) {
  std::string file = ball_scene(temp_dir("facing_pick_render"));
  Film ref = TestJob(file, {{"/lights/pick", "power"}, {"/spp", 2048}}).render();
  for (const char* integ : {"path", "ic"}) {
    Film facing = TestJob(file, {{"/lights/pick", "facing"}, {"/integrator", integ}}).render();
    Film power = TestJob(file, {{"/lights/pick", "power"}, {"/integrator", integ}}).render();
    Film facing_long =
        TestJob(file, {{"/lights/pick", "facing"}, {"/integrator", integ}, {"/spp", 256}}).render();
    // The same light (far from the ball the BSDF side's MIS weight is small:
    // SameMeanWithMisNearABigLamp tests that side).
    EXPECT_NEAR(mean_luminance(facing_long) / mean_luminance(ref), 1.0, 0.01) << integ;
    double rf = rmse_luminance(facing, ref), rp = rmse_luminance(power, ref);
    // Measured: 0.0233 against 0.0336 (path), 0.0044 against 0.0105 (ic).
    EXPECT_LT(rf, 0.8 * rp) << integ << ": facing " << rf << ", power " << rp;
    Film one =
        TestJob(file, {{"/lights/pick", "facing"}, {"/integrator", integ}}).render(nullptr, 1);
    for (size_t i = 0; i < one.pixel_count(); ++i) ASSERT_EQ(one.beauty[i], facing.beauty[i]);
  }
}

TEST(FacingPick, WithoutPairsTheSamePixelsAsThePowerPick) {
  // Quad lamps: their two triangles face the same way, so none is paired.
  std::string dir = temp_dir("facing_pick_quads");
  GltfBuilder b;
  b.node({{"mesh", b.quad_y(3, 0, b.lambert(0.5f))}});
  b.node({{"mesh", b.quad_y(0.5f, 2.f, b.lambert(0.f, 10.f), true)}});
  b.node(
      {{"mesh", b.quad_y(0.3f, 1.f, b.lambert(0.f, 5.f))}});  // faces up: the floor sees its back
  b.camera({0, 5, 0}, 1.0f, {-0.7071068f, 0, 0, 0.7071068f});
  b.write(dir, "quads");
  std::string file = write_settings(
      dir, {{"scene", "quads.gltf"}, {"resolution", {16, 16}}, {"spp", 8}}, "quads.json");
  TestJob defaults(file, {});
  EXPECT_EQ(defaults.job.light_pick, "facing");
  Film f = defaults.render();
  Film p = TestJob(file, {{"/lights/pick", "power"}}).render();
  for (size_t i = 0; i < f.pixel_count(); ++i) ASSERT_EQ(f.beauty[i], p.beauty[i]);
}

}  // namespace
}  // namespace trc
