// Embree wrapper: self-intersection in corners and at grazing angles, and
// per-frame updates of animated instances (static ones untouched).
#include <gtest/gtest.h>

#include "cache/hemisphere_gather.h"
#include "cache/hsh_projection.h"
#include "gltf_builder.h"
#include "renderer/accel/accel.h"
#include "renderer/render/surface.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;
using namespace trc::test;

namespace {
// A floor (y = 0) and a wall (x = 0) meeting in a corner, far from the origin
// so that float steps are large.
Scene corner_scene(float offset) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  float o = offset, L = 10;
  b.node({{"mesh", b.mesh({o, 0, -L + o, o, 0, L + o, o + L, 0, L + o, o + L, 0, -L + o},
                          {0, 1, 2, 0, 2, 3}, m)}});
  b.node({{"mesh",
           b.mesh({o, 0, -L + o, o, L, -L + o, o, L, L + o, o, 0, L + o}, {0, 1, 2, 0, 2, 3}, m)}});
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  return load_gltf(b.write(temp_dir("corner" + std::to_string(int(offset)))));
}
}  // namespace

TEST(Accel, GrazingRaysDoNotHitTheirOwnSurface) {
  for (float offset : {0.f, 1000.f}) {
    Scene s = corner_scene(offset);
    Accel accel(s);
    int self_hits = 0;
    for (int i = 0; i < 2000; ++i) {
      // Points on the floor, rays leaving at grazing angles (1e-4 .. 1e-2 rad).
      V3f p(offset + 1 + 0.004f * float(i), 0, offset + 0.37f * float(i % 17) - 3);
      float elev = 1e-4f * float(1 + i % 100);
      V3f d = V3f(std::cos(elev) * 0.6f, std::sin(elev), std::cos(elev) * 0.8f).normalized();
      Hit h = accel.intersect(spawn_ray(p, V3f(0, 1, 0), d));
      if (h.valid() && h.instance == 0) ++self_hits;
    }
    EXPECT_EQ(self_hits, 0) << "offset " << offset;
  }
}

TEST(Accel, RaysFromACornerDoNotHitTheAdjacentWallAtZero) {
  for (float offset : {0.f, 1000.f}) {
    Scene s = corner_scene(offset);
    Accel accel(s);
    int bad = 0;
    for (int i = 0; i < 1000; ++i) {
      // On the floor, exactly on the wall's plane (the corner edge), leaving up and away.
      V3f p(offset, 0, offset - 5 + 0.01f * float(i));
      V3f d = V3f(0.01f + 0.001f * float(i % 50), 1, 0.1f).normalized();
      Hit h = accel.intersect(spawn_ray(p, V3f(0, 1, 0), d));
      if (h.valid()) ++bad;  // nothing is above the floor on the open side
    }
    EXPECT_EQ(bad, 0) << "offset " << offset;
    // Shadow rays between the two surfaces near the corner are not blocked by either.
    int blocked = 0;
    for (int i = 0; i < 1000; ++i) {
      V3f p(offset + 1e-3f * float(1 + i), 0, offset);     // floor, near the wall
      V3f q(offset, 1e-3f * float(1 + i), offset + 0.5f);  // wall, near the floor
      if (accel.occluded(spawn_shadow_ray(p, V3f(0, 1, 0), q + surface_epsilon(q) * V3f(1, 0, 0))))
        ++blocked;
    }
    EXPECT_EQ(blocked, 0) << "offset " << offset;
  }
}

