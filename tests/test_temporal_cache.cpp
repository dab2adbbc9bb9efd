// The temporal cache: delta_max = 1 is ic exactly; a static scene reuses every
// record for delta_max frames; reprojection estimates E(t+1) of a moving
// object better than assuming constant light; records whose surface moved
// away are deleted; hit buffers are freed; long runs do not grow. (Records
// that ride with their objects: test_riding_records.cpp.)
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "cache/hemisphere.h"
#include "gltf_builder.h"
#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "integrators/reprojected_hits.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";

std::vector<std::pair<std::string, Json>> small(const std::string& integrator) {
  return {{"/integrator", integrator},
          {"/resolution", Json::array({48, 36})},
          {"/spp", 1},
          {"/ic/hemisphere_m", 16},
          {"/ic/hemisphere_n", 16}};
}

// A glossy floor (Phong 40) under a large emitter, which it mirrors toward a
// record at (0, 0.5, 0) facing down: light sampling alone is very noisy there.
std::string mirror_scene(const std::string& name) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int glossy = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.05, 0.05, 0.05}}, {"ks", {0.8, 0.8, 0.8}}, {"exponent", 40}}}}}});
  b.node({{"mesh", b.quad_y(2.f, 0.f, glossy)}});
  b.node({{"mesh", b.quad_y(2.f, 1.f, b.lambert(0.f, 5.f), true)}});
  b.camera({0, 0.5f, 3});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}, {"resolution", {8, 6}}});
}

// A scene at 2 fps (8x6 pixels) and a trc integrator with 64 x 64 gathers:
// E(t+1) estimates of a record set by hand, against fresh gathers.
struct EstimateRig {
  Seq seq;
  TemporalCacheIntegrator tc;
  static std::vector<std::pair<std::string, Json>> fine() {
    auto t = small("trc");
    t.push_back({"/ic/hemisphere_m", 64});
    t.push_back({"/ic/hemisphere_n", 64});
    return t;
  }
  EstimateRig(GltfBuilder& b, const std::string& dir)
      : seq((b.write(dir),
             write_settings(dir, {{"scene", "scene.gltf"}, {"fps", 2}, {"resolution", {8, 6}}})),
            fine()),
        tc(ic_params(seq.settings), trc_params(seq.settings, seq.job)) {}
};

}  // namespace

TEST(TemporalCache, DeltaMaxOneIsPerFrameCaching) {
  auto t = small("trc");
  t.push_back({"/trc/delta_max", 1});
  Seq trc(kCube, t), ic(kCube, small("ic"));
  for (int f = 10; f < 13; ++f) {
    FrameStats st, si;
    Film a = trc.frame(f, &st), b = ic.frame(f, &si);
    EXPECT_EQ(stat(st, "records_created"), stat(si, "records_created")) << f;
    EXPECT_EQ(stat(st, "records_reused"), 0) << f;
    for (size_t i = 0; i < a.pixel_count(); ++i) {
      ASSERT_EQ(a.direct[i], b.direct[i]) << "frame " << f << " pixel " << i;
      ASSERT_EQ(a.indirect[i], b.indirect[i]) << "frame " << f << " pixel " << i;
    }
  }
}

TEST(TemporalCache, StaticSceneReusesEveryRecordForDeltaMaxFrames) {
  // A scene where nothing moves: every record lives delta_max frames.
  std::string dir = temp_dir("trc_static");
  GltfBuilder b;
  int m = b.lambert(0.6f);
  std::string s = still_room(b, dir, m, m);
  auto sets = small("trc");
  sets.push_back({"/trc/delta_max", 4});
  Seq seq(s, sets);
  FrameStats st;
  seq.frame(0, &st);
  double created = stat(st, "records_created");
  EXPECT_GT(created, 5);
  for (int f = 1; f < 4; ++f) {
    seq.frame(f, &st);
    EXPECT_EQ(stat(st, "records_created"), 0) << f;
    EXPECT_EQ(stat(st, "records_replaced"), 0) << f;
    EXPECT_EQ(stat(st, "records_reused"), created) << f;
  }
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  for (const auto& l : tc.lives()) {
    EXPECT_EQ(l.lifespan, 4);
    EXPECT_FLOAT_EQ(l.tau, 1.f);
  }
  seq.frame(4, &st);  // every life ended: all seen, so all replaced in place
  EXPECT_EQ(stat(st, "records_replaced"), created);
  EXPECT_EQ(stat(st, "records_deleted"), 0);
}

