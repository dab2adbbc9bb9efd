#include "renderer/bench/bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "cache/cache_file.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/bench/equal_time.h"
#include "renderer/bench/estimate_error.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/core/parallel.h"
#include "renderer/film/compare.h"
#include "renderer/film/image_io.h"
#include "renderer/film/video.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

namespace trc {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::vector<BenchScene> paper_scenes() {
  // Windows of each shot where something happens; the paper's delta_max.
  return {{"cube_in_a_box", 40, 20},
          {"moving_light", 40, 20},
          {"flying_kite", 150, 20},
          {"japanese_interior", 300, 20},
          {"spheres", 40, 5}};
}

using Sets = std::vector<std::pair<std::string, json>>;

struct Run {
  std::string label, kind;      // kind: ic, trc, path
  std::string pattern;          // frames
  double seconds = 0;           // wall, whole job (trc: record pass included)
  json stats = json::object();  // per-frame means of the integrator's numbers
  json compare;                 // trc compare's summary against the reference
};

// One job: the scene's settings with `sets`, frames written to `pattern`.
Run run_job(const std::string& scene_file, const Sets& sets, const std::string& pattern,
            bool resume, int threads) {
  Settings s = Settings::load(all_settings(), scene_file);
  for (const auto& [p, v] : sets) s.set(p, v, "bench");
  s.set("/output/path", pattern, "bench");
  s.set("/output/preview", false, "bench");
  s.set("/output/resume", resume, "bench");
  s.set("/threads", threads, "bench");
  Job job = Job::from(s);
  Scene scene = load_scene(job);
  auto integrator = create_integrator(s);
  Session session(scene, job, s);
  Run r;
  r.pattern = pattern;
  double t0 = now();
  session.run(*integrator, true);
  r.seconds = now() - t0;
  // The integrator's per-frame numbers, from the frames' metadata.
  std::map<std::string, double> sum;
  int n = 0;
  for (int f = job.frame_start; f <= job.frame_end; ++f, ++n) {
    ImageData d = read_image(pattern_path(pattern, f));
    for (const auto& [k, v] : d.attributes)
      if (k.rfind("trc/", 0) == 0) try {
          sum[k.substr(4)] += std::stod(v);
        } catch (const std::exception&) {
        }
  }
  for (const auto& [k, v] : sum) r.stats[k] = v / std::max(1, n);
  return r;
}

std::string hex(uint64_t v) {
  char b[17];
  std::snprintf(b, sizeof b, "%016llx", static_cast<unsigned long long>(v));
  return b;
}

// A reference's folder name: what its pixels depend on.
std::string reference_key(const std::string& scene_file, const Settings& s, int first, int last,
                          int w, int h, int spp) {
  Job job = Job::from(s);
  std::string text = hex(file_hash(scene_file)) + hex(file_hash(job.scene)) + " " +
                     std::to_string(first) + "-" + std::to_string(last) + " " + std::to_string(w) +
                     "x" + std::to_string(h) + " spp " + std::to_string(spp) + " bounces " +
                     s.at("/path/max_bounces").dump() + " seed " + s.at("/seed").dump() +
                     " same samples every frame";
  return hex(bytes_hash(text));
}

// The lifespan AOV of a trc frame as a PNG (its colours are already display values).
bool lifespan_png(const std::string& exr, const std::string& png) {
  ImageData d = read_image(exr);
  int r = d.channel("lifespan.R"), g = d.channel("lifespan.G"), b = d.channel("lifespan.B");
  if (r < 0 || g < 0 || b < 0) return false;
  std::vector<float> rgb(size_t(d.width) * size_t(d.height) * 3);
  for (int y = 0; y < d.height; ++y)
    for (int x = 0; x < d.width; ++x) {
      size_t i = (size_t(y) * size_t(d.width) + size_t(x)) * 3;
      rgb[i] = d.at(x, y, r);
      rgb[i + 1] = d.at(x, y, g);
      rgb[i + 2] = d.at(x, y, b);
    }
  write_png(png, rgb, d.width, d.height);
  return true;
}

std::string num(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", v);
  return b;
}

std::string fixed4(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.4f", v);
  return b;
}

}  // namespace

