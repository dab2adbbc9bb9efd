// The GPU splat (OpenGL 4.5 through EGL; Mesa's llvmpipe in CI) against the
// CPU splat on the same records and G-buffer: weights and values within float
// tolerance, identical coverage counts and strongest records, for irradiance
// and radiance records, at the pixel centres and on a strip of camera
// samples, with records behind the camera and records larger than the
// screen. Skipped only where EGL gives no context, and failed then under
// CI=true.
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

#include "cache/gl_splat.h"
#include "cache/hsh.h"
#include "cache/radiance_interpolation.h"
#include "cache/splat.h"
#include "gltf_builder.h"
#include "integrators/registry.h"
#include "renderer/gpu/gl.h"
#include "test_job.h"

using namespace trc;

namespace {

// The GPU splat, or null after skipping (failing under CI=true).
std::unique_ptr<GlSplat> gpu_or_skip(std::string& why) {
  try {
    return std::make_unique<GlSplat>();
  } catch (const gpu::Unavailable& e) {
    why = e.what();
    return nullptr;
  }
}
#define GPU_OR_SKIP(var)                                                                     \
  std::string why_##var;                                                                     \
  std::unique_ptr<GlSplat> var = gpu_or_skip(why_##var);                                     \
  if (!var) {                                                                                \
    const char* ci = std::getenv("CI");                                                      \
    if (ci && std::string(ci) == "true") FAIL() << "no GPU context under CI: " << why_##var; \
    GTEST_SKIP() << "no EGL context here: " << why_##var;                                    \
  }

constexpr int kW = 64, kH = 48;

Camera test_camera() {
  CameraDesc d;
  d.yfov = 0.9f;
  M44f m;  // at (0, 0.2, 2), looking down -Z
  m.setTranslation(V3f(0, 0.2f, 2));
  return Camera(d, m, kW, kH);
}

// The visible points of a floor (y = -1) and a back wall (z = -3), through
// jittered camera samples; normals tilted a little, a mask with holes.
void make_gbuffer(const Camera& cam, int spp, int y0, int rows, GBuffer& gb,
                  std::vector<uint8_t>& mask, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(0, 1);
  gb.resize(kW, rows, spp, y0);
  mask.assign(gb.size(), 0);
  for (int y = y0; y < y0 + rows; ++y)
    for (int x = 0; x < kW; ++x)
      for (int s = 0; s < spp; ++s) {
        size_t i = gb.index(x, y, s);
        float jx = spp > 1 ? u(rng) : 0.5f, jy = spp > 1 ? u(rng) : 0.5f;
        Ray r = cam.generate(float(x) + jx, float(y) + jy);
        float tf = r.d.y < 0 ? (-1 - r.o.y) / r.d.y : INFINITY;
        float tw = r.d.z < 0 ? (-3 - r.o.z) / r.d.z : INFINITY;
        float t = std::min(tf, tw);
        if (!std::isfinite(t)) continue;
        gb.p[i] = r.o + r.d * t;
        V3f n = tf < tw ? V3f(0, 1, 0) : V3f(0, 0, 1);
        n += V3f(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f) * 0.3f;
        gb.n[i] = n.normalized();
        mask[i] = (i % 7) != 3;
      }
}

// Random records on those surfaces, and some awkward ones: behind the camera
// (their box reaches behind it: the whole screen), larger than the screen,
// and a dead slot.
template <class Rec, class Fill>
void make_records(BasicRecordStore<Rec>& store, std::mt19937& rng, const Fill& fill) {
  std::uniform_real_distribution<float> u(0, 1);
  for (int k = 0; k < 300; ++k) {
    Rec r;
    bool floor = k % 2 == 0;
    r.p = floor ? V3f(u(rng) * 6 - 3, -1, u(rng) * 4 - 3.5f)
                : V3f(u(rng) * 6 - 3, u(rng) * 3 - 1, -3);
    r.n = floor ? V3f(0, 1, 0) : V3f(0, 0, 1);
    r.n = (r.n + V3f(u(rng) - 0.5f, u(rng) - 0.5f, u(rng) - 0.5f) * 0.2f).normalized();
    r.R = 0.2f + u(rng) * 1.5f;
    if (k % 50 == 7) r.p = V3f(u(rng) - 0.5f, -1, 0.8f), r.n = V3f(0, 1, 0), r.R = 5;  // behind
    if (k % 50 == 11) r.R = 40;  // larger than the screen
    fill(r);
    store.insert_at(uint32_t(k), r);  // no neighbour clamping: the radii stay as made
  }
  store.remove(5);
}

// Relative difference, scaled by the larger magnitude (with a floor for values near 0).
float rel(float a, float b, float floor) {
  return std::abs(a - b) / std::max({std::abs(a), std::abs(b), floor});
}

}  // namespace

TEST(GlSplat, ShaderCompileErrorIsAClearError) {
  GPU_OR_SKIP(splat);
  std::unique_ptr<gpu::Context> ctx = gpu::Context::create();
  gpu::Context::Scope scope(*ctx);
  try {
    gpu::Program p("a broken shader", "#version 450 core\nvoid main() { gl_Position = vec4(0); }\n",
                   "#version 450 core\nout vec4 c;\nvoid main() { c = undefined_name; }\n");
    FAIL() << "a broken shader compiled";
  } catch (const gpu::GlError& e) {
    std::string m = e.what();
    EXPECT_NE(m.find("a broken shader: the fragment shader does not compile"), std::string::npos)
        << m;
    EXPECT_NE(m.find("undefined_name"), std::string::npos) << "the driver's log: " << m;
  }
}

TEST(GlSplat, ReportsItsRenderer) {
  GPU_OR_SKIP(splat);
  EXPECT_FALSE(splat->renderer().empty());
  EXPECT_NE(splat->renderer().find("OpenGL 4."), std::string::npos) << splat->renderer();
  EXPECT_EQ(gpu::describe().rfind("yes: ", 0), 0u) << gpu::describe();
}

// spp 1 over the whole screen (placement's G-buffer), and a strip of 4
// samples per pixel (shading's); weights, values, coverage, strongest.
TEST(GlSplat, IrradianceMatchesTheCpuSplat) {
  GPU_OR_SKIP(gpu);
  Camera cam = test_camera();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1, 1);
  RecordStore store(Imath::Box3f(V3f(-50), V3f(50)), 0.4f);
  make_records(store, rng, [&](IrradianceRecord& r) {
    r.E = Color(2 + u(rng), 1 + u(rng) * 0.5f, 0.5f + u(rng) * 0.2f);
    for (int c = 0; c < 3; ++c) {
      r.grad_r[c] = V3f(u(rng), u(rng), u(rng)) * 0.5f;
      r.grad_p[c] = V3f(u(rng), u(rng), u(rng)) * 0.5f;
    }
  });
  struct Case {
    int spp, y0, rows;
  } cases[] = {{1, 0, kH}, {4, 16, 16}, {3, 40, 8}};
  gpu->load(store, cam);
  uint32_t behind = 0, large = 0;
  for (const Case& cs : cases) {
    SCOPED_TRACE("spp " + std::to_string(cs.spp) + " rows " + std::to_string(cs.y0));
    GBuffer gb;
    std::vector<uint8_t> mask;
    make_gbuffer(cam, cs.spp, cs.y0, cs.rows, gb, mask, rng);
    auto contrib = [&](const IrradianceRecord& r, size_t i) {
      return extrapolate(r, gb.p[i], gb.n[i]);
    };
    std::vector<uint32_t> cov_cpu, cov_gpu;
    SplatResult cpu = splat(store, cam, gb, mask, &contrib, &cov_cpu);
    GlSplat::Options o;
    o.shade = true, o.strongest = true, o.coverage = &cov_gpu;
    SplatResult g = gpu->run(gb, mask, o);
    // Float tolerance: the shader sums the same terms in the same order (blending
    // is in primitive order), so differences are the rounding of sqrt, divide and
    // dot products (a few ulp each, ~1e-7) carried through ~10 terms.
    // On llvmpipe (IEEE division and square root) the weights are the same
    // bits: the same terms summed in the same order.
    if (gpu->software()) {
      EXPECT_EQ(cpu.weight, g.weight);
    }
    size_t covered = 0;
    for (size_t i = 0; i < gb.size(); ++i) {
      ASSERT_LE(rel(cpu.weight[i], g.weight[i], 1e-20f), 1e-5f) << "point " << i;
      for (int c = 0; c < 3; ++c)
        ASSERT_LE(rel(cpu.value[i][c], g.value[i][c], 1e-3f), 1e-5f) << "point " << i;
      ASSERT_EQ(cpu.strongest[i], g.strongest[i]) << "point " << i;
      covered += cpu.weight[i] > 0;
    }
    EXPECT_GT(covered, gb.size() / 2);
    ASSERT_EQ(cov_cpu, cov_gpu);
    behind += cov_gpu[7] + cov_gpu[57];
    large += cov_gpu[11] + cov_gpu[61];
    EXPECT_EQ(cov_gpu[5], 0u);  // the dead slot
  }
  // The awkward records were splatted: behind the camera, larger than the screen.
  int x0, y0, x1, y1;
  ASSERT_TRUE(splat_bounds(cam, store[7].p, store.accuracy() * store[7].R, x0, y0, x1, y1));
  EXPECT_EQ(x1 - x0, kW);  // its box reaches behind the camera: the whole screen
  EXPECT_GT(behind, 0u);
  EXPECT_GT(large, 0u);
  // Weights only (placement's coverage) agree too.
  GBuffer gb;
  std::vector<uint8_t> mask;
  make_gbuffer(cam, 1, 0, kH, gb, mask, rng);
  std::vector<float> w = splat_weights(store, cam, gb, mask);
  SplatResult g = gpu->run(gb, mask, GlSplat::Options{});
  for (size_t i = 0; i < gb.size(); ++i) ASSERT_LE(rel(w[i], g.weight[i], 1e-20f), 1e-5f);
  EXPECT_TRUE(g.value.empty());
}