TEST(TemporalCache, PerFrameCachingWithTheSameSamplesRepeatsAStillFrame) {
  // Nothing moves: with the same samples every frame, per-frame ic draws each
  // pixel's record with the same stream in every frame, so frame 2 is frame 0
  // bit for bit; with new samples every frame its records (and pixels) differ.
  // rc too: its glossy back wall's radiance records likewise.
  std::string dir = temp_dir("ic_still");
  GltfBuilder b;
  int m = b.lambert(0.6f);
  int glossy = b.material(
      {{"extras",
        {{"trc", {{"kd", {0.3, 0.3, 0.3}}, {"ks", {0.4, 0.4, 0.4}}, {"exponent", 20}}}}}});
  std::string s = still_room(b, dir, m, glossy);
  for (const char* integrator : {"ic", "rc"})
    for (bool same : {true, false}) {
      auto sets = small(integrator);
      sets.push_back({"/sampler/same_every_frame", same});
      Seq seq(s, sets);
      FrameStats st;
      Film a = seq.frame(0, &st), c = seq.frame(2);
      if (std::string(integrator) == "rc") {
        EXPECT_GT(stat(st, "radiance_records_created"), 5);
      }
      size_t equal = 0, lit = 0;
      for (size_t i = 0; i < a.pixel_count(); ++i) {
        if (is_black(a.indirect[i])) continue;
        ++lit;
        equal += a.indirect[i] == c.indirect[i];
      }
      ASSERT_GT(lit, a.pixel_count() / 2);
      if (same)
        EXPECT_EQ(equal, lit) << integrator;
      else
        EXPECT_LT(equal, lit / 20) << integrator;
    }
}

TEST(TemporalCache, ReprojectionBeatsConstantLighting) {
  // Records near the moving cube of cube_in_a_box (at 2.5 fps: ten times the
  // motion per frame): E(t+1) by reprojection against the true E(t+1), a fresh
  // gather at t+1 on the same samples and estimator, and against E(t) (the
  // lighting assumed constant). The paper's Table 1 direction.
  auto sets = small("trc");
  sets.push_back({"/ic/hemisphere_m", 32});
  sets.push_back({"/ic/hemisphere_n", 32});
  sets.push_back({"/fps", 2.5});
  Seq seq(kCube, sets);
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  double err_rep = 0, err_const = 0;
  int n = 0;
  for (int f : {10, 17, 23}) {
    FrameContext ctx0 = seq.session->frame(f);
    seq.integrator->prepare_frame(ctx0);
    // What the records knew at t: their lives hold their hits until the next frame.
    std::vector<TemporalCacheIntegrator::Life> lives = tc.lives();
    FrameContext ctx1 = seq.session->frame(f + 1);
    V3f cube = ctx1.state.world[size_t(seq.scene.instances.back().node)].translation();
    for (const auto& l : lives) {
      if (l.born != f || (l.base.p - cube).length() > 0.7f || l.hits.hit_instance.empty()) continue;
      HemisphereIntegral est = tc.estimate_next(ctx1, l.base, l.ng, l.hits, l.key);
      HemisphereIntegral truth =
          integrate_hemisphere(tc.gather_kept(ctx1, l.base.p, l.base.n, l.ng, l.key));
      HemisphereIntegral before = integrate_hemisphere(l.hits);
      float t = luminance(truth.E);
      if (t <= 0) continue;
      err_rep += std::abs(luminance(est.E) - t) / t;
      err_const += std::abs(luminance(before.E) - t) / t;
      ++n;
    }
    seq.session->frame(f);  // back, so the next prepare_frame is not sequential
  }
  ASSERT_GT(n, 10);
  std::printf(
      "E(t+1), %d records near the cube: mean relative error %.2f %% (reprojection) vs %.2f %% "
      "(constant)\n",
      n, 100 * err_rep / n, 100 * err_const / n);
  EXPECT_LT(err_rep, err_const);
}

TEST(TemporalCache, ReprojectionShortcutGivesTheSameEstimates) {
  // Hits whose direct light cannot have changed keep it instead of tracing
  // shadow rays again; the estimates must be the very same numbers, and the
  // shortcut must skip most hits (the cube is small) but not those near it.
  Seq seq(kCube, small("trc"));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  size_t kept = 0, hits = 0;
  int records = 0, riding = 0;
  for (int f = 0; f < 6; ++f) {
    FrameContext ctx0 = seq.session->frame(f);
    seq.integrator->prepare_frame(ctx0);
    std::vector<TemporalCacheIntegrator::Life> lives = tc.lives();
    FrameContext ctx1 = seq.session->frame(f + 1);
    FrameChange change = tc.change_to(ctx1);
    ASSERT_TRUE(change.usable);
    ASSERT_EQ(std::count(change.moved.begin(), change.moved.end(), 1), 1);  // the cube
    for (const auto& l : lives) {
      if (l.born != f || l.hits.hit_instance.empty()) continue;
      // A record on the cube rides with it: where it is at t + 1.
      bool moved = l.instance >= 0;
      IrradianceRecord r = tc.world_record(ctx1, l);
      riding += moved;
      HemisphereIntegral slow = tc.estimate_next(ctx1, r, l.ng, l.hits, l.key, nullptr, moved);
      HemisphereIntegral fast = tc.estimate_next(ctx1, r, l.ng, l.hits, l.key, &change, moved);
      ASSERT_EQ(slow.E, fast.E);
      for (int c = 0; c < 3; ++c) ASSERT_EQ(slow.grad_p[c], fast.grad_p[c]);
      // E alone, as the record keeping takes it: the same up to rounding.
      Color e = tc.next_irradiance(ctx1, r, l.hits, l.key, change, moved);
      for (int c = 0; c < 3; ++c) ASSERT_NEAR(e[c], slow.E[c], 1e-5f * (1.f + slow.E[c]));
      for (size_t c = 0; c < l.hits.hit_instance.size(); ++c) {
        if (l.hits.hit_instance[c] < 0) continue;
        ++hits;
        ASSERT_EQ(l.hits.shadow_end.size(), l.hits.hit_instance.size());
        kept += change.direct_unchanged(l.hits.hit_instance[c], l.hits.hit_point[c],
                                        l.hits.shadow_end[c]);
      }
      ++records;
    }
    seq.session->frame(f);
  }
  ASSERT_GT(records, 20);
  EXPECT_GT(riding, 0);
  double share = double(kept) / double(hits);
  std::printf("reprojection shortcut: %.1f %% of %zu hits keep their direct light\n", 100 * share,
              hits);
  EXPECT_GT(share, 0.5);
  EXPECT_LT(share, 0.99);
}

