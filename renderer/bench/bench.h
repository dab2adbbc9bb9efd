// `trc bench`: a named set of jobs (scene x integrator x settings) measured
// against path-traced references, producing design/evaluation.md's tables:
//   table2        the paper's Table 2 for our scenes: per-frame (ic) and
//                 temporal (trc) time, speedup, records, record memory, RMSE
//                 and flicker of both against the reference, the paper's
//                 figures beside them;
//   estimate      the E(t+1) estimate's error with and without reprojection
//                 (Table 1) and its cumulative curve (Fig. 7);
//   speed_error   per scene, time against beauty RMSE, edge RMSE and flicker:
//                 the path tracer and trc at several sample counts, ic, and on
//                 the sweep scene several accuracies; the Pareto front marked;
//   equal_time    per scene, trc against the path tracer at trc's time (the
//                 path tracer's points interpolated in log-log): RMSE and
//                 flicker ratios;
//   over_time     per-frame RMSE and per-pair flicker of ic and trc;
//   images        side-by-side stills, heat maps, lifespan images (Fig. 11)
//                 and, with ffmpeg, an MP4 of result | reference | difference.
// References are kept under the refs folder keyed by scene content, frames
// and settings, so each is rendered once across runs.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace trc {

struct BenchScene {
  std::string name;    // scenes/<name>/<name>.trc.json
  int first = 0;       // frames first .. first + count - 1
  int delta_max = 20;  // the paper's per scene
};

struct BenchPreset {
  std::string name;
  int width = 64, height = 48, frames = 8;
  int ref_spp = 256;
  float a = 0.3f;       // /ic/a of ic and trc
  float a_t = 0.05f;    // /trc/a_t
  int hemisphere = 16;  // /ic/hemisphere_m and _n
  int ic_spp = 16;      // /spp of ic and trc (camera samples)
  std::vector<BenchScene> scenes;
  std::string sweep_scene;                    // where speed_error and estimate run
  std::vector<int> path_spp;                  // path tracer points, every scene
  std::vector<int> trc_spp;                   // more trc points (/spp), every scene
  std::vector<float> ic_a;                    // more ic points
  std::vector<std::pair<float, int>> trc_at;  // more trc points: (a_t, delta_max)
};

// "quick" (minutes on 2 cores) or "full"; InputError naming --preset otherwise.
BenchPreset bench_preset(const std::string& name);

struct BenchOptions {
  std::string preset = "quick";
  std::string out = "bench/out";    // runs, comparisons, images, summary.json, report.html
  std::string refs = "bench/refs";  // references, kept across runs
  std::string scenes_dir = "scenes";
  std::vector<std::string> only;          // scene names ("" = the preset's)
  int width = 0, height = 0, frames = 0;  // overrides (0 = the preset's)
  int threads = 0;
};

// Runs the preset; writes <out>/summary.json and returns it.
nlohmann::json run_bench(const BenchOptions& options);

// The summary's tables as markdown (Table 2, speed against error, E(t+1)).
std::string markdown_tables(const nlohmann::json& summary);

// The paper's Table 2 (seconds on their machine), by our scene names.
nlohmann::json paper_table2();

}  // namespace trc