// A driver with small storage blocks and a narrow framebuffer: records in
// several batches, the G-buffer in row chunks, samples in groups; the same
// bits as in one piece (blending order is unchanged), on the whole screen
// and on a strip, for both record kinds.
TEST(GlSplat, BatchesRowChunksAndSampleGroupsGiveTheSameBits) {
  GPU_OR_SKIP(gpu);
  Camera cam = test_camera();
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-1, 1);
  RecordStore store(Imath::Box3f(V3f(-50), V3f(50)), 0.4f);
  make_records(store, rng, [&](IrradianceRecord& r) {
    r.E = Color(1 + u(rng) * 0.5f);
    for (int c = 0; c < 3; ++c)
      r.grad_r[c] = V3f(0), r.grad_p[c] = V3f(u(rng), u(rng), u(rng)) * 0.3f;
  });
  const int order = 3, K = hsh::count(order);
  RadianceStore rstore(Imath::Box3f(V3f(-50), V3f(50)), 0.5f);
  make_records(rstore, rng, [&](RadianceRecord& r) {
    r.t = Frame(r.n).t;
    r.order = order;
    r.lambda.assign(size_t(K), Color(0.5f));
    r.grad.resize(size_t(K) * 3);
    for (V3f& g : r.grad) g = V3f(u(rng), u(rng), u(rng)) * 0.1f;
  });
  struct Case {
    int spp, y0, rows;
  } cases[] = {{2, 0, kH}, {3, 16, 24}};
  for (const Case& cs : cases) {
    SCOPED_TRACE("spp " + std::to_string(cs.spp) + " rows from " + std::to_string(cs.y0));
    GBuffer gb;
    std::vector<uint8_t> mask;
    make_gbuffer(cam, cs.spp, cs.y0, cs.rows, gb, mask, rng);
    std::vector<float> F(gb.size() * size_t(K));
    for (float& f : F) f = u(rng);
    for (bool radiance : {false, true}) {
      GlSplat::Options o;
      o.radiance = radiance, o.shade = true, o.strongest = !radiance;
      o.F = radiance ? F.data() : nullptr;
      auto run = [&](size_t storage, int width, std::vector<uint32_t>& cov) {
        gpu->limit(storage, width);
        if (radiance)
          gpu->load(rstore, cam);
        else
          gpu->load(store, cam);
        o.coverage = &cov;
        SplatResult r = gpu->run(gb, mask, o);
        gpu->limit(0);
        return r;
      };
      std::vector<uint32_t> cov_whole, cov_split;
      SplatResult whole = run(0, 0, cov_whole);
      // 5 rows of 64 x spp points of 24 bytes (radiance: K floats) per chunk,
      // records in batches of tens, 2 samples per pass (spp 3: groups of 2 and 1).
      size_t row_bytes = size_t(64 * cs.spp) * (radiance ? size_t(K) * 4 : 24);
      SplatResult split = run(5 * row_bytes, 2 * kW, cov_split);
      EXPECT_EQ(whole.weight, split.weight);
      EXPECT_EQ(whole.strongest, split.strongest);
      EXPECT_EQ(cov_whole, cov_split);
      for (size_t i = 0; i < gb.size(); ++i) ASSERT_EQ(whole.value[i], split.value[i]) << i;
      // And against the CPU splat, as the other tests do.
      std::vector<uint32_t> cov_cpu;
      SplatResult cpu;
      if (radiance) {
        auto contrib = [&](const RadianceRecord& r, size_t i) {
          return glossy_contribution(r, gb.p[i], Frame(gb.n[i]), &F[i * size_t(K)]);
        };
        cpu = splat(rstore, cam, gb, mask, &contrib, &cov_cpu);
      } else {
        auto contrib = [&](const IrradianceRecord& r, size_t i) {
          return extrapolate(r, gb.p[i], gb.n[i]);
        };
        cpu = splat(store, cam, gb, mask, &contrib, &cov_cpu);
        EXPECT_EQ(cpu.strongest, split.strongest);
      }
      EXPECT_EQ(cov_cpu, cov_split);
      for (size_t i = 0; i < gb.size(); ++i)
        for (int c = 0; c < 3; ++c)
          ASSERT_LE(rel(cpu.value[i][c], split.value[i][c], 1.f), 1e-5f) << "point " << i;
    }
  }
}