TEST(TemporalCache, KeptGatherTakesDirectLightAsItsReestimate) {
  // A gather that keeps its hits takes each hit's direct light with the
  // estimator and stream that re-estimate it next frame (no separate pass
  // restating it): in the same frame the re-estimate is the very same numbers,
  // at the very same point, with the same emitter sample.
  Seq seq(kCube, small("trc"));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  FrameContext ctx = seq.session->frame(3);
  V3f p(0.3f, 0.001f, 0.2f), n(0, 1, 0);  // on the floor beside the cube
  HemisphereSamples hits = tc.gather_kept(ctx, p, n, n, 7);
  int lit = 0;
  for (size_t c = 0; c < hits.hit_instance.size(); ++c) {
    if (hits.hit_instance[c] < 0) continue;
    MovedHit m = direct_at_hit(ctx, p, hits, c, 7);
    ASSERT_TRUE(m.valid);
    ASSERT_EQ(m.x, hits.hit_point[c]) << "cell " << c;
    ASSERT_EQ(m.direct, hits.direct[c]) << "cell " << c;
    ASSERT_EQ(std::isnan(m.emitter_point.x), std::isnan(hits.shadow_end[c].x));
    if (!std::isnan(m.emitter_point.x)) {
      ASSERT_EQ(m.emitter_point, hits.shadow_end[c]);
    }
    lit += luminance(hits.direct[c]) > 0;
  }
  EXPECT_GT(lit, 50);  // most of the room sees the lamp

  // Glossy hits take the MIS pair, whose BSDF ray may end anywhere: no
  // emitter point (FrameChange then tests the whole cone to the lights), and
  // the same value up to the view direction's rounding.
  Seq mirror(mirror_scene("trc_kept_mirror"), small("trc"));
  const auto& tm = dynamic_cast<const TemporalCacheIntegrator&>(*mirror.integrator);
  FrameContext cm = mirror.session->frame(0);
  V3f q(0, 0.5f, 0), down(0, -1, 0);
  HemisphereSamples mh = tm.gather_kept(cm, q, down, down, 7);
  int glossy_hits = 0;
  for (size_t c = 0; c < mh.hit_instance.size(); ++c) {
    if (mh.hit_instance[c] != 0) continue;  // the floor
    MovedHit m = direct_at_hit(cm, q, mh, c, 7);
    ASSERT_TRUE(m.valid);
    ASSERT_EQ(m.x, mh.hit_point[c]);
    ASSERT_EQ(mh.shadow_end[c].x, INFINITY);
    for (int k = 0; k < 3; ++k)
      ASSERT_NEAR(m.direct[k], mh.direct[c][k], 1e-4f * (1.f + mh.direct[c][k]));
    ++glossy_hits;
  }
  EXPECT_GT(glossy_hits, 100);
}

TEST(TemporalCache, ACoarseGridReEstimatesEachHitWithItsOwnSamples) {
  // A re-check reprojects the coarse grid (every other row and column), whose
  // cells are renumbered: a hit's direct light must be drawn again from the
  // stream of the cell it was gathered in. In the same frame the re-estimate
  // is then the same numbers and the reprojected E the kept one (tau = 1);
  // drawn from the coarse cell's number instead, cube_in_a_box's area lamp
  // gave another noisy value per hit, and japanese_interior's records ended
  // at their first re-check (83 % of them at age 2; docs/benchmarks.md).
  Seq seq(kCube, small("trc"));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  FrameContext ctx = seq.session->frame(3);
  V3f p(0.3f, 0.001f, 0.2f), n(0, 1, 0);
  HemisphereSamples coarse = coarse_grid(tc.gather_kept(ctx, p, n, n, 7));
  int lit = 0;
  for (size_t c = 0; c < coarse.hit_instance.size(); ++c) {
    if (coarse.hit_instance[c] < 0) continue;
    MovedHit m = direct_at_hit(ctx, p, coarse, c, 7);
    ASSERT_TRUE(m.valid);
    ASSERT_EQ(m.direct, coarse.direct[c]) << "coarse cell " << c;
    lit += luminance(coarse.direct[c]) > 0;
  }
  EXPECT_GT(lit, 12);
  // Every hit re-estimated (no FrameChange to keep any): the same E.
  Color kept = hemisphere_irradiance(coarse);
  Color again = hemisphere_irradiance(reproject_hits(ctx, p, n, coarse, 7, nullptr));
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(again[k], kept[k], 1e-6f * kept[k]) << k;
  // A coarse grid of a coarse grid still points at the gather's cells.
  HemisphereSamples coarser = coarse_grid(coarse);
  ASSERT_EQ(coarser.stream.size(), coarser.dir.size());
  EXPECT_EQ(coarser.stream[coarser.cell(1, 1)], uint32_t(4 * (2 * coarse.N) + 4));  // (4, 4)
}

