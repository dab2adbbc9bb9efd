#include "renderer/cli/cli.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>

#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/core/parallel.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/film/compare.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

namespace trc {
namespace {

const char* kUsage = R"(trc: temporal radiance caching renderer

usage:
  trc render SCENE [flags]     render a frame range to OpenEXR (+ PNG previews)
  trc records SCENE [flags]    temporal cache: the record pass alone, writing its cache file
                               (/trc/cache_file); render shades from one with --cache FILE
  trc info SCENE               what the scene holds
  trc compare RESULT REFERENCE [--frames A-B] [--out DIR]
                               error and flicker of a sequence (or frame) against a reference;
                               heat maps, side-by-side images and DIR/summary.json
  trc --help                   this text, with every setting

SCENE is a render-settings file (.json) or a glTF file (.gltf/.glb, with default settings).

render flags (each overrides the settings file):
  --frames A-B | A          frame range (/frames/start, /frames/end)
  --integrator NAME         /integrator
  --spp N                   /<integrator>/spp
  --gather octree|splat     /ic/gather (how the irradiance cache gathers records)
  --resolution WxH          /resolution
  --output PATTERN          /output/path ('#' run = frame number)
  --threads N               /threads (0 = all cores)
  --seed N                  /seed
  --resume                  skip frames whose EXR exists (/output/resume)
  --cache FILE              temporal cache: shade from this record file (/trc/cache_in)
  --no-preview              no PNG previews (/output/preview)
  --set /POINTER=VALUE      any setting, VALUE as JSON or plain text
  --quiet                   warnings and errors only
  --plain                   log lines instead of a progress bar

exit codes: 0 ok, 1 render failure, 2 bad input
)";

struct Args {
  std::string scene;
  std::vector<std::pair<std::string, std::string>> sets;  // pointer, text
  bool plain = false;
};

[[noreturn]] void bad_flag(const std::string& flag, const std::string& what) {
  throw InputError("command line", flag, what);
}

Args parse_render_args(const std::vector<std::string>& a, size_t start) {
  Args out;
  auto value = [&](size_t& i) -> std::string {
    if (i + 1 >= a.size()) bad_flag(a[i], "needs a value");
    return a[++i];
  };
  for (size_t i = start; i < a.size(); ++i) {
    const std::string& f = a[i];
    if (f == "--frames") {
      std::string v = value(i);
      size_t dash = v.find('-', 1);
      try {
        size_t used = 0;
        int s = std::stoi(v, &used);
        int e = dash == std::string::npos ? s : std::stoi(v.substr(dash + 1));
        if (dash == std::string::npos && used != v.size()) throw std::invalid_argument(v);
        out.sets.push_back({"/frames/start", std::to_string(s)});
        out.sets.push_back({"/frames/end", std::to_string(e)});
      } catch (const std::exception&) {
        bad_flag(f, "expected A-B or A, got '" + v + "'");
      }
    } else if (f == "--integrator") {
      out.sets.push_back({"/integrator", value(i)});
    } else if (f == "--gather") {
      out.sets.push_back({"/ic/gather", value(i)});
    } else if (f == "--spp") {
      out.sets.push_back({"@spp", value(i)});  // resolved against the final integrator
    } else if (f == "--resolution") {
      std::string v = value(i);
      size_t x = v.find('x');
      if (x == std::string::npos) bad_flag(f, "expected WxH, got '" + v + "'");
      out.sets.push_back({"/resolution", "[" + v.substr(0, x) + "," + v.substr(x + 1) + "]"});
    } else if (f == "--output") {
      out.sets.push_back({"/output/path", value(i)});
    } else if (f == "--threads") {
      out.sets.push_back({"/threads", value(i)});
    } else if (f == "--seed") {
      out.sets.push_back({"/seed", value(i)});
    } else if (f == "--cache") {
      out.sets.push_back({"/trc/cache_in", value(i)});
    } else if (f == "--resume") {
      out.sets.push_back({"/output/resume", "true"});
    } else if (f == "--no-preview") {
      out.sets.push_back({"/output/preview", "false"});
    } else if (f == "--set") {
      std::string v = value(i);
      size_t eq = v.find('=');
      if (eq == std::string::npos || v[0] != '/') bad_flag(f, "expected /POINTER=VALUE, got '" + v + "'");
      out.sets.push_back({v.substr(0, eq), v.substr(eq + 1)});
    } else if (f == "--quiet") {
      log::set_level(log::Level::Warn);
    } else if (f == "--plain") {
      out.plain = true;
    } else if (!f.empty() && f[0] == '-') {
      bad_flag(f, "unknown flag (see trc --help)");
    } else if (out.scene.empty()) {
      out.scene = f;
    } else {
      bad_flag(f, "unexpected argument");
    }
  }
  if (out.scene.empty()) throw InputError("command line", "", "no scene given (see trc --help)");
  return out;
}

bool is_gltf(const std::string& p) {
  std::string ext = std::filesystem::path(p).extension().string();
  return ext == ".gltf" || ext == ".glb";
}

Settings make_settings(const Args& args) {
  Settings s = is_gltf(args.scene) ? Settings(all_settings(), args.scene)
                                   : Settings::load(all_settings(), args.scene);
  if (is_gltf(args.scene))
    s.set("/scene", std::filesystem::path(args.scene).filename().string(), "command line");
  for (const auto& [p, v] : args.sets)
    if (p != "@spp") s.set_text(p, v, "command line");
  for (const auto& [p, v] : args.sets) {
    if (p != "@spp") continue;
    std::string ptr;
    for (const auto& e : integrator_entries())
      if (e.name == s.get_string("/integrator")) ptr = e.spp_setting;
    if (ptr.empty()) bad_flag("--spp", "integrator has no spp setting");
    s.set_text(ptr, v, "command line");
  }
  return s;
}

int cmd_render(const std::vector<std::string>& a) {
  Args args = parse_render_args(a, 1);
  Settings settings = make_settings(args);
  Job job = Job::from(settings);
  Scene scene = load_gltf(job.scene);
  auto integrator = create_integrator(settings);
  Session session(scene, job, settings);
  log::info("rendering " + job.scene + " frames " + std::to_string(job.frame_start) + "-" +
            std::to_string(job.frame_end) + " with " + integrator->name() + " to " + job.output);
  session.run(*integrator, args.plain);
  return 0;
}

int cmd_records(const std::vector<std::string>& a) {
  Args args = parse_render_args(a, 1);
  Settings settings = make_settings(args);
  if (settings.get_string("/integrator") != "trc" || settings.get_string("/trc/gradients") != "interpolated")
    throw InputError(settings.file(), "/integrator",
                     "trc records needs the trc integrator with /trc/gradients = interpolated");
  Job job = Job::from(settings);
  Scene scene = load_gltf(job.scene);
  TemporalParams tp = trc_params(settings, job);
  TemporalCacheIntegrator trc(ic_params(settings), tp);
  Session session(scene, job, settings);
  ThreadLimit limit(job.threads);
  log::info("record pass over frames " + std::to_string(job.frame_start) + "-" + std::to_string(job.frame_end) +
            " of " + job.scene);
  trc.record_pass(job.frame_start, job.frame_end, [&](int f) { return session.frame(f); });
  log::info("wrote " + std::to_string(trc.versions().size()) + " record versions to " + tp.cache_out);
  return 0;
}

int cmd_compare(const std::vector<std::string>& a) {
  CompareJob job;
  std::vector<std::string> pos;
  for (size_t i = 1; i < a.size(); ++i) {
    if (a[i] == "--frames" && i + 1 < a.size()) {
      std::string v = a[++i];
      size_t dash = v.find('-', 1);
      try {
        job.first = std::stoi(v);
        job.last = dash == std::string::npos ? job.first : std::stoi(v.substr(dash + 1));
      } catch (const std::exception&) {
        bad_flag("--frames", "expected A-B or A, got '" + v + "'");
      }
    } else if (a[i] == "--out" && i + 1 < a.size()) {
      job.out = a[++i];
    } else if (!a[i].empty() && a[i][0] == '-') {
      bad_flag(a[i], "unknown flag (trc compare RESULT REFERENCE [--frames A-B] [--out DIR])");
    } else {
      pos.push_back(a[i]);
    }
  }
  if (pos.size() != 2) throw InputError("command line", "", "usage: trc compare RESULT REFERENCE [--frames A-B] [--out DIR]");
  job.result = pos[0];
  job.reference = pos[1];
  nlohmann::json s = compare_sequences(job);
  std::printf("%s", s["overall"].dump(2).c_str());
  std::printf("\n");
  return 0;
}

int cmd_info(const std::vector<std::string>& a) {
  if (a.size() != 2) throw InputError("command line", "", "usage: trc info SCENE");
  Args args;
  args.scene = a[1];
  Settings settings = make_settings(args);
  Job job = Job::from(settings);
  Scene scene = load_gltf(job.scene);
  std::printf("scene       %s\n", scene.file.c_str());
  std::printf("meshes      %zu primitives, %zu instances\n", scene.meshes.size(), scene.instances.size());
  std::printf("triangles   %zu (%zu emissive)\n", scene.triangle_count(), scene.emissive_triangle_count());
  std::printf("materials   %zu\n", scene.materials.size() - 1);  // the default is not the file's
  for (size_t i = 0; i + 1 < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    std::printf("  %-18s kd (%.3g %.3g %.3g) ks (%.3g %.3g %.3g) e %.3g%s%s\n", m.name.c_str(), m.kd.x,
                m.kd.y, m.kd.z, m.ks.x, m.ks.y, m.ks.z, m.exponent,
                m.is_emissive() ? " emissive" : "", m.base_color_texture >= 0 ? " textured" : "");
  }
  std::printf("lights      %zu punctual\n", scene.lights.size());
  static const char* types[] = {"point", "spot", "directional"};
  for (const PunctualLight& l : scene.lights)
    std::printf("  %-18s %s, node %s, %.4g %s\n", l.name.c_str(), types[int(l.type)],
                scene.nodes[size_t(l.node)].name.c_str(), luminance(l.intensity),
                l.type == LightType::Directional ? "W/m^2" : "W/sr");
  std::printf("cameras     %zu\n", scene.cameras.size());
  for (const CameraDesc& c : scene.cameras)
    std::printf("  %-18s node %s, yfov %.2f deg\n", c.name.c_str(),
                scene.nodes[size_t(c.node)].name.c_str(), c.yfov * 180 / kPi);
  std::set<int> animated;
  for (const Track& t : scene.tracks) animated.insert(t.node);
  std::printf("animated    %zu nodes", animated.size());
  for (int n : animated) std::printf(" %s", scene.nodes[size_t(n)].name.c_str());
  std::printf("\n");
  if (!scene.tracks.empty())
    std::printf("animation   %.3f s to %.3f s = frames %d-%d at %g fps\n", scene.anim_start,
                scene.anim_end, int(std::floor(scene.anim_start * job.fps + 1e-4)),
                int(std::ceil(scene.anim_end * job.fps - 1e-4)), job.fps);
  else
    std::printf("animation   none\n");
  std::printf("job         frames %d-%d, %dx%d, integrator %s\n", job.frame_start, job.frame_end,
              job.width, job.height, job.integrator.c_str());
  return 0;
}

}  // namespace

int run_cli(const std::vector<std::string>& a) {
  try {
    if (a.empty() || a[0] == "--help" || a[0] == "-h" || a[0] == "help") {
      std::printf("%s\nsettings (JSON pointer, type, default):\n%s", kUsage,
                  all_settings().help_text().c_str());
      return a.empty() ? 2 : 0;
    }
    if (a[0] == "render") return cmd_render(a);
    if (a[0] == "records") return cmd_records(a);
    if (a[0] == "compare") return cmd_compare(a);
    if (a[0] == "info") return cmd_info(a);
    throw InputError("command line", a[0], "unknown command (see trc --help)");
  } catch (const InputError& e) {
    log::error(e.what());
    return 2;
  } catch (const RenderError& e) {
    log::error(e.what());
    return 1;
  } catch (const std::exception& e) {
    log::error(std::string("render failed: ") + e.what());
    return 1;
  }
}

}  // namespace trc