std::string markdown_tables(const json& s) {
  std::string o;
  char b[512];
  o += "Table 2 (wall seconds on this machine; the paper's in its own columns)\n\n"
       "| scene | triangles | per-frame s | temporal s | speedup | records per-frame | records "
       "temporal | "
       "RMSE per-frame | RMSE temporal | RMSE indirect per-frame | RMSE indirect temporal | "
       "flicker per-frame | "
       "flicker temporal | paper per-frame s | paper temporal s | paper speedup |\n"
       "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& [name, r] : s["table2"].items()) {
    const json& pp = r["paper"];
    std::snprintf(b, sizeof b,
                  "| %s | %d | %.2f | %.2f | %.2f | %.0f | %.0f | %.4f | %.4f | %.4f | %.4f | %.4f "
                  "| %.4f | %s | %s | %s |\n",
                  name.c_str(), r["triangles"].get<int>(), r["per_frame_s"].get<double>(),
                  r["temporal_s"].get<double>(), r["speedup"].get<double>(),
                  r["records_per_frame"].get<double>(), r["records_temporal"].get<double>(),
                  r["rmse_per_frame"].get<double>(), r["rmse_temporal"].get<double>(),
                  r["rmse_indirect_per_frame"].get<double>(),
                  r["rmse_indirect_temporal"].get<double>(), r["flicker_per_frame"].get<double>(),
                  r["flicker_temporal"].get<double>(),
                  pp.empty() ? "" : pp["per_frame_s"].dump().c_str(),
                  pp.empty() ? "" : pp["temporal_s"].dump().c_str(),
                  pp.empty() ? "" : pp["speedup"].dump().c_str());
    o += b;
  }
  if (s.contains("equal_time") && !s["equal_time"].empty()) {
    o += "\nEqual time: trc against the path tracer at trc's seconds per frame (path interpolated "
         "in log-log)\n\n"
         "| scene | trc s/frame | trc RMSE | path RMSE | ratio | trc flicker | path flicker | "
         "ratio | ic edge RMSE | "
         "path edge RMSE (same spp) |\n|---|---|---|---|---|---|---|---|---|---|\n";
    for (const auto& [name, e] : s["equal_time"].items()) {
      std::snprintf(b, sizeof b,
                    "| %s | %.3f | %.4f | %.4f | %.2f | %.4f | %.4f | %.2f | %.4f | %.4f |\n",
                    name.c_str(), e["trc_seconds_per_frame"].get<double>(),
                    e["trc_rmse"].get<double>(), e["path_rmse"].get<double>(),
                    e["rmse_ratio"].get<double>(), e["trc_flicker"].get<double>(),
                    e["path_flicker"].get<double>(), e["flicker_ratio"].get<double>(),
                    e["ic_rmse_edges"].get<double>(), e["path_rmse_edges_same_spp"].get<double>());
      o += b;
    }
  }
  if (s.contains("references") && !s["references"].empty()) {
    o += "\nThe references' own noise (from a second reference, the next seed: RMSE and "
         "flicker between the two over sqrt 2); every error above contains it\n\n"
         "| scene | reference spp | its RMSE | its RMSE indirect | its flicker | trc RMSE | trc "
         "flicker |\n|---|---|---|---|---|---|---|\n";
    for (const auto& [name, r] : s["references"].items()) {
      if (!r.contains("noise_rmse")) continue;  // an older summary's layout
      static const json kEmpty = json::object();
      const json& e = s.contains("equal_time") && s["equal_time"].contains(name)
                          ? s["equal_time"][name]
                          : kEmpty;
      std::snprintf(
          b, sizeof b, "| %s | %d | %.4f | %.4f | %.4f | %s | %s |\n", name.c_str(),
          r["spp"].get<int>(), r["noise_rmse"].get<double>(),
          r["noise_rmse_indirect"].get<double>(), r["noise_flicker"].get<double>(),
          e.contains("trc_rmse") ? fixed4(e["trc_rmse"].get<double>()).c_str() : "",
          e.contains("trc_flicker") ? fixed4(e["trc_flicker"].get<double>()).c_str() : "");
      o += b;
    }
  }
  static const json kNone = json::object();
  const json& speed = s.contains("speed_error") ? s["speed_error"] : kNone;
  for (const auto& [name, se] : speed.items()) {
    if (!se.is_object() || !se.contains("points")) continue;  // an older summary's layout
    o += "\nSpeed against error (" + name +
         ")\n\n| run | s per frame | RMSE | RMSE edges | RMSE indirect | flicker | Pareto (RMSE) | "
         "Pareto (edges) | "
         "Pareto (flicker) | RMSE / path's at equal time | flicker / path's |\n"
         "|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const json& p : se["points"]) {
      auto ratio = [&](const char* k) {
        char r[32] = "";
        if (p.contains(k) && p[k].is_number())
          std::snprintf(r, sizeof r, "%.2f", p[k].get<double>());
        return std::string(r);
      };
      std::snprintf(
          b, sizeof b, "| %s | %.3f | %.4f | %.4f | %.4f | %.4f | %s | %s | %s | %s | %s |\n",
          p["label"].get<std::string>().c_str(), p["seconds_per_frame"].get<double>(),
          p["rmse"].get<double>(), p["rmse_edges"].get<double>(), p["rmse_indirect"].get<double>(),
          p["flicker"].get<double>(), p["pareto_rmse"].get<bool>() ? "yes" : "",
          p["pareto_rmse_edges"].get<bool>() ? "yes" : "",
          p["pareto_flicker"].get<bool>() ? "yes" : "", ratio("rmse_ratio").c_str(),
          ratio("flicker_ratio").c_str());
      o += b;
    }
  }
  if (s.contains("estimate")) {
    const json& e = s["estimate"];
    o += "\nE(t+1) estimate error, " + e["records"].dump() + " records of " +
         e["scene"].get<std::string>() +
         "\n\n| estimate | min | max | mean | median |\n|---|---|---|---|---|\n";
    for (const char* m : {"reprojection", "constant"}) {
      std::snprintf(b, sizeof b, "| %s | %.2f %% | %.2f %% | %.2f %% | %.2f %% |\n", m,
                    100 * e[m]["min"].get<double>(), 100 * e[m]["max"].get<double>(),
                    100 * e[m]["mean"].get<double>(), 100 * e[m]["median"].get<double>());
      o += b;
    }
  }
  return o;
}