TEST(TemporalCache, KeptGatherIsUnbiasedAgainstIcGather) {
  // The kept gather's first-hit direct light is kept_hit_direct (light
  // sampling alone on diffuse hits, the MIS pair on glossy ones) where ic's is
  // MIS with the path's BSDF sample; both estimate the same E. Mean over 400
  // keys, against each other, within 4 standard errors, and a standard error
  // within a third of ic's: on cube_in_a_box's floor, and under a glossy
  // floor (Phong 40) that mirrors a large emitter toward the record, where
  // light sampling alone is many times noisier (the japanese_interior case).
  std::string mirror = mirror_scene("trc_kept_glossy");
  struct Case {
    std::string file;
    V3f p, n;
  };
  for (const Case& c : {Case{kCube, V3f(0.3f, 0.001f, 0.2f), V3f(0, 1, 0)},
                        Case{mirror, V3f(0, 0.5f, 0), V3f(0, -1, 0)}}) {
    Seq seq(c.file, small("trc"));
    const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
    FrameContext ctx = seq.session->frame(0);
    double s[2] = {0, 0}, s2[2] = {0, 0};
    const int keys = 400;
    for (int k = 0; k < keys; ++k) {
      HemisphereSamples kept = tc.gather_kept(ctx, c.p, c.n, c.n, uint64_t(1000 + k)), plain;
      uint64_t rays = 0;
      tc.gather(ctx, c.p, c.n, c.n, uint64_t(1000 + k), plain, rays, false);
      double e[2] = {luminance(hemisphere_irradiance(kept)),
                     luminance(hemisphere_irradiance(plain))};
      for (int i = 0; i < 2; ++i) s[i] += e[i], s2[i] += e[i] * e[i];
    }
    double m[2], var[2];
    for (int i = 0; i < 2; ++i) m[i] = s[i] / keys, var[i] = (s2[i] / keys - m[i] * m[i]) / keys;
    std::printf("%s: E kept gather %.5f, ic gather %.5f (standard errors %.5f, %.5f)\n",
                c.file.c_str(), m[0], m[1], std::sqrt(var[0]), std::sqrt(var[1]));
    EXPECT_GT(m[0], 0.0);
    EXPECT_LT(std::abs(m[0] - m[1]), 4 * std::sqrt(var[0] + var[1])) << c.file;
    EXPECT_LT(var[0], 1.8 * var[1]) << c.file;
  }
}

TEST(FrameChange, MoversNearAShadowRayOrChangedLightsDisableTheShortcut) {
  FrameChange c;
  c.usable = true;
  c.moved = {0, 1};
  c.lights = {V3f(0, 2, 0), 0.25f};
  c.set_movers({{V3f(1, 0.2f, 0), 0.3f}});
  EXPECT_TRUE(c.direct_unchanged(0, V3f(-1, 0, 0)));      // far from the mover
  EXPECT_FALSE(c.direct_unchanged(0, V3f(1, 0, 0)));      // under it
  EXPECT_FALSE(c.direct_unchanged(0, V3f(1.5f, -1, 0)));  // its shadow ray passes within 0.25 + 0.3
  EXPECT_TRUE(c.direct_unchanged(0, V3f(3.5f, -1, 0)));   // passes 0.72 away
  EXPECT_FALSE(c.direct_unchanged(1, V3f(-1, 0, 0)));     // on the mover itself
  c.usable = false;
  EXPECT_FALSE(c.direct_unchanged(0, V3f(-1, 0, 0)));
  // Conservative: whenever it says unchanged, no segment from x to any point
  // of the lights' ball comes within the mover's radius (random trials).
  Sampler rng(7);
  auto in_ball = [&](const V3f& c, float r) {
    for (;;) {
      V3f d(2 * rng.next() - 1, 2 * rng.next() - 1, 2 * rng.next() - 1);
      if (d.length2() <= 1) return c + d * r;
    }
  };
  c.usable = true;
  int said_unchanged = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    c.lights = {in_ball(V3f(0), 2), 0.05f + rng.next()};
    c.set_movers({{in_ball(V3f(0), 2), 0.05f + rng.next()}});
    V3f x = in_ball(V3f(0), 3);
    if (!c.direct_unchanged(0, x)) continue;
    ++said_unchanged;
    for (int k = 0; k < 200; ++k) {
      V3f y = in_ball(c.lights.c, c.lights.r), d = y - x;
      float s = std::clamp((c.movers[0].c - x).dot(d) / d.length2(), 0.f, 1.f);
      ASSERT_GT((c.movers[0].c - (x + d * s)).length(), c.movers[0].r) << "trial " << trial;
    }
  }
  EXPECT_GT(said_unchanged, 200);
  // With the one estimate's shadow ray known: tested against that segment only.
  c.lights = {V3f(0, 2, 0), 0.25f};
  c.set_movers({{V3f(1, 0.2f, 0), 0.3f}});
  c.punctual = {};
  EXPECT_TRUE(
      c.direct_unchanged(0, V3f(1.5f, -1, 0), V3f(2.5f, 2, 0)));  // its ray passes the mover's side
  EXPECT_FALSE(c.direct_unchanged(0, V3f(1.5f, -1, 0), V3f(0, 2, 0)));  // through it
  EXPECT_TRUE(c.direct_unchanged(0, V3f(1.5f, -1, 0), V3f(NAN)));       // no shadow ray at all
  c.punctual = {V3f(0.5f, 3, 0)};
  EXPECT_FALSE(
      c.direct_unchanged(0, V3f(1.5f, -1, 0), V3f(NAN)));  // a point light's ray through it
  // Between real frames: consecutive frames of a still light are comparable;
  // a light that moved, frames that are not consecutive, or no frame, are not.
  Seq cube(kCube, small("trc"));
  Seq lamp(std::string(TRC_SOURCE_DIR) + "/scenes/moving_light/moving_light.trc.json",
           small("trc"));
  FrameSnapshot c3 = snapshot(cube.session->frame(3)), c4 = snapshot(cube.session->frame(4));
  EXPECT_TRUE(same_lights(c3.lights, c4.lights));
  EXPECT_TRUE(frame_change(c3, c4, cube.scene).usable);
  EXPECT_FALSE(frame_change(c4, c3, cube.scene).usable);
  EXPECT_FALSE(frame_change(FrameSnapshot(), snapshot(cube.session->frame(0)), cube.scene).usable);
  FrameSnapshot l3 = snapshot(lamp.session->frame(3)), l4 = snapshot(lamp.session->frame(4));
  EXPECT_FALSE(same_lights(l3.lights, l4.lights));
  EXPECT_FALSE(frame_change(l3, l4, lamp.scene).usable);
}