// The context is current only inside each call: a second thread (a farm
// worker, a TBB thread) can use the splat after the first, with the same bits.
TEST(GlSplat, UsableFromAnotherThread) {
  GPU_OR_SKIP(gpu);
  Camera cam = test_camera();
  std::mt19937 rng(5);
  RecordStore store(Imath::Box3f(V3f(-50), V3f(50)), 0.4f);
  make_records(store, rng, [&](IrradianceRecord& r) {
    r.E = Color(1);
    for (int c = 0; c < 3; ++c) r.grad_r[c] = r.grad_p[c] = V3f(0);
  });
  GBuffer gb;
  std::vector<uint8_t> mask;
  make_gbuffer(cam, 1, 0, kH, gb, mask, rng);
  GlSplat::Options o;
  o.shade = true;
  gpu->load(store, cam);
  SplatResult here = gpu->run(gb, mask, o), there;
  std::thread t([&] {
    gpu->load(store, cam);
    there = gpu->run(gb, mask, o);
  });
  t.join();
  EXPECT_EQ(here.weight, there.weight);
  SplatResult back = gpu->run(gb, mask, o);  // and back on this one
  EXPECT_EQ(here.weight, back.weight);
}

TEST(GlSplat, RadianceMatchesTheCpuSplat) {
  GPU_OR_SKIP(gpu);
  Camera cam = test_camera();
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-1, 1);
  const int order = 4, K = hsh::count(order);
  RadianceStore store(Imath::Box3f(V3f(-50), V3f(50)), 0.5f);
  make_records(store, rng, [&](RadianceRecord& r) {
    r.t = Frame(r.n).t;
    r.order = order;
    r.lambda.resize(size_t(K));
    r.grad.resize(size_t(K) * 3);
    for (int k = 0; k < K; ++k) {
      r.lambda[size_t(k)] = Color(1 + u(rng), 0.5f + u(rng) * 0.3f, u(rng) * 0.2f) / float(1 + k);
      for (int c = 0; c < 3; ++c)
        r.grad[size_t(k) * 3 + size_t(c)] = V3f(u(rng), u(rng), u(rng)) * 0.1f;
    }
  });
  gpu->load(store, cam);
  for (int spp : {1, 2}) {
    GBuffer gb;
    std::vector<uint8_t> mask;
    make_gbuffer(cam, spp, 24, 24, gb, mask, rng);
    std::vector<float> F(gb.size() * size_t(K));
    for (float& f : F) f = u(rng);
    auto contrib = [&](const RadianceRecord& r, size_t i) {
      return glossy_contribution(r, gb.p[i], Frame(gb.n[i]), &F[i * size_t(K)]);
    };
    std::vector<uint32_t> cov_cpu, cov_gpu;
    SplatResult cpu = splat(store, cam, gb, mask, &contrib, &cov_cpu);
    GlSplat::Options o;
    o.radiance = true, o.shade = true, o.F = F.data(), o.coverage = &cov_gpu;
    SplatResult g = gpu->run(gb, mask, o);
    if (gpu->software()) {
      EXPECT_EQ(cpu.weight, g.weight);
    }
    // The glossy value is a signed sum of K = 16 products per record, with
    // cos/sin of the rotation angle (llvmpipe's and the CPU's differ by ~1e-7):
    // the tolerance is relative to the size of the terms (~1), not of a sum
    // that may cancel to near 0.
    for (size_t i = 0; i < gb.size(); ++i) {
      ASSERT_LE(rel(cpu.weight[i], g.weight[i], 1e-20f), 1e-5f) << "point " << i;
      for (int c = 0; c < 3; ++c)
        ASSERT_LE(rel(cpu.value[i][c], g.value[i][c], 1.f), 1e-5f) << "point " << i << " c " << c;
    }
    ASSERT_EQ(cov_cpu, cov_gpu);
    EXPECT_GT(cov_gpu[7] + cov_gpu[57], 0u);
  }
}

