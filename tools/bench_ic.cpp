// Speed against error of the irradiance cache and the path tracer on the same
// frames, against one high-spp path-traced reference; and the record
// gathering's ray throughput (packets and single rays) against raw Embree for
// the same rays. One run, one table. Usage:
//   trc_bench_ic SETTINGS [first_frame frames width height reference_spp]
#include "integrators/irradiance_cache.h"
#include "integrators/path.h"
#include "renderer/core/allocator.h"
#include "renderer/core/error.h"
#include "tools/bench_common.h"

using namespace trc;
using namespace trc::bench;

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  if (argc < 2) {
    std::fprintf(stderr,
                 "usage: trc_bench_ic SETTINGS [first_frame frames width height reference_spp]\n");
    return 2;
  }
  int first = argc > 2 ? std::atoi(argv[2]) : 100, count = argc > 3 ? std::atoi(argv[3]) : 3;
  int w = argc > 4 ? std::atoi(argv[4]) : 160, h = argc > 5 ? std::atoi(argv[5]) : 120;
  int ref_spp = argc > 6 ? std::atoi(argv[6]) : 4096;
  try {
    Bench b(argv[1], first, count, w, h);
    ThreadLimit limit(b.job().threads);
    Settings rs = b.base;
    rs.set("/spp", ref_spp, "bench");
    PathIntegrator reference(path_params(rs));
    Run ref = b.run(reference);
    double mean = mean_indirect(ref);

    struct Row {
      std::string name;
      double seconds, rmse, records, record_seconds = 0, record_rays = 0;
    };
    std::vector<Row> rows;
    for (int spp : {4, 16, 64, 256}) {
      Settings s = b.base;
      s.set("/spp", spp, "bench");
      PathIntegrator pt(path_params(s));
      Run r = b.run(pt);
      rows.push_back({"path " + std::to_string(spp) + " spp", r.seconds, rmse_indirect(r, ref), 0});
      std::fprintf(stderr, "  %s\n", rows.back().name.c_str());
    }
    // Each gather hit's further bounces by a path, then by the secondary cache.
    for (const char* bounces : {"path", "cache"})
      for (double a : {0.4, 0.2, 0.1, 0.05}) {
        Settings s = b.base;
        s.set("/ic/a", a, "bench");
        s.set("/ic/further_bounces", bounces, "bench");
        IrradianceCacheIntegrator ic(ic_params(s));
        Run r = b.run(ic);
        char name[48];
        std::snprintf(name, sizeof name, "ic a = %.2f, %s", a, bounces);
        rows.push_back({name, r.seconds, rmse_indirect(r, ref), r.stat("records_created"),
                        r.stat("record_seconds"), r.stat("record_rays")});
        std::fprintf(stderr, "  %s\n", name);
      }
    std::printf(
        "scene %s, frames %d-%d, %dx%d, %d threads; reference: path tracer %d spp (%.1f s/frame)\n",
        b.job().scene.c_str(), first, first + count - 1, w, h,
        b.job().threads ? b.job().threads : ThreadLimit::hardware_threads(), ref_spp, ref.seconds);
    std::printf("mean indirect radiance of the reference: %.5f\n\n", mean);
    std::printf("| %-22s | %9s | %13s | %12s | %9s | %10s | %11s |\n", "integrator", "s/frame",
                "records/frame", "RMSE indir.", "relative", "ms/record", "rays/record");
    std::printf("|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
      std::printf("| %-22s | %9.3f | ", r.name.c_str(), r.seconds);
      if (r.records > 0)
        std::printf("%13.0f | ", r.records);
      else
        std::printf("%13s | ", "");
      std::printf("%12.5f | %8.1f%% | ", r.rmse, 100 * r.rmse / mean);
      if (r.records > 0)  // the record phase's wall time (all threads) per record
        std::printf("%10.3f | %11.0f |\n", 1e3 * r.record_seconds / r.records,
                    r.record_rays / r.records);
      else
        std::printf("%10s | %11s |\n", "", "");
    }

    // Record gathering throughput on one frame: packets, single rays, and the
    // same rays replayed through Embree alone (single rays, same threads).
    FrameContext ctx = b.session().frame(first);
    std::printf("\nrecord gathering, frame %d (a = %.2f):\n\n", first, b.base.get_number("/ic/a"));
    std::printf("| %-32s | %12s | %9s | %9s |\n", "", "rays", "seconds", "Mrays/s");
    std::printf("|---|---|---|---|\n");
    double packet_rate = 0;
    for (bool packets : {true, false}) {
      Settings s = b.base;
      s.set("/ic/packets", packets, "bench");
      IrradianceCacheIntegrator ic(ic_params(s));
      ic.prepare_frame(ctx);
      Film film(w, h);
      FrameStats st;
      ic.render_frame(ctx, film, st, [](double) {});
      Run one;
      one.stats.push_back(st);
      double rays = one.stat("record_rays"), secs = one.stat("record_seconds");
      if (packets) packet_rate = rays / secs;
      std::printf("| %-32s | %12.0f | %9.3f | %9.2f |\n",
                  packets ? "records, 16-wide packets" : "records, single rays", rays, secs,
                  rays / secs * 1e-6);
    }
    std::vector<RecordedRay> recorded;
    b.session().accel().record_rays(&recorded);
    {
      IrradianceCacheIntegrator ic(ic_params(b.base));
      ic.prepare_frame(ctx);  // the G-buffer's primary rays are recorded too: a small share
    }
    b.session().accel().record_rays(nullptr);
    const Accel& accel = b.session().accel();
    const size_t chunk = 4096, chunks = (recorded.size() + chunk - 1) / chunk;
    double t0 = now();
    parallel_for(chunks, [&](size_t c) {
      for (size_t i = c * chunk; i < std::min(recorded.size(), (c + 1) * chunk); ++i) {
        accel.replay(recorded[i]);
      }
    });
    double raw = now() - t0, raw_rate = double(recorded.size()) / raw;
    std::printf("| %-32s | %12zu | %9.3f | %9.2f |\n", "raw Embree, same rays", recorded.size(),
                raw, raw_rate * 1e-6);
    std::printf("\nrecord gathering with packets / raw Embree throughput: %.1f %%\n",
                100 * packet_rate / raw_rate);
    std::printf("irradiance record: %zu bytes (+ its octree slot)\n", sizeof(IrradianceRecord));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trc_bench_ic: %s\n", e.what());
    return 2;
  }
}