TEST(TemporalCache, RecordsWhoseSurfaceMovedAwayAreDeletedNotReplaced) {
  // cube_in_a_box at 2.5 fps: the cube leaves the places of its records each
  // frame. A record ending there is deleted (its point is empty space now);
  // every record born in a frame, new or a replacement, sits on a surface
  // the camera sees in that frame.
  auto sets = small("trc");
  sets.push_back({"/fps", 2.5});
  sets.push_back({"/trc/gradients", "extrapolated"});
  Seq seq(kCube, sets);
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  int born = 0, deleted = 0, replaced = 0;
  for (int f = 0; f < 12; ++f) {
    FrameStats st;
    seq.frame(f, &st);
    FrameContext ctx = seq.session->frame(f);
    deleted += int(stat(st, "records_deleted"));
    replaced += int(stat(st, "records_replaced"));
    for (uint32_t id = 0; id < tc.store().id_bound(); ++id) {
      if (!tc.store().alive(id) || tc.lives()[id].born != f) continue;
      ++born;
      const IrradianceRecord& r = tc.store()[id];
      EXPECT_TRUE(tc.location_visible(ctx, r.p, r.n)) << "record " << id << " frame " << f;
      // On the surface itself, not beside it: the camera's ray toward the
      // point meets a surface within a tenth of a footprint of it, along its
      // normal (a replacement off the moved cube's face gathered from inside it).
      V3f eye = ctx.camera.position();
      Ray ray;
      ray.o = eye;
      ray.d = (r.p - eye).normalized();
      Hit h = ctx.accel->intersect(ray);
      ASSERT_TRUE(h.valid());
      V3f x = ray.o + ray.d * h.t;
      EXPECT_LE(std::abs(r.n.dot(x - r.p)), 0.1f * tc.lives()[id].footprint + 1e-4f)
          << "record " << id << " frame " << f;
    }
  }
  std::printf("%d records born, %d replaced, %d deleted\n", born, replaced, deleted);
  EXPECT_GT(replaced, 20);
  EXPECT_GT(deleted, 5);
}

TEST(TemporalCache, HitBuffersAreFreedAndLongRunsDoNotGrow) {
  Seq seq(kCube, small("trc"));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  size_t alive_max = 0, alive_min = SIZE_MAX;
  for (int f = 0; f < 60; ++f) {
    FrameStats st;
    seq.frame(f, &st);
    size_t alive = size_t(stat(st, "records_alive"));
    if (f >= 20) alive_max = std::max(alive_max, alive), alive_min = std::min(alive_min, alive);
    for (const auto& l : tc.lives()) {
      if (l.born < f) {
        // Kept after the first estimate only for a re-check to come, on the coarse grid.
        EXPECT_EQ(l.hits.hit_instance.empty(), l.next_check == 0)
            << "hits of a record born at " << l.born << " kept at " << f;
        if (l.next_check > 0) {
          EXPECT_EQ(l.hits.M, 8);  // 16 x 16 halved
        }
        EXPECT_TRUE(l.next_check == 0 || l.next_check > f - l.born);
      }
    }
  }
  // Records alive stay within a band (deletion keeps trails behind the cube from piling up).
  EXPECT_LT(double(alive_max), 1.5 * double(alive_min));
  EXPECT_LE(tc.lives().size(), alive_max * 2);
}