TEST(Accel, GatherRaysFromASeamTowardTheFloorHitIt) {
  // A point of the wall (x = offset) on the floor's plane (y = 0): rays down
  // into the floor start on its plane. From the point itself they pass under it;
  // from gather_origin, a step toward an eye in the room, every one hits it.
  for (float offset : {0.f, 1000.f}) {
    Scene s = corner_scene(offset);
    Accel accel(s);
    V3f ng(1, 0, 0), eye(offset + 3, 1, offset + 3);
    int from_point = 0, from_origin = 0;
    for (int i = 0; i < 1000; ++i) {
      V3f p(offset, 0, offset - 5 + 0.01f * float(i));
      V3f d = V3f(0.2f + 0.001f * float(i % 50), -0.05f - 0.01f * float(i % 30), 0.1f).normalized();
      if (accel.intersect(spawn_ray(p, ng, d)).instance == 0) ++from_point;
      V3f o = gather_origin(p, ng, eye);
      EXPECT_LE((o - p).length(), 33.f * surface_epsilon(p));  // a step of float size
      if (accel.intersect(spawn_ray(o, ng, d)).instance == 0) ++from_origin;
    }
    EXPECT_EQ(from_origin, 1000) << "offset " << offset;
    std::printf("offset %g: %d of 1000 rays from the point itself hit the floor\n", offset,
                from_point);
  }
  // An eye behind the surface: no step.
  V3f p(0, 0, 0);
  EXPECT_EQ(gather_origin(p, V3f(1, 0, 0), V3f(-3, 1, 0)), p);
}

TEST(Accel, AnimatedInstanceMovesStaticStays) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  int quad = b.quad_y(0.5f, 0, m);
  b.node({{"mesh", quad}, {"translation", {0, 0, 0}}});               // static, at y = 0
  int moving = b.node({{"mesh", quad}, {"translation", {5, 1, 0}}});  // animated
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 2, 0});
  int times = b.floats({0, 1}, "SCALAR");
  int values = b.floats({5, 1, 0, 5, 3, 0}, "VEC3");
  b.doc["animations"] = Json::array(
      {{{"samplers", {{{"input", times}, {"output", values}}}},
        {"channels",
         {{{"sampler", 0}, {"target", {{"node", moving}, {"path", "translation"}}}}}}}});
  Scene s = load_gltf(b.write(temp_dir("accel_anim")));
  Accel accel(s);
  auto down = [&](float x) {
    Ray r;
    r.o = V3f(x, 10, 0);
    r.d = V3f(0, -1, 0);
    return accel.intersect(r);
  };
  EXPECT_NEAR(down(5).t, 9.f, 1e-4f);
  accel.update(s.at(0.5f));
  Hit h = down(5);
  EXPECT_EQ(h.instance, 1);      // the hit names the moving instance...
  EXPECT_NEAR(h.t, 8.f, 1e-4f);  // ...at its new height, y = 2
  EXPECT_NEAR(down(0).t, 10.f, 1e-4f);
  EXPECT_EQ(down(0).instance, 0);
  // Surface points use the updated vertices and transform.
  Ray r;
  r.o = V3f(5, 10, 0);
  r.d = V3f(0, -1, 0);
  SurfacePoint sp = make_surface(s, accel, r, h);
  EXPECT_NEAR(sp.p.y, 2.f, 1e-5f);
  EXPECT_NEAR(accel.world(1).translation().y, 2.f, 1e-5f);
}

