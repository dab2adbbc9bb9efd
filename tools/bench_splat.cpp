// The splat pass alone: the CPU splat, the octree gather and the GPU splat
// (OpenGL through EGL) over the same records and G-buffer, for 1K, 10K and
// 100K irradiance records at 640x480 and 1920x1080, in one run. The G-buffer
// is a floor and a back wall seen by a pinhole camera; records sit on
// visible points with radii that put about 8 records over each pixel (the
// overlap placement gives at a = 0.2-0.3). Each time is the median of up to
// 5 runs after one warm-up (the GPU's shader is compiled at its first draw);
// the GPU's includes uploading records and G-buffer and reading back the
// sums, as a frame pays them. Usage (unattended on any machine with EGL):
//   trc_bench_splat [--quick]
// --quick: 1K and 10K records at 640x480 only.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <random>

#include "cache/gl_splat.h"
#include "cache/interpolation.h"
#include "cache/splat.h"
#include "renderer/core/allocator.h"
#include "renderer/core/parallel.h"
#include "renderer/gpu/gl_context.h"

using namespace trc;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

template <class F>
double median_seconds(const F& f) {
  f();  // warm-up
  std::vector<double> t;
  double start = now();
  while (t.size() < 5 && (t.size() < 1 || now() - start < 3.0)) {
    double t0 = now();
    f();
    t.push_back(now() - t0);
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct Setup {
  Camera cam;
  GBuffer gb;
  std::vector<uint8_t> mask;
};

Setup make_setup(int W, int H) {
  Setup s;
  CameraDesc d;
  d.yfov = 0.9f;
  M44f m;
  m.setTranslation(V3f(0, 0.2f, 2));
  s.cam = Camera(d, m, W, H);
  s.gb.resize(W, H);
  s.mask.assign(s.gb.size(), 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      size_t i = s.gb.index(x, y);
      Ray r = s.cam.generate(float(x) + 0.5f, float(y) + 0.5f);
      float tf = r.d.y < 0 ? (-1 - r.o.y) / r.d.y : INFINITY;
      float tw = r.d.z < 0 ? (-3 - r.o.z) / r.d.z : INFINITY;
      float t = std::min(tf, tw);
      if (!std::isfinite(t)) continue;
      s.gb.p[i] = r.o + r.d * t;
      s.gb.n[i] = tf < tw ? V3f(0, 1, 0) : V3f(0, 0, 1);
      s.mask[i] = 1;
    }
  return s;
}

RecordStore make_records(const Setup& s, int count, float a) {
  RecordStore store(Imath::Box3f(V3f(-20), V3f(20)), a);
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<size_t> visible;
  for (size_t i = 0; i < s.gb.size(); ++i)
    if (s.mask[i]) visible.push_back(i);
  // Visible area ~ floor 6 x 5 + wall 6 x 3: about 8 records over a point.
  float area = 48.f, radius = std::sqrt(8.f * area / (float(count) * 3.14159f));
  for (int k = 0; k < count; ++k) {
    size_t i = visible[size_t(rng()) % visible.size()];
    IrradianceRecord r;
    r.p = s.gb.p[i];
    r.n = s.gb.n[i];
    r.R = radius / a * (0.5f + 0.5f * (u(rng) + 1));
    r.E = Color(1 + 0.5f * u(rng), 1, 1);
    for (int c = 0; c < 3; ++c)
      r.grad_r[c] = V3f(u(rng), u(rng), u(rng)) * 0.1f,
      r.grad_p[c] = V3f(u(rng), u(rng), u(rng)) * 0.1f;
    store.insert_at(uint32_t(k), r);
  }
  return store;
}

}  // namespace

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  bool quick = argc > 1 && std::strcmp(argv[1], "--quick") == 0;
  std::unique_ptr<GlSplat> gpu;
  try {
    gpu = std::make_unique<GlSplat>();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "trc_bench_splat: %s\n", e.what());
    return 1;
  }
  std::printf("GPU renderer: %s\n", gpu->renderer().c_str());
  std::printf("CPU threads:  %d\n\n", ThreadLimit::hardware_threads());
  std::printf(
      "| resolution | records | CPU splat ms | octree ms | GPU splat ms | GPU/CPU splat speed-up | "
      "max rel diff |\n");
  std::printf("|---|---:|---:|---:|---:|---:|---:|\n");
  const float a = 0.3f;
  std::vector<std::pair<int, int>> sizes = {{640, 480}, {1920, 1080}};
  std::vector<int> counts = {1000, 10000, 100000};
  if (quick) sizes = {{640, 480}}, counts = {1000, 10000};
  for (auto [W, H] : sizes) {
    Setup s = make_setup(W, H);
    for (int count : counts) {
      RecordStore store = make_records(s, count, a);
      auto contrib = [&](const IrradianceRecord& r, size_t i) {
        return extrapolate(r, s.gb.p[i], s.gb.n[i]);
      };
      SplatResult cpu, g;
      double t_cpu =
          median_seconds([&] { cpu = splat(store, s.cam, s.gb, s.mask, &contrib, nullptr); });
      std::vector<Color> oct(s.gb.size());
      double t_oct = median_seconds([&] {
        parallel_for(size_t(H), [&](size_t y) {
          std::vector<std::pair<uint32_t, float>> scratch;
          for (int x = 0; x < W; ++x) {
            size_t i = s.gb.index(x, int(y));
            if (s.mask[i]) oct[i] = interpolate(store, s.gb.p[i], s.gb.n[i], scratch).value;
          }
        });
      });
      GlSplat::Options o;
      o.shade = true;
      double t_gpu = median_seconds([&] {
        gpu->load(store, s.cam);
        g = gpu->run(s.gb, s.mask, o);
      });
      double diff = 0;
      for (size_t i = 0; i < s.gb.size(); ++i)
        for (int c = 0; c < 3; ++c)
          diff = std::max(diff, double(std::abs(cpu.value[i][c] - g.value[i][c])) /
                                    std::max(1e-3, double(std::abs(cpu.value[i][c]))));
      std::printf("| %dx%d | %d | %.1f | %.1f | %.1f | %.2f | %.1e |\n", W, H, count, t_cpu * 1e3,
                  t_oct * 1e3, t_gpu * 1e3, t_cpu / t_gpu, diff);
      std::fflush(stdout);
    }
  }
  return 0;
}