// The kept gather hits are held to what /limits/memory_gb leaves: each
// record reserves its grid (16 x 16 cells here) before it is gathered, and a
// frame that would pass the budget stops with an error naming the setting.
TEST(TemporalCache, KeptHitsStayWithinTheMemoryBudgetOrTheJobStops) {
  const uint64_t per_record = 16 * 16 * kKeptCellBytes;
  auto held = [](const TemporalCacheIntegrator& tc) {
    uint64_t b = 0;
    for (const auto& l : tc.lives()) b += l.hits.bytes() + l.paths.bytes();
    return b;
  };
  // Unlimited: the peak of what is held after a frame, over 6 frames (the
  // grids alone: without the paths that /trc/reuse_paths keeps).
  uint64_t peak = 0;
  int first_records = 0;
  {
    auto s = small("trc");
    s.push_back({"/trc/reuse_paths", false});
    Seq seq(kCube, s);
    const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
    for (int f = 0; f < 6; ++f) {
      seq.frame(f);
      uint64_t h = held(tc);
      if (f == 0) {
        for (const auto& l : tc.lives()) first_records += l.hits.M == 16;
        // Frame 0's grids are full: a record's reservation each, less the
        // coarse grids' stream map (4 bytes a cell) that a full grid lacks.
        EXPECT_LE(h, uint64_t(first_records) * per_record);
        EXPECT_GE(h, uint64_t(first_records) * (per_record - 16 * 16 * 4));
      }
      peak = std::max(peak, h);
    }
  }
  ASSERT_GT(first_records, 10);

  // A quarter above the peak (the records placement made and discarded
  // reserve too) runs all 6 frames: the reservations restart each frame from
  // what is held (6 frames' reservations added up would pass it).
  {
    Seq seq(kCube, small("trc"));
    seq.integrator->set_memory_budget(peak + peak / 4, "job.json");
    const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
    for (int f = 0; f < 6; ++f) {
      EXPECT_NO_THROW(seq.frame(f)) << "frame " << f;
      EXPECT_LE(held(tc), peak + peak / 4);
    }
  }
  // Half of frame 0's need: refused at frame 0, naming the setting.
  {
    Seq seq(kCube, small("trc"));
    seq.integrator->set_memory_budget(uint64_t(first_records) * per_record / 2, "job.json");
    try {
      seq.frame(0);
      ADD_FAILURE() << "frame 0 should need more than the budget";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where(), "/limits/memory_gb");
      EXPECT_EQ(e.file(), "job.json");
      EXPECT_NE(std::string(e.what()).find("frame 0"), std::string::npos) << e.what();
    }
  }
}

TEST(TemporalCache, ReprojectionSeesAnApproachingObjectGrow) {
  // A lit panel slides up to a record on the floor (its light rides with it,
  // so each of its points keeps its radiance): E(t+1) grows with the solid
  // angle the panel takes. Reprojected with one cell per old hit, the panel
  // kept its old solid angle and the estimate missed most of the change (the
  // cause of issue 16's bias where a cube stopped beside records and turned).
  std::string dir = temp_dir("trc_approach");
  GltfBuilder b;
  int m = b.lambert(0.8f);
  b.node({{"mesh", b.quad_y(0.1f, 0, m)}});  // the record's patch
  // A 0.4 x 0.4 panel in the plane x = 0 of its node, facing -x, from y = 0 up.
  int panel_mesh =
      b.mesh({0, 0, -0.2f, 0, 0.4f, -0.2f, 0, 0.4f, 0.2f, 0, 0, 0.2f}, {0, 1, 2, 0, 2, 3}, m);
  int light = int(b.doc["nodes"].size()) + 1;
  int panel = b.node({{"mesh", panel_mesh}, {"translation", {0.9, 0, 0}}, {"children", {light}}});
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"type", "point"}, {"intensity", 300.0}}});
  b.node(
      {{"translation", {-0.3, 0.2, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
      false);
  b.camera({0, 0.5f, 3});
  b.animate_translation(panel, {0, 10}, {0.9f, 0, 0, 0.2f, 0, 0});  // 7 cm a second
  EstimateRig rig(b, dir);
  Seq& seq = rig.seq;
  TemporalCacheIntegrator& tc = rig.tc;
  double missed_sum = 0, missed_abs = 0, least_change = 1;
  for (int f : {4, 10, 14, 18}) {  // 3.5 cm a frame; the panel 0.76 to 0.27 from the record
    FrameContext c0 = seq.session->frame(f);
    V3f p(0, 0, 0), n(0, 1, 0);
    HemisphereSamples hits = tc.gather_kept(c0, p, n, n, 7);
    IrradianceRecord r;
    r.p = p;
    r.n = n;
    FrameContext c1 = seq.session->frame(f + 1);
    Color est = tc.estimate_next(c1, r, n, hits, 7).E;
    Color truth = integrate_hemisphere(tc.gather_kept(c1, p, n, n, 7)).E;
    Color before = integrate_hemisphere(hits).E;
    double change = luminance(truth) - luminance(before);
    double missed = (luminance(truth) - luminance(est)) / change;
    std::printf("panel at frame %d: E %+.2f %% next frame, of which the estimate misses %.0f %%\n",
                f, 100 * change / luminance(before), 100 * missed);
    missed_sum += missed / 4;
    missed_abs += std::abs(missed) / 4;
    least_change = std::min(least_change, change / luminance(before));
  }
  // Measured: misses -31, -4, 29 and -25 % (one cell per old hit: 129, 50,
  // 45 and 34 %, always short, so that lives ran on).
  EXPECT_GT(least_change, 0.05);          // the approach matters every frame...
  EXPECT_LT(std::abs(missed_sum), 0.15);  // ...the estimate is not short of it on the whole...
  EXPECT_LT(missed_abs, 0.3);             // ...and follows most of it each frame
}

TEST(TemporalCache, ReprojectedMovingPlaneMatchesDirectComputation) {
  // A large plate translating above a record, lit by a light that rides with
  // it: every point of the plate keeps its radiance, so reprojection should
  // reproduce the next frame's E (up to the grid's binning), while assuming
  // constant light misses the bright spot's move across the hemisphere.
  std::string dir = temp_dir("trc_plane");
  GltfBuilder b;
  int m = b.lambert(0.8f);
  b.node({{"mesh", b.quad_y(0.1f, 0, m)}});  // the record's patch
  b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
  b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
      Json::array({{{"type", "point"}, {"intensity", 3000.0}}});
  int plate_mesh = b.quad_y(3.0f, 1.0f, m, true);
  int light = int(b.doc["nodes"].size()) + 1;
  int plate = b.node({{"mesh", plate_mesh}, {"translation", {-0.2, 0, 0}}, {"children", {light}}});
  b.node({{"translation", {0, 0.6, 0}}, {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}},
         false);
  b.camera({0, 0.5f, 3});
  int times = b.floats({0, 10}, "SCALAR");
  int values = b.floats({-0.2f, 0, 0, 0.8f, 0, 0}, "VEC3");  // 10 cm a second
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", values}}}},
        {"channels", {{{"sampler", 0}, {"target", {{"node", plate}, {"path", "translation"}}}}}}}});
  EstimateRig rig(b, dir);
  Seq& seq = rig.seq;
  TemporalCacheIntegrator& tc = rig.tc;
  double worst = 0, change = 0;
  for (int f : {2, 6, 10, 30}) {  // 5 cm of motion a frame; none after 10 s
    FrameContext c0 = seq.session->frame(f);
    V3f p(0.02f, 0, -0.03f), n(0, 1, 0);
    HemisphereSamples hits = tc.gather_kept(c0, p, n, n, 42);
    IrradianceRecord r;
    r.p = p;
    r.n = n;
    FrameContext c1 = seq.session->frame(f + 1);
    HemisphereIntegral est = tc.estimate_next(c1, r, n, hits, 42);
    HemisphereIntegral truth = integrate_hemisphere(tc.gather_kept(c1, p, n, n, 42));
    HemisphereIntegral before = integrate_hemisphere(hits);
    worst = std::max(worst, double(std::abs(luminance(est.E) / luminance(truth.E) - 1)));
    change = std::max(change, double(std::abs(luminance(before.E) / luminance(truth.E) - 1)));
  }
  std::printf(
      "moving plate: E(t+1) error %.2f %% with reprojection; %.2f %% assuming constant light\n",
      100 * worst, 100 * change);
  EXPECT_GT(change, 0.01);          // the motion matters...
  EXPECT_LT(worst, 0.25 * change);  // ...and reprojection follows it
}