namespace {

const std::string kCube =
    std::string(TRC_SOURCE_DIR) + "/scenes/cube_in_a_box/cube_in_a_box.trc.json";
const std::string kGlossy = std::string(TRC_SOURCE_DIR) + "/scenes/glossy_box/glossy_box.trc.json";

using Sets = std::vector<std::pair<std::string, trc::Json>>;

// Frames of `file` with the CPU splat and with the GPU splat: the same
// records (placement reads the coverage, so one flipped test would change
// them), and pixels within float rounding.
void expect_gpu_matches_cpu(const std::string& file, Sets sets) {
  sets.push_back({"/ic/gather", "splat"});
  test::TestJob cpu(file, sets);
  sets.back().second = "gpu";
  test::TestJob gpu(file, sets);
  FrameStats st;
  gpu.render(&st);
  EXPECT_GT(test::stat(st, "gpu_splats"), 0);  // the GPU gathered (not a CPU fallback)
  auto a = create_integrator(cpu.settings), b = create_integrator(gpu.settings);
  std::vector<Film> fa = cpu.render_all(*a), fb = gpu.render_all(*b);
  ASSERT_EQ(fa.size(), fb.size());
  for (size_t f = 0; f < fa.size(); ++f) {
    SCOPED_TRACE("frame " + std::to_string(f));
    double lit = 0;
    for (size_t i = 0; i < fa[f].pixel_count(); ++i) {
      for (int c = 0; c < 3; ++c) {
        // Relative to the pixel (1e-5 per splat, a few splats deep) with an absolute floor.
        float x = fa[f].beauty[i][c], y = fb[f].beauty[i][c];
        ASSERT_LE(std::abs(x - y), 1e-4f * std::max(std::abs(x), 1e-2f)) << "pixel " << i;
        float u = fa[f].indirect[i][c], v = fb[f].indirect[i][c];
        ASSERT_LE(std::abs(u - v), 1e-4f * std::max(std::abs(u), 1e-2f)) << "pixel " << i;
      }
      lit += fa[f].indirect[i][0];
    }
    EXPECT_GT(lit, 0.0);  // the cache was used
  }
}

}  // namespace

