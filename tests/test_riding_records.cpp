// Records that ride with their objects (issue 16): a record born on an
// animated instance keeps its object-space point exactly and is placed by the
// instance's matrix every frame; its E(t+1) is reprojected from where it will
// be, so approaching a bright static wall shortens its life, with the
// prediction close to a fresh gather there. /trc/ride = false keeps the
// paper's fixed locations.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/record_motion.h"
#include "gltf_builder.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

// A plate (half-size 0.3, facing up) sliding along +x toward a static wall
// at x = 1 (facing it), which a point light above the plate's path lights.
// The camera looks straight down on the plate, so records sit on it alone.
std::string wall_scene(const std::string& name) {
  std::string dir = temp_dir(name);
  GltfBuilder b;
  int grey = b.lambert(0.8f);
  int plate = b.node({{"mesh", b.quad_y(0.3f, 0.f, grey)}, {"translation", {-0.4, 0, 0}}});
  b.node(
      {{"mesh", b.mesh({1, 0, -1, 1, 1.5f, -1, 1, 1.5f, 1, 1, 0, 1}, {0, 2, 1, 0, 3, 2}, grey)}});
  b.light({{"type", "point"}, {"intensity", 3000.0}}, {0.3f, 1.2f, 0});
  b.camera({0, 2.2f, 0}, 0.8f, {-0.7071068f, 0, 0, 0.7071068f});
  b.animate_translation(plate, {0, 4}, {-0.4f, 0, 0, 0.4f, 0, 0});  // 10 cm a frame at 2 fps
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}, {"fps", 2}, {"resolution", {24, 18}}});
}

std::vector<std::pair<std::string, Json>> trc_sets(bool ride) {
  return {{"/integrator", "trc"},
          {"/spp", 1},
          {"/ic/hemisphere_m", 32},
          {"/ic/hemisphere_n", 32},
          {"/trc/gradients", "extrapolated"},
          {"/trc/ride", ride}};
}

}  // namespace

TEST(RecordMotion, WorldAndObjectSpaceAreInverse) {
  // A rotation about y by 30 degrees, a uniform scale of 2 and a translation.
  Trs trs;
  trs.translation = V3f(1, 2, 3);
  trs.rotation = Quatf(std::cos(0.2618f), 0, std::sin(0.2618f), 0);
  trs.scale = V3f(2);
  RecordPlacement at{trs_matrix(trs), trs_matrix(trs).inverse()};
  IrradianceRecord o;
  o.p = V3f(0.1f, 0.2f, 0.3f);
  o.n = V3f(0, 0, 1);
  o.E = Color(1);
  o.R = 0.5f;
  for (int c = 0; c < 3; ++c) o.grad_p[c] = V3f(1, 0, 0), o.grad_r[c] = V3f(0, 1, 0);
  IrradianceRecord w = record_to_world(o, at);
  // The normal turns 30 degrees about y; the rotation gradient (an axis) turns
  // with it and does not scale; a translation gradient halves (twice the distance).
  EXPECT_NEAR(w.n.x, 0.5f, 1e-5f);
  EXPECT_NEAR(w.n.z, 0.8660254f, 1e-5f);
  EXPECT_NEAR(w.grad_r[0].y, 1.f, 1e-5f);
  EXPECT_NEAR(w.grad_p[0].length(), 0.5f, 1e-5f);
  // E(p) ~ E + (p - p_K) . g is the same number in both spaces.
  V3f dq(0.01f, 0.02f, -0.01f);
  V3f dp = transform_point(at.xform, o.p + dq) - w.p;
  EXPECT_NEAR(dq.dot(o.grad_p[0]), dp.dot(w.grad_p[0]), 1e-5f);
  IrradianceRecord back = record_to_object(w, at);
  EXPECT_LT((back.p - o.p).length(), 1e-5f);
  EXPECT_LT((back.n - o.n).length(), 1e-5f);
  EXPECT_LT((back.grad_p[0] - o.grad_p[0]).length(), 1e-5f);
  EXPECT_LT((back.grad_r[0] - o.grad_r[0]).length(), 1e-5f);
}

TEST(RidingRecords, ARecordOnATranslatingPlateMovesWithItExactly) {
  Seq seq(wall_scene("ride_plate"), trc_sets(true));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  int plate = 0;  // the plate is the first instance
  ASSERT_TRUE(seq.scene.instance_animated(0));
  std::map<uint32_t, std::pair<uint64_t, V3f>> seen;  // id -> (sample stream, object-space point)
  int checked = 0;
  for (int f = 0; f < 6; ++f) {
    FrameContext ctx = seq.session->frame(f);
    FrameStats st;
    seq.session->render(*seq.integrator, ctx, st);  // shading counts coverage: replacement needs it
    V3f shift = ctx.state.world[size_t(seq.scene.instances[0].node)].translation();
    for (uint32_t id = 0; id < tc.store().id_bound(); ++id) {
      if (!tc.store().alive(id)) continue;
      const auto& l = tc.lives()[id];
      if (l.instance != plate) {  // on the wall: fixed, where it was born
        EXPECT_EQ(l.instance, -1);
        continue;
      }
      const IrradianceRecord& w = tc.store()[id];
      // Placed by the plate's matrix: object point plus the plate's translation.
      EXPECT_LT((w.p - (l.base.p + shift)).length(), 1e-5f) << id << " at " << f;
      EXPECT_LT((w.n - V3f(0, 1, 0)).length(), 1e-5f);
      auto it = seen.find(id);
      if (it != seen.end() && it->second.first == l.key) {
        // The same object-space point, bit for bit, through its life and its
        // replacements (which keep its stream; a slot reused elsewhere has another).
        EXPECT_EQ(l.base.p, it->second.second) << id << " at " << f;
        ++checked;
      }
      seen[id] = {l.key, l.base.p};
    }
  }
  std::printf("%d records followed\n", checked);
  EXPECT_GT(checked, 20);
}