TEST(TemporalCache, SamePixelsOnOneOrTwoThreads) {
  auto sets = small("trc");
  sets.push_back({"/trc/gradients", "extrapolated"});
  Seq a(kCube, sets), b(kCube, sets);
  for (int f = 30; f < 34; ++f) {
    Film x(1, 1), y(1, 1);
    {
      ThreadLimit one(1);
      x = a.frame(f);
    }
    {
      ThreadLimit two(2);
      y = b.frame(f);
    }
    for (size_t i = 0; i < x.pixel_count(); ++i)
      ASSERT_EQ(x.beauty[i], y.beauty[i]) << "frame " << f << " pixel " << i;
  }
}

TEST(TemporalCache, AMovingLightsChangeReachesTheFurtherBounces) {
  // moving_light at 5 fps (36 degrees of the lamp's circle a frame): records
  // born at t, E(t+1) estimated by reprojection against a fresh gather at t+1
  // on the same samples. Every hit's direct light is estimated again; its
  // further bounces come from the same lamp by longer paths, and must change
  // with it. Over the records, the least-squares slope of the estimate's
  // change on the true one: held as gathered at t, the further bounces made
  // it 0.73 here (1.12 with them), and lives ran on while the light moved.
  const std::string file =
      std::string(TRC_SOURCE_DIR) + "/scenes/moving_light/moving_light.trc.json";
  auto sets = small("trc");
  sets.push_back({"/ic/hemisphere_m", 32});
  sets.push_back({"/ic/hemisphere_n", 32});
  sets.push_back({"/fps", 5});
  Seq seq(file, sets);
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  double est_change = 0, true_change = 0, err = 0;
  int n = 0;
  for (int f : {3, 11}) {
    FrameContext ctx0 = seq.session->frame(f);
    seq.integrator->prepare_frame(ctx0);
    std::vector<TemporalCacheIntegrator::Life> lives = tc.lives();
    FrameContext ctx1 = seq.session->frame(f + 1);
    for (const auto& l : lives) {
      if (l.born != f || l.hits.hit_instance.empty()) continue;
      float before = luminance(integrate_hemisphere(l.hits).E);
      float est = luminance(tc.estimate_next(ctx1, l.base, l.ng, l.hits, l.key).E);
      float truth =
          luminance(integrate_hemisphere(tc.gather_kept(ctx1, l.base.p, l.base.n, l.ng, l.key)).E);
      if (!(truth > 0)) continue;
      est_change += double(est - before) * double(truth - before);
      true_change += double(truth - before) * double(truth - before);
      err += std::abs(est - truth) / truth;
      ++n;
    }
    seq.session->frame(f);
  }
  ASSERT_GT(n, 20);
  double share = est_change / true_change;
  std::printf(
      "moving lamp, %d records: estimated change %.3f of the true one, E(t+1) error %.2f %%\n", n,
      share, 100 * err / n);
  EXPECT_GT(std::sqrt(true_change / n), 0.01);  // the light did change here
  EXPECT_GT(share, 0.8);
  EXPECT_LT(share, 1.25);
}