TEST(GlSplat, IcFrameMatchesTheCpuSplat) {
  GPU_OR_SKIP(probe);
  expect_gpu_matches_cpu(kCube, {{"/integrator", "ic"},
                                 {"/resolution", Json::array({64, 48})},
                                 {"/spp", 4},
                                 {"/ic/hemisphere_m", 16},
                                 {"/ic/hemisphere_n", 16},
                                 {"/frames/start", 60},
                                 {"/frames/end", 60}});
}

TEST(GlSplat, RcFrameMatchesTheCpuSplat) {
  GPU_OR_SKIP(probe);
  expect_gpu_matches_cpu(kGlossy, {{"/integrator", "rc"},
                                   {"/resolution", Json::array({64, 48})},
                                   {"/spp", 2},
                                   {"/ic/hemisphere_m", 16},
                                   {"/ic/hemisphere_n", 16},
                                   {"/frames/start", 40},
                                   {"/frames/end", 40}});
}

// The temporal cache over frames: records carried, re-checked and deleted by
// the coverage the GPU counts, with radiance records on the glossy box.
TEST(GlSplat, TrcFramesMatchTheCpuSplat) {
  GPU_OR_SKIP(probe);
  expect_gpu_matches_cpu(kCube, {{"/integrator", "trc"},
                                 {"/resolution", Json::array({48, 36})},
                                 {"/spp", 2},
                                 {"/ic/hemisphere_m", 12},
                                 {"/ic/hemisphere_n", 12},
                                 {"/frames/start", 10},
                                 {"/frames/end", 13}});
  expect_gpu_matches_cpu(kGlossy, {{"/integrator", "trc"},
                                   {"/trc/radiance", true},
                                   {"/resolution", Json::array({48, 36})},
                                   {"/spp", 2},
                                   {"/ic/hemisphere_m", 12},
                                   {"/ic/hemisphere_n", 12},
                                   {"/frames/start", 40},
                                   {"/frames/end", 42}});
}