// The emitters' own scene: a ray meets the nearest emissive instance through
// whatever stands before it (and through an emitter's cut-out, as every
// ray passes one), named as the whole scene names it, moves with an
// animated lamp, and is absent when the option is off.
TEST(Accel, EmitterSceneFindsTheNearestEmitterThroughOccluders) {
  GltfBuilder b;
  int grey = b.lambert(0.5f), lamp = b.lambert(0.f, 4.f);
  int quad = b.quad_y(0.5f, 0, grey), lamp_quad = b.quad_y(0.5f, 0, lamp);
  b.node({{"mesh", quad}, {"translation", {0, 1, 0}}});       // 0: an occluder at y = 1
  b.node({{"mesh", lamp_quad}, {"translation", {0, 3, 0}}});  // 1: a lamp at y = 3
  // 2: an emissive cut-out (alpha 0.2 under the cutoff: all hole) at y = 2.5
  int hole = b.material({{"alphaMode", "MASK"},
                         {"pbrMetallicRoughness", {{"baseColorFactor", {1, 1, 1, 0.2}}}},
                         {"emissiveFactor", {1, 1, 1}}});
  b.node({{"mesh", b.quad_y(0.5f, 2.5f, hole)}});
  int moving = b.node({{"mesh", lamp_quad}, {"translation", {0, 5, 0}}});  // 3: a moving lamp
  b.camera({0, 1, 3});
  b.animate_translation(moving, {0, 1}, {0, 5, 0, 0, 2, 0});
  Scene s = load_gltf(b.write(temp_dir("accel_emitters")));
  Ray up;
  up.o = V3f(0.1f, 0, 0.2f);
  up.d = V3f(0, 1, 0);
  {
    Accel accel(s);
    ASSERT_TRUE(accel.emitter_scene());
    EXPECT_EQ(accel.intersect(up).instance, 0);  // the whole scene: the occluder first
    Hit e = accel.intersect_emitters(up);
    EXPECT_EQ(e.instance, 1);  // through it, the nearer lamp (through the cut-out too)
    EXPECT_NEAR(e.t, 3.f, 1e-5f);
    // Where nothing stands before the lamp, the very hit of the whole scene.
    Ray clear{V3f(0.1f, 2, 0.2f), V3f(0.05f, 1, -0.02f)};
    Hit a = accel.intersect_emitters(clear), b = accel.intersect(clear);
    EXPECT_EQ(a.instance, b.instance);
    EXPECT_EQ(a.prim, b.prim);
    EXPECT_EQ(a.t, b.t);
    EXPECT_EQ(a.u, b.u);
    EXPECT_EQ(a.v, b.v);
    accel.update(s.at(1.f));  // the moving lamp comes down to y = 2, below the other
    e = accel.intersect_emitters(up);
    EXPECT_EQ(e.instance, 3);
    EXPECT_NEAR(e.t, 2.f, 1e-5f);
    Ray away = up;
    away.d = V3f(0, -1, 0);
    EXPECT_FALSE(accel.intersect_emitters(away).valid());
  }
  Accel plain(s, false);
  EXPECT_FALSE(plain.emitter_scene());
  EXPECT_FALSE(plain.intersect_emitters(up).valid());
}

// A gather cell whose shading is NaN or infinite is dropped (black) and
// counted: the irradiance, the HSH coefficients and every pixel stay finite.
TEST(Accel, NonFiniteGatherCellsAreDroppedAndCounted) {
  GltfBuilder b;
  int m = b.lambert(0.5f);
  b.node({{"mesh", b.quad_y(5, 2, m, true)}});  // a ceiling over the record
  b.camera({0, 1, 3});
  b.light({{"type", "point"}}, {0, 1, 0});
  Scene s = load_gltf(b.write(temp_dir("nan_cells")));
  Accel accel(s);
  GatherParams gp;
  gp.M = gp.N = 8;
  HemisphereSamples hs;
  uint64_t rays = 0;
  size_t shaded = 0;
  GatherShader shade = [&](const Ray&, const Hit&, size_t cell, Sampler&) {
    ++shaded;
    GatherSample g;
    g.L = cell % 7 == 0 ? Color(std::nanf(""), 1, 1) : cell % 11 == 0 ? Color(INFINITY) : Color(1);
    return g;
  };
  gather_hemisphere(accel, V3f(0), V3f(0, 1, 0), V3f(0, 1, 0), gp, 7, shade, hs, rays);
  ASSERT_GT(shaded, 32u);
  size_t bad = 0;
  for (size_t c = 0; c < hs.dir.size(); ++c)
    if (hs.dist[c] < INFINITY && (c % 7 == 0 || c % 11 == 0)) ++bad;
  EXPECT_EQ(hs.dropped, bad);
  EXPECT_GT(bad, 0u);
  for (const Color& L : hs.L) EXPECT_TRUE(is_finite(L));
  HemisphereIntegral hi = integrate_hemisphere(hs);
  EXPECT_TRUE(is_finite(hi.E));
  HshProjection proj = project_hsh(hs, 3);
  for (const Color& l : proj.lambda) EXPECT_TRUE(is_finite(l));
}