json paper_table2() {
  return {{"cube_in_a_box",
           {{"polygons", "24"},
            {"frames", 400},
            {"per_frame_s", 2048},
            {"temporal_s", 269},
            {"speedup", 7.62}}},
          {"moving_light",
           {{"polygons", "24"},
            {"frames", 400},
            {"per_frame_s", 2518},
            {"temporal_s", 2650},
            {"speedup", 0.95}}},
          {"flying_kite",
           {{"polygons", "28K"},
            {"frames", 300},
            {"per_frame_s", 5109},
            {"temporal_s", 783},
            {"speedup", 6.52}}},
          {"japanese_interior",
           {{"polygons", "200K"},
            {"frames", 750},
            {"per_frame_s", 13737},
            {"temporal_s", 7152},
            {"speedup", 1.9}}},
          {"spheres",
           {{"polygons", "64K"},
            {"frames", 200},
            {"per_frame_s", 3189},
            {"temporal_s", 753},
            {"speedup", 4.24}}}};
}

BenchPreset bench_preset(const std::string& name) {
  BenchPreset p;
  p.name = name;
  p.scenes = paper_scenes();
  p.sweep_scene = "cube_in_a_box";
  if (name == "quick") {
    // 2048-spp references: the reference's own noise is in every error
    // measured against it, and trc's is now near it (spheres: 0.0061 at
    // 2048, 0.0065 at 512). 32 spp for ic and trc: their records cost more
    // than their pixel samples; on spheres 32 spp gave 21 % less error for
    // 14 % more time than 16.
    p.width = 96, p.height = 72, p.frames = 16, p.ref_spp = 2048, p.a = 0.3f, p.hemisphere = 24,
    p.ic_spp = 32;
    p.path_spp = {4, 16, 32, 64, 256};
    p.trc_spp = {4, 16, 64};
    p.ic_a = {0.15f};
    p.trc_at = {{0.1f, 20}, {0.05f, 5}};
  } else if (name == "full") {
    p.width = 320, p.height = 240, p.frames = 40, p.ref_spp = 1024, p.a = 0.2f, p.hemisphere = 32,
    p.ic_spp = 16;
    p.path_spp = {16, 64, 256};
    p.trc_spp = {4, 64};
    p.ic_a = {0.1f, 0.4f};
    p.trc_at = {{0.02f, 20}, {0.1f, 20}, {0.05f, 5}};
  } else {
    throw InputError("command line", "--preset",
                     "unknown bench preset '" + name + "' (quick, full)");
  }
  return p;
}

