// Path tracer throughput against raw Embree throughput for the same rays.
// Renders one frame with the path tracer while recording every ray it traces,
// then traces the recorded rays again with nothing but Embree calls, on the
// same threads. Prints one table. Usage: trc_bench_path SETTINGS [frame] [spp]
#include <chrono>
#include <cstdio>

#include "integrators/path.h"
#include "integrators/registry.h"
#include "renderer/core/allocator.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;

namespace {
double seconds_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}
}  // namespace

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  if (argc < 2) {
    std::fprintf(stderr, "usage: trc_bench_path SETTINGS [frame] [spp]\n");
    return 2;
  }
  try {
    Settings settings = Settings::load(all_settings(), argv[1]);
    settings.set("/output/preview", false, "bench");
    int frame = argc > 2 ? std::atoi(argv[2]) : settings.get_int("/frames/start");
    if (argc > 3) settings.set("/spp", std::atoi(argv[3]), "bench");
    Job job = Job::from(settings);
    Scene scene = load_scene(job);
    PathIntegrator pt(path_params(settings));
    Session session(scene, job, settings);
    ThreadLimit limit(job.threads);
    FrameContext ctx = session.frame(frame);

    // 1. The path tracer as it runs in production (best of 3).
    double pt_best = 1e30;
    uint64_t pt_rays = 0;
    for (int rep = 0; rep < 3; ++rep) {
      FrameStats stats;
      auto t0 = std::chrono::steady_clock::now();
      session.render(pt, ctx, stats);
      pt_best = std::min(pt_best, seconds_since(t0));
      pt_rays = stats.rays;
    }
    // 2. Record its rays, 3. trace them with Embree alone, in parallel chunks.
    std::vector<RecordedRay> rays;
    rays.reserve(pt_rays + 1024);
    session.accel().record_rays(&rays);
    FrameStats stats;
    session.render(pt, ctx, stats);
    session.accel().record_rays(nullptr);
    const Accel& accel = session.accel();
    const size_t chunk = 4096, chunks = (rays.size() + chunk - 1) / chunk;
    double raw_best = 1e30;
    for (int rep = 0; rep < 3; ++rep) {
      std::atomic<uint64_t> hits{0};
      auto t0 = std::chrono::steady_clock::now();
      parallel_for(chunks, [&](size_t c) {
        uint64_t h = 0;
        for (size_t i = c * chunk; i < std::min(rays.size(), (c + 1) * chunk); ++i)
          h += accel.replay(rays[i]);
        hits += h;
      });
      raw_best = std::min(raw_best, seconds_since(t0));
    }
    double pt_rate = double(pt_rays) / pt_best, raw_rate = double(rays.size()) / raw_best;
    std::printf("scene %s, frame %d, %dx%d, %d spp, %d threads\n", job.scene.c_str(), frame,
                job.width, job.height, pt.spp(),
                job.threads ? job.threads : ThreadLimit::hardware_threads());
    std::printf("%-28s %12s %10s %12s\n", "", "rays", "seconds", "Mrays/s");
    std::printf("%-28s %12llu %10.3f %12.2f\n", "path tracer (end to end)",
                (unsigned long long)pt_rays, pt_best, pt_rate * 1e-6);
    std::printf("%-28s %12zu %10.3f %12.2f\n", "raw Embree (same rays)", rays.size(), raw_best,
                raw_rate * 1e-6);
    std::printf("path tracer / raw throughput: %.1f %%  (time outside Embree: %.1f %%)\n",
                100 * pt_rate / raw_rate, 100 * (1 - pt_rate / raw_rate));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trc_bench_path: %s\n", e.what());
    return 2;
  }
}