// Where EGL has no driver (libglvnd told to load none), --gather gpu fails
// at once with an error naming what is missing, before any frame; `trc info`
// says the same; the CPU gathers still render.
TEST(GlSplat, NoEglIsAClearErrorAndTheCpuGathersStillWork) {
  std::string dir = test::temp_dir("gl_splat_no_egl");
  std::string env = "__EGL_VENDOR_LIBRARY_FILENAMES=" + dir + "/none.json ";
  std::string render = std::string(TRC_BINARY) + " render " + kCube +
                       " --integrator ic --frames 5 --resolution 16x12 --spp 1"
                       " --set /ic/hemisphere_m=8 --set /ic/hemisphere_n=8 --no-preview --output " +
                       dir + "/f.####.exr";
  int rc = std::system((env + render + " --gather gpu > " + dir + "/log 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 1);
  std::ifstream in(dir + "/log");
  std::string log((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(log.find("/ic/gather = \"gpu\": no headless OpenGL 4.5 context through EGL"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find("libegl-mesa0"), std::string::npos) << log;
  EXPECT_FALSE(std::ifstream(dir + "/f.0005.exr").good());
  rc = std::system((env + std::string(TRC_BINARY) + " info > " + dir + "/info 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  std::ifstream info(dir + "/info");
  std::string text((std::istreambuf_iterator<char>(info)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("gpu         no: no headless OpenGL"), std::string::npos) << text;
  rc = std::system((env + render + " --gather splat > /dev/null 2>&1").c_str());
  EXPECT_EQ(WEXITSTATUS(rc), 0);
  EXPECT_TRUE(std::ifstream(dir + "/f.0005.exr").good());
}