json run_bench(const BenchOptions& o) {
  BenchPreset p = bench_preset(o.preset);
  if (o.width > 0) p.width = o.width, p.height = o.height;
  if (o.frames > 0) p.frames = o.frames;
  std::vector<BenchScene> scenes;
  for (const BenchScene& s : p.scenes)
    if (o.only.empty() || std::find(o.only.begin(), o.only.end(), s.name) != o.only.end())
      scenes.push_back(s);
  for (const std::string& n : o.only)
    if (std::none_of(p.scenes.begin(), p.scenes.end(),
                     [&](const BenchScene& s) { return s.name == n; }))
      throw InputError("command line", "--scenes",
                       "no bench scene '" + n +
                           "' (cube_in_a_box, moving_light, "
                           "flying_kite, japanese_interior, spheres)");
  auto scene_file = [&](const std::string& n) {
    return o.scenes_dir + "/" + n + "/" + n + ".trc.json";
  };
  for (const BenchScene& s : scenes)
    if (!fs::exists(scene_file(s.name)))
      throw InputError(
          scene_file(s.name), "",
          "scene not found: generate it with /usr/bin/python3 tools/gen_scenes.py " + s.name);
  bool sweep = std::any_of(scenes.begin(), scenes.end(),
                           [&](const BenchScene& s) { return s.name == p.sweep_scene; });
  bool ffmpeg = video_encoder_available();

  json summary;
  summary["preset"] = {{"name", p.name},
                       {"resolution", {p.width, p.height}},
                       {"frames", p.frames},
                       {"reference_spp", p.ref_spp},
                       {"a", p.a},
                       {"a_t", p.a_t},
                       {"hemisphere", p.hemisphere},
                       {"cache_spp", p.ic_spp}};
  summary["table2"] = json::object();
  summary["speed_error"] = json::object();
  summary["equal_time"] = json::object();
  summary["over_time"] = json::object();
  summary["images"] = json::object();
  summary["references"] = json::object();
  summary["ffmpeg"] = ffmpeg;
  json paper = paper_table2();
  auto log_level = log::level();

  for (const BenchScene& bs : scenes) {
    std::string file = scene_file(bs.name);
    int first = bs.first, last = bs.first + p.frames - 1;
    Sets common = {{"/resolution", {p.width, p.height}},
                   {"/frames/start", first},
                   {"/frames/end", last},
                   {"/ic/a", p.a},
                   {"/ic/hemisphere_m", p.hemisphere},
                   {"/ic/hemisphere_n", p.hemisphere},
                   {"/trc/a_t", p.a_t}};
    // The reference, once per key. A second one, independent of the first
    // (the next seed): the two differ by both one's noise, so RMSE(first,
    // second) / sqrt 2 estimates the reference's own standard error, which
    // every error measured against it contains (design/evaluation.md asks for
    // it), and likewise its flicker.
    Settings ks = Settings::load(all_settings(), file);
    auto reference = [&](int seed, const char* what, bool& reused) {
      Settings ss = ks;
      ss.set("/seed", seed, "bench");
      std::string dir = o.refs + "/" + bs.name + "/" +
                        reference_key(file, ss, first, last, p.width, p.height, p.ref_spp);
      std::string pattern = dir + "/f.####.exr";
      reused = fs::exists(pattern_path(pattern, last)) && fs::exists(pattern_path(pattern, first));
      std::fprintf(stderr, "bench %s: %s (path %d spp, seed %d) %s\n", bs.name.c_str(), what,
                   p.ref_spp, seed, reused ? "reused" : "rendering");
      log::set_level(log::Level::Warn);
      Sets rs = common;
      rs.push_back({"/integrator", "path"});
      rs.push_back({"/spp", p.ref_spp});
      rs.push_back({"/seed", seed});
      // The same random numbers every frame: the reference's noise is then
      // still where the scene is, and stays out of the flicker metric.
      rs.push_back({"/sampler/same_every_frame", true});
      // One light pick and one way to place the light point for every
      // reference, whatever the product's defaults: any converges to the
      // same image, and these keep the references made before a change of
      // default valid under their keys.
      rs.push_back({"/lights/pick", "power"});
      rs.push_back({"/lights/sampling", "area"});
      run_job(file, rs, pattern, true, o.threads);
      write_text_file(dir + "/key.txt",
                      file + " frames " + std::to_string(first) + "-" + std::to_string(last) + " " +
                          std::to_string(p.width) + "x" + std::to_string(p.height) + " path " +
                          std::to_string(p.ref_spp) + " spp, seed " + std::to_string(seed) +
                          ", the same samples every frame\n");
      return dir;
    };
    int seed = ks.at("/seed").get<int>();
    bool reused = false, check_reused = false;
    std::string ref_dir = reference(seed, "reference", reused);
    std::string ref = ref_dir + "/f.####.exr";
    std::string check_dir = reference(seed + 1, "second reference", check_reused);
    std::string check = check_dir + "/f.####.exr";
    json between = compare_sequences(
        {check, ref, first, last, o.out + "/compare/" + bs.name + "/second reference"});
    const json& bo = between["overall"];
    summary["references"][bs.name] = {
        {"folder", ref_dir},
        {"reused", reused},
        {"spp", p.ref_spp},
        {"second_folder", check_dir},
        {"noise_rmse", bo["beauty"]["rmse"].get<double>() / std::sqrt(2.0)},
        {"noise_rmse_indirect", bo["indirect"]["rmse"].get<double>() / std::sqrt(2.0)},
        {"noise_flicker", bo["beauty"]["flicker"].get<double>() / std::sqrt(2.0)}};

    std::vector<Run> runs;
    std::string run_dir = o.out + "/runs/" + bs.name;
    auto add = [&](const std::string& label, const std::string& kind, Sets sets) {
      log::set_level(log_level);
      std::fprintf(stderr, "bench %s: %s\n", bs.name.c_str(), label.c_str());
      log::set_level(log::Level::Warn);
      Sets all = common;
      all.push_back({"/integrator", kind});
      if (kind == "trc") {
        all.push_back({"/trc/cache_file", run_dir + "/" + label + "/records.trccache"});
        // trc's own default, a safety bound under the re-checks, unless the
        // run sets it (the scene files keep the paper's value, for "trc paper").
        if (std::none_of(sets.begin(), sets.end(),
                         [](const auto& kv) { return kv.first == "/trc/delta_max"; }))
          all.push_back({"/trc/delta_max", TemporalParams().delta_max});
      }
      all.insert(all.end(), sets.begin(), sets.end());  // the run's own settings last
      fs::remove_all(run_dir + "/" + label);
      Run r = run_job(file, all, run_dir + "/" + label + "/f.####.exr", false, o.threads);
      r.label = label;
      r.kind = kind;
      CompareJob cj{r.pattern, ref, first, last, o.out + "/compare/" + bs.name + "/" + label};
      r.compare = compare_sequences(cj);
      runs.push_back(std::move(r));
    };
    add("ic", "ic", {{"/spp", p.ic_spp}});
    add("trc", "trc", {{"/spp", p.ic_spp}});
    // The paper's fixed record locations, for comparison with records that ride;
    // and the paper's method whole: fixed locations, one estimate, its delta_max.
    add("trc fixed", "trc", {{"/spp", p.ic_spp}, {"/trc/ride", false}});
    add("trc paper dmax=" + std::to_string(bs.delta_max), "trc",
        {{"/spp", p.ic_spp},
         {"/trc/ride", false},
         {"/trc/recheck", false},
         {"/trc/change_z", 0},
         {"/trc/delta_max", bs.delta_max}});
    bool is_sweep = bs.name == p.sweep_scene;
    if (is_sweep) {
      for (float a : p.ic_a) add("ic a=" + num(a), "ic", {{"/ic/a", a}, {"/spp", p.ic_spp}});
      for (auto [at, dm] : p.trc_at)
        add("trc a_t=" + num(at) + " dmax=" + std::to_string(dm), "trc",
            {{"/trc/a_t", at}, {"/trc/delta_max", dm}, {"/spp", p.ic_spp}});
    }
    for (int spp : p.trc_spp) add("trc " + std::to_string(spp) + " spp", "trc", {{"/spp", spp}});
    for (int spp : p.path_spp) add("path " + std::to_string(spp) + " spp", "path", {{"/spp", spp}});
    log::set_level(log_level);

    const Run& ic = runs[0];
    const Run& tr = runs[1];
    Scene scene = load_scene(Job::from(ks));
    auto beauty = [](const Run& r, const char* m) {
      return r.compare["overall"]["beauty"][m].get<double>();
    };
    auto indirect = [](const Run& r, const char* m) {
      return r.compare["overall"]["indirect"][m].get<double>();
    };
    auto stat = [](const Run& r, const char* k) { return r.stats.value(k, 0.0); };
    double frames = p.frames;
    json row = {
        {"triangles", scene.triangle_count()},
        {"frames", p.frames},
        {"per_frame_s", ic.seconds},
        {"temporal_s", tr.seconds},
        {"speedup", ic.seconds / std::max(1e-9, tr.seconds)},
        {"records_per_frame", stat(ic, "records_created") * frames},
        {"records_temporal", (stat(tr, "records_created") + stat(tr, "records_replaced")) * frames},
        {"record_mb_per_frame", stat(ic, "record_bytes") / 1e6},
        {"record_mb_temporal", stat(tr, "record_bytes") / 1e6},
        {"rmse_per_frame", beauty(ic, "rmse")},
        {"rmse_temporal", beauty(tr, "rmse")},
        {"rmse_indirect_per_frame", indirect(ic, "rmse")},
        {"rmse_indirect_temporal", indirect(tr, "rmse")},
        {"flicker_per_frame", beauty(ic, "flicker")},
        {"flicker_temporal", beauty(tr, "flicker")},
        {"paper", paper.value(bs.name, json::object())}};
    summary["table2"][bs.name] = row;

    json ot = {{"frames", json::array()}, {"rmse", json::object()}, {"flicker", json::object()}};
    for (int f = first; f <= last; ++f) ot["frames"].push_back(f);
    for (const Run* r : {&ic, &tr}) {
      json e = json::array(), fl = json::array();
      for (const json& pf : r->compare["per_frame"]) {
        e.push_back(pf["beauty"]["rmse"]);
        fl.push_back(pf["beauty"].value("flicker", json()));
      }
      ot["rmse"][r->label] = e;
      ot["flicker"][r->label] = fl;
    }
    summary["over_time"][bs.name] = ot;

    // Stills: the middle frame of trc and ic against the reference; trc's lifespans.
    int mid = first + p.frames / 2;
    char fnum[16];
    std::snprintf(fnum, sizeof fnum, "%04d", mid);
    std::string cmp = "compare/" + bs.name;  // image paths are relative to the out folder
    json img = {{"frame", mid},
                {"side_trc", cmp + "/trc/side." + fnum + ".png"},
                {"diff_trc", cmp + "/trc/diff." + fnum + ".png"},
                {"side_ic", cmp + "/ic/side." + fnum + ".png"},
                {"diff_ic", cmp + "/ic/diff." + fnum + ".png"}};
    std::string life = "images/" + bs.name + "_lifespan." + fnum + ".png";
    if (lifespan_png(pattern_path(tr.pattern, mid), o.out + "/" + life)) img["lifespan"] = life;
    std::string mp4 = "images/" + bs.name + "_trc_vs_reference.mp4";
    if (ffmpeg && encode_mp4(o.out + "/" + cmp + "/trc/side.####.png", first, p.frames, 8, 2,
                             o.out + "/" + mp4))
      img["video"] = mp4;
    summary["images"][bs.name] = img;

    {
      json pts = json::array();
      std::vector<std::pair<double, double>> te, tg, tf, path_e, path_f;
      auto edges = [](const Run& r) {
        return r.compare["overall"].contains("edges")
                   ? r.compare["overall"]["edges"]["rmse"].get<double>()
                   : 0.0;
      };
      for (const Run& r : runs) {
        double spf = r.seconds / frames;
        pts.push_back({{"label", r.label},
                       {"kind", r.kind},
                       {"seconds_per_frame", spf},
                       {"rmse", beauty(r, "rmse")},
                       {"rmse_edges", edges(r)},
                       {"rmse_indirect", indirect(r, "rmse")},
                       {"flicker", beauty(r, "flicker")}});
        te.push_back({spf, beauty(r, "rmse")});
        tg.push_back({spf, edges(r)});
        tf.push_back({spf, beauty(r, "flicker")});
        if (r.kind == "path")
          path_e.push_back({spf, beauty(r, "rmse")}), path_f.push_back({spf, beauty(r, "flicker")});
      }
      auto fe = pareto(te), fg = pareto(tg), ff = pareto(tf);
      // The path tracer's RMSE and flicker at each run's seconds per frame.
      std::vector<double> path_e_at(pts.size()), path_f_at(pts.size());
      for (size_t i = 0; i < pts.size(); ++i) {
        pts[i]["pareto_rmse"] = bool(fe[i]);
        pts[i]["pareto_rmse_edges"] = bool(fg[i]);
        pts[i]["pareto_flicker"] = bool(ff[i]);
        path_e_at[i] = loglog_at(path_e, te[i].first);
        path_f_at[i] = loglog_at(path_f, te[i].first);
        // Every cache run against the path tracer at its own time, so a
        // row at another spp or accuracy reads as the equal-time table does.
        if (runs[i].kind != "path" && path_e_at[i] > 0 && path_f_at[i] > 0) {
          pts[i]["rmse_ratio"] = te[i].second / path_e_at[i];
          pts[i]["flicker_ratio"] = tf[i].second / path_f_at[i];
        }
      }
      summary["speed_error"][bs.name] = {{"points", pts}};
      // trc (the preset's spp, runs[1]) against the path tracer at the same time.
      double t = te[1].first, pe = path_e_at[1], pf = path_f_at[1];
      summary["equal_time"][bs.name] = {
          {"trc_seconds_per_frame", t},
          {"trc_rmse", beauty(tr, "rmse")},
          {"path_rmse", pe},
          {"rmse_ratio", beauty(tr, "rmse") / std::max(1e-12, pe)},
          {"trc_flicker", beauty(tr, "flicker")},
          {"path_flicker", pf},
          {"flicker_ratio", beauty(tr, "flicker") / std::max(1e-12, pf)},
          {"ic_rmse_edges", edges(ic)},
          {"path_rmse_edges_same_spp", 0.0}};
      for (const Run& r : runs)
        if (r.kind == "path" && r.label == "path " + std::to_string(p.ic_spp) + " spp")
          summary["equal_time"][bs.name]["path_rmse_edges_same_spp"] = edges(r);
    }
  }

  // E(t+1): every record of a trc run on the sweep scene.
  if (sweep) {
    const BenchScene& bs = *std::find_if(
        scenes.begin(), scenes.end(), [&](const BenchScene& s) { return s.name == p.sweep_scene; });
    std::fprintf(stderr, "bench %s: E(t+1) estimates\n", bs.name.c_str());
    Settings s = Settings::load(all_settings(), scene_file(bs.name));
    s.set("/resolution", json{p.width, p.height}, "bench");
    s.set("/frames/start", bs.first, "bench");
    s.set("/frames/end", bs.first + p.frames - 1, "bench");
    s.set("/ic/a", p.a, "bench");
    s.set("/ic/hemisphere_m", p.hemisphere, "bench");
    s.set("/ic/hemisphere_n", p.hemisphere, "bench");
    s.set("/spp", p.ic_spp, "bench");
    s.set("/trc/a_t", p.a_t, "bench");
    s.set("/trc/delta_max", bs.delta_max, "bench");
    Job job = Job::from(s);
    Scene scene = load_scene(job);
    Session session(scene, job, s);
    ThreadLimit limit(o.threads);
    EstimateErrors ee = estimate_errors(s, session, bs.first, p.frames);
    auto summ = [](const std::vector<double>& v) {
      ErrorSummary e = summarize(v);
      return json{{"min", e.min}, {"max", e.max}, {"mean", e.mean}, {"median", e.median}};
    };
    // Fig. 7: the fraction of records whose error is below x.
    auto curve = [](std::vector<double> v) {
      std::sort(v.begin(), v.end());
      json c = json::array();
      size_t n = v.size();
      for (int k = 0; k <= 50 && n; ++k) {
        size_t i = std::min(n - 1, size_t(double(k) / 50 * double(n - 1)));
        c.push_back({v[i], double(i + 1) / double(n)});
      }
      return c;
    };
    summary["estimate"] = {
        {"scene", bs.name},
        {"records", ee.reprojection.size()},
        {"reprojection", summ(ee.reprojection)},
        {"constant", summ(ee.constant)},
        {"curve_reprojection", curve(ee.reprojection)},
        {"curve_constant", curve(ee.constant)},
        {"ms_per_estimate", 1e3 * ee.estimate_seconds / std::max(1, ee.estimated)},
        // Both on one thread: an estimate against the gather it saves a record from.
        {"ms_per_record", 1e3 * ee.gather_seconds / std::max(1, ee.estimated)}};
  }
  write_text_file(o.out + "/summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace trc
