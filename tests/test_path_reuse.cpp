// A replacement record's gather takes from its predecessor's every cell none
// of whose rays came near an object that moved (cache/path_reuse.h): the
// segment tests against a mover's sphere and box, and the gather that copies
// such cells gives what tracing them again gives, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>

#include "cache/hemisphere_gather.h"
#include "cache/path_reuse.h"
#include "gltf_builder.h"
#include "integrators/hit_budget.h"
#include "integrators/irradiance_cache.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"
#include "test_job.h"

using namespace trc;
using namespace trc::test;

namespace {

MoverPose sphere_pose(const V3f& c, float r) {
  MoverPose m;
  m.sphere = {c, r};
  return m;
}

// A unit cube (side 1) centred at `c`: its sphere and its box.
MoverPose cube_pose(const V3f& c) {
  MoverPose m;
  m.sphere = {c, 0.8660254f};
  m.boxed = true;
  M44f world;
  world.setTranslation(c);
  m.to_object = world.inverse();
  m.box = Imath::Box3f(V3f(-0.5f), V3f(0.5f));
  m.margin = 1e-4f;
  return m;
}

RaySegment seg(const V3f& a, const V3f& b) {
  return {a, b - a, 1.f};
}

}  // namespace

TEST(PathReuse, ASegmentIsNearAMoverOnlyWhereItComesWithinItsSphere) {
  MoverReach reach({sphere_pose(V3f(0), 1.f)});
  EXPECT_TRUE(reach.near(seg(V3f(-5, 0.5f, 0), V3f(5, 0.5f, 0))));      // through it
  EXPECT_TRUE(reach.near(seg(V3f(-5, 0.999f, 0), V3f(5, 0.999f, 0))));  // grazing it
  EXPECT_FALSE(reach.near(seg(V3f(-5, 1.01f, 0), V3f(5, 1.01f, 0))));   // passing by
  EXPECT_FALSE(reach.near(seg(V3f(-5, 0, 0), V3f(-1.01f, 0, 0))));      // stopping short
  // A ray to infinity (an escaped ray, or the sky's): tested to beyond the mover.
  EXPECT_TRUE(reach.near({V3f(-5, 0, 0), V3f(1, 0, 0), INFINITY}));
  EXPECT_TRUE(reach.near({V3f(-500, 0.5f, 0), V3f(0.01f, 0, 0), INFINITY}));  // d not unit
  EXPECT_FALSE(reach.near({V3f(-5, 0, 0), V3f(-1, 0, 0), INFINITY}));         // away from it
  EXPECT_FALSE(reach.near({V3f(-5, 0, 0), V3f(0, 1, 0), INFINITY}));          // beside it
  EXPECT_FALSE(MoverReach({}).near(seg(V3f(-5, 0, 0), V3f(5, 0, 0))));        // no mover
}

TEST(PathReuse, AThinRayFarAlongStillMeetsASmallMover) {
  // 1 cm across, 100 m along the ray: |aq|^2 less the projection's square
  // would lose the 5 mm in float rounding.
  MoverReach reach({sphere_pose(V3f(0), 0.01f)});
  EXPECT_TRUE(reach.near(seg(V3f(-100, 0.005f, 0), V3f(100, 0.005f, 0))));
  EXPECT_TRUE(reach.near({V3f(-100, 0.005f, 0.003f), V3f(1, 0, 0), INFINITY}));
  EXPECT_FALSE(reach.near(seg(V3f(-100, 0.02f, 0), V3f(100, 0.02f, 0))));
}

TEST(PathReuse, ARigidMoversBoxSparesTheRaysItsSphereWouldCatch) {
  // A line parallel to z at (0.6, 0.6): 0.85 from the cube's centre, inside
  // its sphere (0.87), outside its box (x, y > 0.5).
  const V3f c(3, 0, 0);
  RaySegment corner = seg(c + V3f(0.6f, 0.6f, -5), c + V3f(0.6f, 0.6f, 5));
  RaySegment face = seg(c + V3f(0.45f, 0.45f, -5), c + V3f(0.45f, 0.45f, 5));
  MoverPose sphere_only = cube_pose(c);
  sphere_only.boxed = false;
  EXPECT_TRUE(MoverReach({sphere_only}).near(corner));
  EXPECT_FALSE(MoverReach({cube_pose(c)}).near(corner));
  EXPECT_TRUE(MoverReach({cube_pose(c)}).near(face));  // through the box (the world transform)
  EXPECT_FALSE(MoverReach({cube_pose(V3f(0))}).near(face));
  // More than a few movers go through the spheres' tree: the same answers.
  std::vector<MoverPose> many;
  for (int k = 0; k < 20; ++k) many.push_back(cube_pose(V3f(0, 10.f + 3.f * float(k), 0)));
  many.push_back(cube_pose(c));
  EXPECT_FALSE(MoverReach(many).near(corner));
  EXPECT_TRUE(MoverReach(many).near(face));
  EXPECT_TRUE(MoverReach(many).near(seg(V3f(0, 40, -5), V3f(0, 40, 5))));
}

TEST(PathReuse, ACellIsUnchangedOnlyWhenNoneOfItsRaysIsNear) {
  HemisphereSamples g;
  g.resize(1, 3);
  // Cell 0: two rays clear of the mover; cell 1: its second ray crosses it;
  // cell 2: no ray (below the surface).
  g.path = {seg(V3f(0, 5, 0), V3f(1, 5, 0)), seg(V3f(1, 5, 0), V3f(1, 6, 0)),
            seg(V3f(0, 5, 0), V3f(0, 4, 0)), seg(V3f(0, 4, 0), V3f(0, -4, 0))};
  g.path_begin = {0, 2, 4, 4};
  std::vector<uint8_t> same = unchanged_cells(g, MoverReach({sphere_pose(V3f(0), 1.f)}));
  EXPECT_EQ(same, (std::vector<uint8_t>{1, 0, 1}));
  EXPECT_EQ(std::count(same.begin(), same.end(), 1), 2);
  g.path_begin.clear();  // no paths kept: nothing is known unchanged
  EXPECT_EQ(unchanged_cells(g, MoverReach({})), (std::vector<uint8_t>{0, 0, 0}));
}