TEST(TemporalCache, FurtherBouncesChangeInTheRatioOfTheDirectLight) {
  // Nothing changed: the ratio is exactly 1 and a hit exactly what it was
  // (a static scene's tau stays exactly 1).
  Color d(0.3f, 0.f, 2.f);
  EXPECT_EQ(further_bounce_ratio(d, d), Color(1));
  MovedHit m{};
  m.valid = true;
  m.direct = Color(0.7f, 0.1f, 0.2f);
  MovedHit same = with_further_bounces(m, Color(3), Color(1), Color(1));
  EXPECT_EQ(same.direct, m.direct);
  // The direct light of the record's hits doubled in red and halved in blue
  // (green had none): a hit of L = 3 with direct 1, now 2, has further
  // bounces 2 that change likewise.
  Color ratio = further_bounce_ratio(Color(1, 0, 4), Color(2, 0, 2));
  EXPECT_EQ(ratio, Color(2, 1, 0.5f));
  m.direct = Color(2);
  Color L =
      with_direct(Color(3), Color(1), with_further_bounces(m, Color(3), Color(1), ratio).direct);
  EXPECT_FLOAT_EQ(L[0], 2 + 2 * 2.f);
  EXPECT_FLOAT_EQ(L[1], 2 + 2 * 1.f);
  EXPECT_FLOAT_EQ(L[2], 2 + 2 * 0.5f);
  // A light gone dark takes the further bounces with it; no NaN from 0 / 0.
  EXPECT_EQ(further_bounce_ratio(Color(1), Color(0)), Color(0));
  EXPECT_EQ(further_bounce_ratio(Color(0), Color(1)), Color(1));
}

TEST(TemporalCache, LivesOpenAtTheLastFrameFollowTheLight) {
  // moving_light, a record pass over frames 40-55 with long lives (a_t 0.2):
  // a life still open at the last frame has no successor to interpolate
  // toward. Held at its birth value, it lagged the circling lamp: its change
  // since birth was 0, where with a re-check grid's reprojection alone (and
  // nothing for lives without one) it was 0.32 of the true change.
  const std::string file =
      std::string(TRC_SOURCE_DIR) + "/scenes/moving_light/moving_light.trc.json";
  auto sets = small("trc");
  sets.push_back({"/ic/hemisphere_m", 32});
  sets.push_back({"/ic/hemisphere_n", 32});
  sets.push_back({"/trc/a_t", 0.2});
  sets.push_back({"/trc/delta_max", 1000});
  sets.push_back({"/trc/cache_file", temp_dir("trc_range_end") + "/r.trccache"});
  Seq seq(file, sets);
  auto& tc = dynamic_cast<TemporalCacheIntegrator&>(*seq.integrator);
  tc.record_pass(40, 55, [&](int f) { return seq.session->frame(f); });
  // The change since birth: the life's, against that of fresh gathers at
  // birth and at the last frame (their noise alike: the same stream and
  // estimator). Held, the life's change is 0.
  std::map<int, std::vector<const RecordVersion*>> by_birth;
  for (const RecordVersion& v : tc.versions())
    if (v.end == 56 && v.born <= 51 && v.instance < 0) by_birth[v.born].push_back(&v);
  auto fresh = [&](const FrameContext& ctx, const RecordVersion& v) {
    const IrradianceRecord& r = v.record;
    uint64_t key = tc.lives()[v.slot].key;
    return luminance(integrate_hemisphere(tc.gather_kept(ctx, r.p, r.n, r.n, key)).E);
  };
  FrameContext last = seq.session->frame(55);
  std::vector<float> at_end;
  for (auto& [born, vs] : by_birth)
    for (const RecordVersion* v : vs) at_end.push_back(fresh(last, *v));
  double cross = 0, square = 0;
  size_t i = 0;
  for (auto& [born, vs] : by_birth) {
    FrameContext then = seq.session->frame(born);
    for (const RecordVersion* v : vs) {
      double truth = at_end[i++] - fresh(then, *v);
      double life = luminance(v->at(55).E) - luminance(v->record.E);
      cross += life * truth;
      square += truth * truth;
    }
  }
  ASSERT_GT(i, 20u);
  double slope = cross / square;
  std::printf(
      "%zu lives open at the last frame, 4 or more frames old: their change %.3f of the true one\n",
      i, slope);
  EXPECT_GT(std::sqrt(square / double(i)), 0.01);  // the light did change there
  EXPECT_GT(slope, 0.6);
  EXPECT_LT(slope, 1.4);
}
