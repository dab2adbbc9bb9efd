// Per-frame irradiance caching (ic) against the temporal cache (trc) on the
// same frames: time, records, memory, RMSE and flicker against a path-traced
// reference; and the E(t+1) estimate's error with and without reprojection
// (the paper's Table 1) over every record of the run. One run, two tables.
//   trc_bench_trc [SETTINGS first frames width height reference_spp a_t delta_max [radiance]]
// With `radiance`, glossy lobes come from radiance records: rc against trc with /trc/radiance.
#include <algorithm>

#include "integrators/irradiance_cache.h"
#include "integrators/path.h"
#include "integrators/temporal_cache.h"
#include "renderer/bench/estimate_error.h"
#include "renderer/core/allocator.h"
#include "renderer/core/error.h"
#include "renderer/film/metrics.h"
#include "tools/bench_common.h"

using namespace trc;
using namespace trc::bench;

namespace {
std::vector<std::vector<Color>> indirect(const Run& r) {
  std::vector<std::vector<Color>> out;
  for (const Film& f : r.films) out.push_back(f.indirect);
  return out;
}
}  // namespace

int main(int argc, char** argv) {
  trc::keep_freed_memory();
  std::string file = argc > 1 ? argv[1] : "scenes/cube_in_a_box/cube_in_a_box.trc.json";
  int first = argc > 2 ? std::atoi(argv[2]) : 0, count = argc > 3 ? std::atoi(argv[3]) : 40;
  int w = argc > 4 ? std::atoi(argv[4]) : 160, h = argc > 5 ? std::atoi(argv[5]) : 120;
  int ref_spp = argc > 6 ? std::atoi(argv[6]) : 1024;
  double a_t = argc > 7 ? std::atof(argv[7]) : 0.05;
  int delta_max = argc > 8 ? std::atoi(argv[8]) : 20;
  // "radiance": glossy lobes from radiance records, per frame (rc) against temporal
  // (/trc/radiance).
  bool radiance = argc > 9 && std::string(argv[9]) == "radiance";
  // "lifespans": interpolated mode with the one-frame estimate at this
  // delta_max (the paper), with re-checks at the same delta_max, and with
  // re-checks under a safety bound of 1000 frames (the interpolated runs'
  // record keeping happens in the record pass, which reports it with each frame).
  bool lifespans = argc > 9 && std::string(argv[9]) == "lifespans";
  try {
    Bench b(file, first, count, w, h);
    ThreadLimit limit(b.job().threads);
    b.base.set("/trc/a_t", a_t, "bench");
    b.base.set("/trc/delta_max", delta_max, "bench");
    b.base.set("/trc/cache_file", "/tmp/trc_bench.trccache", "bench");
    Settings rs = b.base;
    rs.set("/spp", ref_spp, "bench");
    rs.set("/sampler/same_every_frame", true,
           "bench");  // its noise stays out of the flicker metric
    PathIntegrator reference(path_params(rs));
    Run ref = b.run(reference);
    std::fprintf(stderr, "  reference done\n");
    auto ref_ind = indirect(ref);

    struct Row {
      std::string name;
      Run run;
      double total_seconds;
    };
    std::vector<Row> rows;
    {
      IrradianceCacheIntegrator ic(ic_params(b.base, radiance));
      double t0 = now();
      Run r = b.run(ic);
      rows.push_back({radiance ? "rc (per frame)" : "ic (per frame)", std::move(r), now() - t0});
    }
    struct Variant {
      std::string name, mode;
      bool recheck;
      int delta_max;
    };
    std::vector<Variant> variants;
    if (lifespans) {
      std::string dm = std::to_string(delta_max);
      variants = {{"trc, one estimate, delta_max " + dm, "interpolated", false, delta_max},
                  {"trc, re-checks, delta_max " + dm, "interpolated", true, delta_max},
                  {"trc, re-checks, delta_max 1000", "interpolated", true, 1000},
                  // One pass: its frames' stats carry the record keeping's (re-checks included).
                  {"trc extrapolated, re-checks, delta_max 1000", "extrapolated", true, 1000}};
    } else {
      for (const char* mode : {"none", "extrapolated", "interpolated"})
        variants.push_back({std::string("trc ") + mode, mode, true, delta_max});
    }
    for (const Variant& v : variants) {
      Settings s = b.base;
      const char* mode = v.mode.c_str();
      s.set("/trc/gradients", mode, "bench");
      s.set("/trc/radiance", radiance, "bench");
      s.set("/trc/recheck", v.recheck, "bench");
      s.set("/trc/delta_max", v.delta_max, "bench");
      TemporalCacheIntegrator trc(ic_params(s, radiance), trc_params(s, Job::from(s)));
      double t0 = now();
      std::vector<int> frames;
      for (int f = first; f < first + count; ++f) frames.push_back(f);
      trc.begin_sequence(frames,
                         [&](int f) { return b.session().frame(f); });  // the record pass, if any
      Run r = b.run(trc);
      rows.push_back({v.name, std::move(r), now() - t0});
      std::fprintf(stderr, "  %s done\n", v.name.c_str());
    }
    double base_time = rows[0].total_seconds;
    std::printf(
        "scene %s, frames %d-%d, %dx%d, a = %.2f, a_t = %.2f, delta_max = %d; reference: path %d "
        "spp\n\n",
        file.c_str(), first, first + count - 1, w, h, b.base.get_number("/ic/a"), a_t, delta_max,
        ref_spp);
    std::printf(
        "| integrator | total s | speedup | records created/frame | records alive | record MB | "
        "RMSE indirect | flicker |\n");
    std::printf("|---|---|---|---|---|---|---|---|\n");
    for (const Row& r : rows) {
      double rmse = 0;
      for (size_t i = 0; i < r.run.films.size(); ++i)
        rmse += metrics::rmse(r.run.films[i].indirect, ref_ind[i]);
      rmse /= double(r.run.films.size());
      double created =
          r.run.stat("records_created") + std::max(0.0, r.run.stat("records_replaced"));
      std::printf("| %s | %.1f | %.2f | %.0f | %.0f | %.2f | %.5f | %.4f |\n", r.name.c_str(),
                  r.total_seconds, base_time / r.total_seconds, created,
                  r.run.stat("records_alive"), r.run.stat("record_bytes") / 1e6, rmse,
                  metrics::flicker(indirect(r.run), ref_ind));
    }
    if (radiance) {
      std::printf(
          "\n| integrator | radiance records created/frame | radiance records alive | radiance "
          "record MB |\n");
      std::printf("|---|---|---|---|\n");
      for (const Row& r : rows)
        std::printf("| %s | %.0f | %.0f | %.2f |\n", r.name.c_str(),
                    r.run.stat("radiance_records_created") +
                        std::max(0.0, r.run.stat("radiance_records_replaced")),
                    r.run.stat("radiance_records_alive"),
                    r.run.stat("radiance_record_bytes") / 1e6);
    }

    if (lifespans) {  // what the re-checks cost
      std::printf(
          "\n| integrator | re-checks/frame | lives they ended/frame | re-check s/frame | estimate "
          "s/frame | "
          "record s/frame | re-check hits MB |\n|---|---|---|---|---|---|---|\n");
      for (const Row& r : rows)
        std::printf("| %s | %.1f | %.1f | %.4f | %.4f | %.4f | %.2f |\n", r.name.c_str(),
                    r.run.stat("rechecks"), r.run.stat("recheck_ended"),
                    r.run.stat("recheck_seconds"), r.run.stat("estimate_seconds"),
                    // (interpolated mode: the record pass's share of each frame too)
                    r.run.stat("record_seconds") + r.run.stat("record_pass_seconds"),
                    r.run.stat("recheck_hit_bytes") / 1e6);
      return 0;
    }
    // E(t+1): each record of a trc run, estimated by reprojection, against a fresh
    // gather at t+1 on the same samples; "constant" takes E(t+1) = E(t).
    EstimateErrors ee = estimate_errors(b.base, b.session(), first, count);
    std::vector<double>& with = ee.reprojection;
    double est_seconds = ee.estimate_seconds, rec_seconds = ee.record_seconds;
    int estimated = ee.estimated, created = ee.created;
    ErrorSummary sw = summarize(with), so = summarize(ee.constant);
    std::printf(
        "\nE(t+1) estimate, %zu records: error of luminance relative to the true E(t+1)\n\n",
        with.size());
    std::printf("| estimate | min | max | mean | median |\n|---|---|---|---|---|\n");
    std::printf("| reprojection | %.2f %% | %.2f %% | %.2f %% | %.2f %% |\n", 100 * sw.min,
                100 * sw.max, 100 * sw.mean, 100 * sw.median);
    std::printf("| none (constant) | %.2f %% | %.2f %% | %.2f %% | %.2f %% |\n", 100 * so.min,
                100 * so.max, 100 * so.mean, 100 * so.median);
    std::printf(
        "\nreprojection: %.2f ms a record (%d estimates, one thread) against %.2f ms for the "
        "record's own "
        "gather (one thread): %.1f %% of a record's cost; records (placement, gathers, estimates, "
        "all "
        "threads): %.2f ms a record created (%d)\n",
        1e3 * est_seconds / std::max(1, estimated), estimated,
        1e3 * ee.gather_seconds / std::max(1, estimated),
        100 * est_seconds / std::max(1e-9, ee.gather_seconds),
        1e3 * rec_seconds / std::max(1, created), created);
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trc_bench_trc: %s\n", e.what());
    return 2;
  }
}