TEST(PathReuse, CopiedCellsAreTheCellsATraceGivesAgain) {
  // A lit box room, four bounces: each cell's path takes several rays.
  std::string dir = temp_dir("path_reuse_gather");
  GltfBuilder b;
  int white = b.lambert(0.7f);
  std::vector<float> p = {-2, 0, -2, 2, 0, -2, 2, 3, -2, -2, 3, -2,
                          -2, 0, 2,  2, 0, 2,  2, 3, 2,  -2, 3, 2};
  std::vector<uint32_t> idx = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                               3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
  b.node({{"mesh", b.mesh(p, idx, white)}});
  b.camera({0, 1.5f, 1.9f});
  b.light({{"type", "point"}, {"intensity", 4000.0}}, {-0.5f, 2.5f, -1.0f});
  b.write(dir);
  Settings settings = Settings::load(
      all_settings(),
      write_settings(
          dir, {{"scene", "scene.gltf"}, {"resolution", {8, 8}}, {"path", {{"max_bounces", 4}}}}));
  settings.set("/ic/hemisphere_m", 16, "test");
  settings.set("/ic/hemisphere_n", 16, "test");
  Job job = Job::from(settings);
  Scene scene = load_gltf(job.scene);
  Session session(scene, job, settings);
  FrameContext ctx = session.frame(0);
  IrradianceCacheIntegrator ic(ic_params(settings));
  const V3f at(0.3f, 0.f, 0.2f), n(0, 1, 0);

  HemisphereSamples first, again, half;
  uint64_t rays_first = 0, rays_again = 0, rays_half = 0;
  CellReuse keep;
  keep.keep_paths = true;
  ic.gather(ctx, at, n, n, 4321, first, rays_first, true, &keep);
  const size_t cells = first.L.size();
  ASSERT_EQ(first.path_begin.size(), cells + 1);
  // Every cell logged its gather ray first, and its path's further rays.
  EXPECT_GT(first.path.size(), 2 * cells);
  EXPECT_GE(first.path.size(), size_t(rays_first));

  std::vector<uint8_t> all(cells, 1), every_other(cells, 0);
  for (size_t c = 0; c < cells; c += 2) every_other[c] = 1;
  CellReuse from_all = keep, from_half = keep;
  from_all.from = from_half.from = &first;
  from_all.same = &all;
  from_half.same = &every_other;
  ic.gather(ctx, at, n, n, 4321, again, rays_again, true, &from_all);
  ic.gather(ctx, at, n, n, 4321, half, rays_half, true, &from_half);
  EXPECT_EQ(rays_again, 0u);
  EXPECT_EQ(again.reused, cells);
  EXPECT_EQ(half.reused, cells / 2);
  EXPECT_GT(rays_half, rays_first / 4);
  EXPECT_LT(rays_half, 3 * rays_first / 4);
  for (const HemisphereSamples* g : {&again, &half}) {
    EXPECT_EQ(g->path_begin, first.path_begin);
    for (size_t c = 0; c < cells; ++c) {
      ASSERT_EQ(g->L[c], first.L[c]) << c;
      ASSERT_EQ(g->dist[c], first.dist[c]) << c;
      ASSERT_EQ(g->hit_point[c], first.hit_point[c]) << c;
      ASSERT_EQ(g->direct[c], first.direct[c]) << c;
      ASSERT_EQ(g->hit_instance[c], first.hit_instance[c]) << c;
      ASSERT_EQ(g->hit_prim[c], first.hit_prim[c]) << c;
      ASSERT_EQ(g->hit_uv[c], first.hit_uv[c]) << c;
      // (NaN where no emitter was sampled: the point light's: compared as bits)
      ASSERT_EQ(std::memcmp(&g->shadow_end[c], &first.shadow_end[c], sizeof(V3f)), 0) << c;
    }
    ASSERT_EQ(g->path.size(), first.path.size());
    for (size_t k = 0; k < first.path.size(); ++k) {
      ASSERT_EQ(g->path[k].o, first.path[k].o) << k;
      ASSERT_EQ(g->path[k].d, first.path[k].d) << k;
      ASSERT_EQ(g->path[k].t, first.path[k].t) << k;
    }
  }
  // From another place (another origin) nothing is taken.
  HemisphereSamples moved;
  uint64_t rays_moved = 0;
  ic.gather(ctx, at + V3f(0.1f, 0, 0), n, n, 4321, moved, rays_moved, true, &from_all);
  EXPECT_EQ(moved.reused, 0u);
  EXPECT_GT(rays_moved, 2 * cells);
}

TEST(PathReuse, PathsTakeOnlyWhatTheHitsLeave) {
  HitBudget b;
  b.set_limit(1000, "job.json");
  EXPECT_TRUE(b.try_reserve(400, 0.5));
  EXPECT_FALSE(b.try_reserve(200, 0.5));  // past half: no paths
  EXPECT_EQ(b.held(), 400u);
  b.reserve(500, 0);  // the hits may take the rest
  EXPECT_FALSE(b.try_reserve(200, 1.0));
  b.release(400);  // the paths freed
  EXPECT_EQ(b.held(), 500u);
  EXPECT_TRUE(b.try_reserve(500, 1.0));
  EXPECT_THROW(b.reserve(1, 0), InputError);
}
