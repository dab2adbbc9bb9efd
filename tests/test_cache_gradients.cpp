// Irradiance gradients against finite differences of brute-force irradiance
// (a 256 x 256 gather at displaced points and tilted normals, with the same
// jitter), in several configurations, one of them next to an occluder.
#include <gtest/gtest.h>

#include "cache/hemisphere.h"
#include "gltf_builder.h"
#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;
using namespace trc::test;

namespace {

// A room lit by a point light (deterministic direct light at every gather hit),
// a receiver quad floating in it, and optionally a block next to the receiver.
struct GradientScene {
  Settings settings;
  Job job;
  Scene scene;
  std::unique_ptr<Session> session;
  FrameContext ctx;

  GradientScene(bool occluder, const std::string& name) : settings(all_settings()) {
    std::string dir = temp_dir(name);
    GltfBuilder b;
    int white = b.lambert(0.7f),
        red = b.material({{"extras", {{"trc", {{"kd", {0.8, 0.1, 0.1}}}}}}});
    auto box = [&](float x0, float x1, float y0, float y1, float z0, float z1, int m) {
      std::vector<float> p = {x0, y0, z0, x1, y0, z0, x1, y1, z0, x0, y1, z0,
                              x0, y0, z1, x1, y0, z1, x1, y1, z1, x0, y1, z1};
      std::vector<uint32_t> i = {0, 2, 1, 0, 3, 2, 4, 5, 6, 4, 6, 7, 0, 1, 5, 0, 5, 4,
                                 3, 7, 6, 3, 6, 2, 0, 4, 7, 0, 7, 3, 1, 2, 6, 1, 6, 5};
      b.node({{"mesh", b.mesh(p, i, m)}});
    };
    box(-2, 2, 0, 3, -2, 2, white);     // the room
    box(1.5f, 1.9f, 0, 3, -2, 2, red);  // a red slab against the +x wall
    if (occluder) box(0.15f, 0.45f, 0.9f, 1.3f, -0.2f, 0.2f, white);  // next to the receiver
    b.camera({0, 1.5f, 1.9f});
    b.light({{"type", "point"}, {"intensity", 4000.0}}, {-0.5f, 2.5f, -1.0f});
    b.write(dir);
    std::string s = write_settings(
        dir, {{"scene", "scene.gltf"}, {"resolution", {8, 8}}, {"path", {{"max_bounces", 1}}}});
    settings = Settings::load(all_settings(), s);
    job = Job::from(settings);
    scene = load_gltf(job.scene);
    session = std::make_unique<Session>(scene, job, settings);
    ctx = session->frame(0);
  }

  HemisphereIntegral integral(const V3f& p, const V3f& n, int res) {
    Settings s = settings;
    s.set("/ic/hemisphere_m", res, "test");
    s.set("/ic/hemisphere_n", res, "test");
    IrradianceCacheIntegrator ic(ic_params(s));
    HemisphereSamples hs;
    uint64_t rays = 0;
    ic.gather(ctx, p, n, n, 1234, hs, rays);
    return integrate_hemisphere(hs);
  }
};

Frame frame_of(const V3f& n) {
  return Frame(n);
}

// The gradient's error is judged against its own size (the vector in the tangent
// plane), or 5% of E per unit length when the gradient is tiny.
void expect_close(const V2f& est, const V2f& fd, float E, float tol, const std::string& what) {
  float scale = std::max(fd.length(), 0.05f * E);
  EXPECT_LT((est - fd).length(), tol * scale)
      << what << ": estimate (" << est.x << ", " << est.y << ") finite difference (" << fd.x << ", "
      << fd.y << ") E " << E;
}

void check_translation(GradientScene& gs, const V3f& p, const V3f& n, float tol) {
  HemisphereIntegral g = gs.integral(p, n, 64);
  Frame f = frame_of(n);
  const float h = 0.01f;
  V2f fd[3], est[3];
  for (int axis = 0; axis < 2; ++axis) {
    V3f dir = axis ? f.b : f.t;
    HemisphereIntegral plus = gs.integral(p + h * dir, n, 256),
                       minus = gs.integral(p - h * dir, n, 256);
    for (int c = 0; c < 3; ++c) {
      fd[c][axis] = (plus.E[c] - minus.E[c]) / (2 * h);
      est[c][axis] = f.to_world(g.grad_p[c]).dot(dir);
    }
  }
  for (int c = 0; c < 3; ++c)
    expect_close(est[c], fd[c], g.E[c], tol, "translation, channel " + std::to_string(c));
}

void check_rotation(GradientScene& gs, const V3f& p, const V3f& n, float tol) {
  HemisphereIntegral g = gs.integral(p, n, 64);
  Frame f = frame_of(n);
  const float ang = 0.02f;
  V2f fd[3], est[3];
  for (int k = 0; k < 2; ++k) {
    V3f axis = k ? f.b : f.t;
    // n rotated by +-ang about axis; E(n') ~ E + (n x n') . grad_r
    V3f np = (n * std::cos(ang) + axis.cross(n) * std::sin(ang)).normalized();
    V3f nm = (n * std::cos(ang) - axis.cross(n) * std::sin(ang)).normalized();
    HemisphereIntegral plus = gs.integral(p, np, 256), minus = gs.integral(p, nm, 256);
    for (int c = 0; c < 3; ++c) {
      fd[c][k] = (plus.E[c] - minus.E[c]) / (2 * std::sin(ang));
      est[c][k] = f.to_world(g.grad_r[c]).dot(axis);
    }
  }
  for (int c = 0; c < 3; ++c)
    expect_close(est[c], fd[c], g.E[c], tol, "rotation, channel " + std::to_string(c));
}

}  // namespace

TEST(Gradients, TranslationMatchesFiniteDifferences) {
  GradientScene open(false, "grad_open");
  check_translation(open, V3f(0.3f, 1.0f, 0.1f), V3f(0, 1, 0), 0.25f);  // facing up
  check_translation(open, V3f(0.8f, 1.2f, -0.3f), V3f(1, 0.3f, 0).normalized(),
                    0.25f);  // facing the red slab
}

TEST(Gradients, TranslationNextToAnOccluder) {
  GradientScene near(true, "grad_occluder");
  check_translation(near, V3f(0.0f, 1.0f, 0.0f), V3f(0, 1, 0), 0.3f);
}

TEST(Gradients, RotationMatchesFiniteDifferences) {
  GradientScene open(false, "grad_rot");
  check_rotation(open, V3f(0.3f, 1.0f, 0.1f), V3f(0, 1, 0), 0.2f);
  check_rotation(open, V3f(-0.5f, 1.5f, 0.5f), V3f(0.5f, 0.2f, -1).normalized(), 0.2f);
  GradientScene near(true, "grad_rot_occluder");
  check_rotation(near, V3f(0.0f, 1.0f, 0.0f), V3f(0, 1, 0), 0.2f);
}