TEST(RidingRecords, ApproachingABrightWallShortensTheLifeAndIsPredicted) {
  Seq seq(wall_scene("ride_wall"), trc_sets(true));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  double err = 0, change = 0;
  int n = 0, short_lives = 0, estimated = 0;
  std::vector<uint32_t> ids;
  for (int f : {1, 3, 5}) {
    FrameContext c0 = seq.session->frame(f);
    seq.integrator->prepare_frame(c0);
    std::vector<TemporalCacheIntegrator::Life> lives = tc.lives();
    FrameContext c1 = seq.session->frame(f + 1);
    ids.clear();
    for (uint32_t id = 0; id < lives.size(); ++id) {
      const auto& l = lives[id];
      if (!tc.store().alive(id) || l.born != f || l.hits.hit_instance.empty() || l.instance < 0)
        continue;
      ids.push_back(id);
      IrradianceRecord r1 = tc.world_record(c1, l);  // where it rides to
      V3f ng1 =
          normal_to_world(l.ng, {c1.accel->world(l.instance), c1.accel->world_inverse(l.instance)});
      Color est = tc.estimate_next(c1, r1, ng1, l.hits, l.key, nullptr, true).E;
      Color truth = integrate_hemisphere(tc.gather_kept(c1, r1.p, r1.n, ng1, l.key)).E;
      Color before = integrate_hemisphere(l.hits).E;
      float t = luminance(truth);
      ASSERT_GT(t, 0.f);
      err += std::abs(luminance(est) / t - 1);
      change += std::abs(luminance(before) / t - 1);
      ++n;
    }
    // Its own record keeping at f + 1 estimated them: lives below delta_max
    // (a life of one frame was replaced at once).
    seq.integrator->prepare_frame(c1);
    for (uint32_t id : ids) {
      const auto& l = tc.lives()[id];
      ++estimated;
      short_lives += l.born == f + 1 || (l.estimated && l.lifespan < 20);
    }
    seq.session->frame(f);  // not sequential: the next prepare starts afresh
  }
  ASSERT_GT(n, 10);
  std::printf(
      "riding toward the wall: E(t+1) %.2f %% off a fresh gather there, %.2f %% change; "
      "%d of %d lives below delta_max\n",
      100 * err / n, 100 * change / n, short_lives, estimated);
  EXPECT_GT(change / n, 0.02);   // the wall's distance matters...
  EXPECT_LT(err / n, 0.035);     // ...the prediction is within a few percent...
  EXPECT_LT(err, 0.3 * change);  // ...and follows it
  EXPECT_GT(short_lives, estimated / 2);
}

TEST(RidingRecords, FixedLocationsStayWhereTheyWereBorn) {
  Seq seq(wall_scene("ride_fixed"), trc_sets(false));
  const auto& tc = dynamic_cast<const TemporalCacheIntegrator&>(*seq.integrator);
  std::map<uint32_t, V3f> first;
  int kept = 0;
  for (int f = 0; f < 4; ++f) {
    FrameContext ctx = seq.session->frame(f);
    seq.integrator->prepare_frame(ctx);
    for (uint32_t id = 0; id < tc.store().id_bound(); ++id) {
      if (!tc.store().alive(id)) continue;
      EXPECT_EQ(tc.lives()[id].instance, -1);
      if (tc.lives()[id].born == 0 && first.count(id)) {
        EXPECT_EQ(tc.store()[id].p, first[id]);
        ++kept;
      }
      if (f == 0) first[id] = tc.store()[id].p;
    }
  }
  EXPECT_GT(kept, 5);
}

TEST(RidingRecords, TheShadingPassPlacesRidingVersionsByTheirInstance) {
  // Interpolated mode: the record pass writes riding versions in object
  // space; the shading pass rebuilds each frame's records from them alone
  // and must put them where the plate is at that frame.
  auto sets = trc_sets(true);
  sets.push_back({"/trc/gradients", "interpolated"});
  sets.push_back({"/frames/start", 0});
  sets.push_back({"/frames/end", 5});
  sets.push_back({"/trc/cache_file", temp_dir("ride_passes") + "/r.trccache"});
  Seq seq(wall_scene("ride_passes_scene"), sets);
  auto& tc = dynamic_cast<TemporalCacheIntegrator&>(*seq.integrator);
  std::vector<int> frames = {0, 1, 2, 3, 4, 5};
  tc.begin_sequence(frames, [&](int f) { return seq.session->frame(f); });
  int riding = 0;
  for (int f : frames) {
    FrameContext ctx = seq.session->frame(f);
    FrameStats st;
    seq.session->render(tc, ctx, st);
    V3f shift = ctx.state.world[size_t(seq.scene.instances[0].node)].translation();
    for (const RecordVersion& v : tc.versions()) {
      if (v.born > f || f >= v.end || v.instance < 0) continue;
      ASSERT_EQ(v.instance, 0);
      ASSERT_TRUE(tc.store().alive(v.slot));
      EXPECT_LT((tc.store()[v.slot].p - (v.record.p + shift)).length(), 1e-5f) << f;
      ++riding;
    }
    EXPECT_GT(stat(st, "records_riding"), 0) << f;
  }
  EXPECT_GT(riding, 20);
}
