// Speed against error of the irradiance cache and the path tracer on the same
// frames, against one high-spp path-traced reference; and the record
// gathering's ray throughput (packets and single rays) against raw Embree for
// the same rays. One run, one table. Usage:
//   trc_bench_ic SETTINGS [first_frame frames width height reference_spp]
#include <chrono>
#include <cmath>
#include <cstdio>

#include "integrators/irradiance_cache.h"
#include "integrators/path.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/parallel.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

using namespace trc;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Errors {
  double indirect = 0, beauty = 0;
};

Errors rmse(const Film& f, const Film& r) {
  Errors e;
  for (size_t i = 0; i < f.pixel_count(); ++i)
    for (int c = 0; c < 3; ++c) {
      e.indirect += std::pow(double(f.indirect[i][c]) - r.indirect[i][c], 2);
      e.beauty += std::pow(double(f.beauty[i][c]) - r.beauty[i][c], 2);
    }
  double n = 3.0 * double(f.pixel_count());
  e.indirect = std::sqrt(e.indirect / n);
  e.beauty = std::sqrt(e.beauty / n);
  return e;
}

struct Row {
  std::string name;
  double seconds = 0;  // per frame
  Errors err;
  double records = 0;  // per frame
};

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: trc_bench_ic SETTINGS [first_frame frames width height reference_spp]\n");
    return 2;
  }
  try {
    Settings base = Settings::load(all_settings(), argv[1]);
    int first = argc > 2 ? std::atoi(argv[2]) : 100;
    int count = argc > 3 ? std::atoi(argv[3]) : 3;
    int w = argc > 4 ? std::atoi(argv[4]) : 160, h = argc > 5 ? std::atoi(argv[5]) : 120;
    int ref_spp = argc > 6 ? std::atoi(argv[6]) : 4096;
    base.set("/resolution", Json::array({w, h}), "bench");
    base.set("/frames/start", first, "bench");
    base.set("/frames/end", first + count - 1, "bench");
    Job job = Job::from(base);
    Scene scene = load_gltf(job.scene);
    Session session(scene, job, base);
    ThreadLimit limit(job.threads);

    auto run = [&](Integrator& in, std::vector<Film>* films, double& seconds, double& records) {
      seconds = records = 0;
      for (int f = first; f < first + count; ++f) {
        FrameContext ctx = session.frame(f);
        FrameStats st;
        double t0 = now();
        Film film = session.render(in, ctx, st);
        seconds += now() - t0;
        for (auto& [k, v] : st.numbers)
          if (k == "records_created") records += v;
        if (films) films->push_back(std::move(film));
      }
      seconds /= count;
      records /= count;
    };

    Settings rs = base;
    rs.set("/path/spp", ref_spp, "bench");
    PathIntegrator reference(path_params(rs));
    std::vector<Film> ref;
    double ref_seconds, unused;
    run(reference, &ref, ref_seconds, unused);
    double ref_mean = 0;
    for (const Film& f : ref)
      for (const Color& c : f.indirect) ref_mean += (c.x + c.y + c.z) / 3;
    ref_mean /= double(count) * double(ref[0].pixel_count());

    std::vector<Row> rows;
    auto measure = [&](const std::string& name, Integrator& in) {
      Row row;
      row.name = name;
      std::vector<Film> films;
      run(in, &films, row.seconds, row.records);
      for (size_t i = 0; i < films.size(); ++i) {
        Errors e = rmse(films[i], ref[i]);
        row.err.indirect += e.indirect / count;
        row.err.beauty += e.beauty / count;
      }
      rows.push_back(row);
      std::fprintf(stderr, "  %s done\n", name.c_str());
    };
    for (int spp : {4, 16, 64, 256}) {
      Settings s = base;
      s.set("/path/spp", spp, "bench");
      PathIntegrator pt(path_params(s));
      measure("path " + std::to_string(spp) + " spp", pt);
    }
    for (double a : {0.4, 0.2, 0.1, 0.05}) {
      Settings s = base;
      s.set("/ic/a", a, "bench");
      IrradianceCacheIntegrator ic(ic_params(s));
      char name[32];
      std::snprintf(name, sizeof name, "ic a = %.2f", a);
      measure(name, ic);
    }

    std::printf("scene %s, frames %d-%d, %dx%d, %d threads; reference: path tracer %d spp (%.1f s/frame)\n",
                job.scene.c_str(), first, first + count - 1, w, h,
                job.threads ? job.threads : ThreadLimit::hardware_threads(), ref_spp, ref_seconds);
    std::printf("mean indirect radiance of the reference: %.5f\n\n", ref_mean);
    std::printf("| %-16s | %10s | %14s | %12s | %12s | %12s |\n", "integrator", "s/frame", "records/frame",
                "RMSE indir.", "rel. indir.", "RMSE beauty");
    std::printf("|%s|%s|%s|%s|%s|%s|\n", std::string(18, '-').c_str(), std::string(12, '-').c_str(),
                std::string(16, '-').c_str(), std::string(14, '-').c_str(), std::string(14, '-').c_str(),
                std::string(14, '-').c_str());
    for (const Row& r : rows)
      std::printf("| %-16s | %10.3f | %14.0f | %12.5f | %11.1f%% | %12.5f |\n", r.name.c_str(), r.seconds,
                  r.records, r.err.indirect, 100 * r.err.indirect / ref_mean, r.err.beauty);

    // Record gathering throughput: one frame's placement with packets, with
    // single rays, and its rays replayed through Embree alone.
    FrameContext ctx = session.frame(first);
    std::printf("\nrecord gathering, frame %d (a = %.2f):\n", first, base.get_number("/ic/a"));
    std::printf("| %-34s | %12s | %9s | %9s |\n", "", "rays", "seconds", "Mrays/s");
    std::printf("|%s|%s|%s|%s|\n", std::string(36, '-').c_str(), std::string(14, '-').c_str(),
                std::string(11, '-').c_str(), std::string(11, '-').c_str());
    double packet_rate = 0;
    for (bool packets : {true, false}) {
      Settings s = base;
      s.set("/ic/packets", packets, "bench");
      IrradianceCacheIntegrator ic(ic_params(s));
      double t0 = now();
      ic.prepare_frame(ctx);
      double t = now() - t0;
      Film film(w, h);
      FrameStats st;
      ic.render_frame(ctx, film, st, [](double) {});
      double rays = 0;
      for (auto& [k, v] : st.numbers)
        if (k == "record_rays") rays = v;
      double secs = 0;
      for (auto& [k, v] : st.numbers)
        if (k == "record_seconds") secs = v;
      (void)t;
      if (packets) packet_rate = rays / secs;
      std::printf("| %-34s | %12.0f | %9.3f | %9.2f |\n",
                  packets ? "records, 16-wide packets" : "records, single rays", rays, secs, rays / secs * 1e-6);
    }
    std::vector<RecordedRay> recorded;
    session.accel().record_rays(&recorded);
    {
      IrradianceCacheIntegrator ic(ic_params(base));
      ic.prepare_frame(ctx);
    }
    session.accel().record_rays(nullptr);
    // Only the gather's own rays and their shading rays were recorded (plus the
    // G-buffer's primary rays, a small share).
    const Accel& accel = session.accel();
    const size_t chunk = 4096, chunks = (recorded.size() + chunk - 1) / chunk;
    double t0 = now();
    parallel_for(chunks, [&](size_t c) {
      for (size_t i = c * chunk; i < std::min(recorded.size(), (c + 1) * chunk); ++i) {
        if (recorded[i].shadow) accel.occluded(recorded[i].ray);
        else accel.intersect(recorded[i].ray);
      }
    });
    double raw = now() - t0;
    double raw_rate = double(recorded.size()) / raw;
    std::printf("| %-34s | %12zu | %9.3f | %9.2f |\n", "raw Embree, same rays (single)", recorded.size(), raw,
                raw_rate * 1e-6);
    std::printf("\nrecord gathering with packets / raw Embree throughput: %.1f %%\n", 100 * packet_rate / raw_rate);
    std::printf("record size: %zu bytes\n", sizeof(IrradianceRecord));
    return 0;
  } catch (const InputError& e) {
    std::fprintf(stderr, "trc_bench_ic: %s\n", e.what());
    return 2;
  }
}
