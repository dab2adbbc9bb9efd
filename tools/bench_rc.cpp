// Radiance caching's glossy indirect light against the path tracer's, on the
// glossy back wall of glossy_box: time and RMSE for several band counts n and
// accuracies a, and the path tracer at several spp, against one high-spp
// reference. One run, one table. Usage:
//   trc_bench_rc [SETTINGS first_frame frames width height reference_spp]
#include "integrators/irradiance_cache.h"
#include "integrators/path.h"
#include "renderer/core/allocator.h"
#include "renderer/core/error.h"
#include "tools/bench_common.h"

using namespace trc;
using namespace trc::bench;

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  std::string file = argc > 1 ? argv[1] : "scenes/glossy_box/glossy_box.trc.json";
  int first = argc > 2 ? std::atoi(argv[2]) : 100, count = argc > 3 ? std::atoi(argv[3]) : 2;
  int w = argc > 4 ? std::atoi(argv[4]) : 160, h = argc > 5 ? std::atoi(argv[5]) : 120;
  int ref_spp = argc > 6 ? std::atoi(argv[6]) : 4096;
  try {
    Bench b(file, first, count, w, h);
    ThreadLimit limit(b.job().threads);
    Settings rs = b.base;
    rs.set("/spp", ref_spp, "bench");
    PathIntegrator reference(path_params(rs));
    Run ref = b.run(reference);
    // The glossy wall's interior: its albedo (kd + ks = 0.65) in the reference, with 3x3
    // neighbours.
    const Film& r0 = ref.films[0];
    std::vector<char> wall(r0.pixel_count(), 0);
    for (int y = 1; y + 1 < r0.height; ++y)
      for (int x = 1; x + 1 < r0.width; ++x) {
        bool ok = true;
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx)
            ok = ok && std::abs(r0.albedo[r0.index(x + dx, y + dy)].x - 0.65f) < 1e-3f;
        wall[r0.index(x, y)] = ok;
      }
    double mean = mean_indirect(ref, wall);
    struct Row {
      std::string name;
      double seconds, rmse, records, bytes;
    };
    std::vector<Row> rows;
    for (int spp : {4, 16, 64, 256, 1024}) {
      Settings s = b.base;
      s.set("/spp", spp, "bench");
      PathIntegrator pt(path_params(s));
      Run r = b.run(pt);
      rows.push_back(
          {"path " + std::to_string(spp) + " spp", r.seconds, rmse_indirect(r, ref, wall), 0, 0});
      std::fprintf(stderr, "  %s\n", rows.back().name.c_str());
    }
    for (int bands : {3, 4, 6})
      for (double a : {0.3, 0.15}) {
        Settings s = b.base;
        s.set("/rc/bands", bands, "bench");
        s.set("/rc/a", a, "bench");
        IrradianceCacheIntegrator rc(ic_params(s, true));
        Run r = b.run(rc);
        char name[48];
        std::snprintf(name, sizeof name, "rc n = %d, a = %.2f", bands, a);
        double n_rec = r.stat("radiance_records_alive");
        rows.push_back({name, r.seconds, rmse_indirect(r, ref, wall), n_rec,
                        n_rec > 0 ? r.stat("radiance_record_bytes") / n_rec : 0});
        std::fprintf(stderr, "  %s\n", name);
      }
    {
      IrradianceCacheIntegrator ic(
          ic_params(b.base, false));  // glossy lobe traced, 1 sample per pixel sample
      Run r = b.run(ic);
      rows.push_back({"ic (lobe traced)", r.seconds, rmse_indirect(r, ref, wall), 0, 0});
    }
    std::printf("scene %s, frames %d-%d, %dx%d; reference: path tracer %d spp (%.1f s/frame)\n",
                file.c_str(), first, first + count - 1, w, h, ref_spp, ref.seconds);
    std::printf("glossy wall: %d pixels, mean indirect radiance %.5f\n\n",
                int(std::count(wall.begin(), wall.end(), 1)), mean);
    std::printf("| %-22s | %9s | %12s | %10s | %14s | %12s |\n", "integrator", "s/frame",
                "RMSE glossy", "relative", "radiance recs", "bytes/record");
    std::printf("|---|---|---|---|---|---|\n");
    for (const Row& r : rows)
      std::printf("| %-22s | %9.3f | %12.5f | %9.1f%% | %14.0f | %12.0f |\n", r.name.c_str(),
                  r.seconds, r.rmse, 100 * r.rmse / mean, r.records, r.bytes);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trc_bench_rc: %s\n", e.what());
    return 2;
  }
}
