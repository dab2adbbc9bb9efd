#include "renderer/cli/cli.h"

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <set>
#include <tuple>

#include "integrators/irradiance_cache.h"
#include "integrators/registry.h"
#include "integrators/temporal_cache.h"
#include "renderer/cli/args.h"
#include "renderer/cli/bench_cli.h"
#include "renderer/cli/farm_cli.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/core/parallel.h"
#include "renderer/film/compare.h"
#include "renderer/gpu/gl_context.h"
#include "renderer/render/session.h"
#include "renderer/scene/gltf_loader.h"

namespace trc {
namespace {

const char* kUsage = R"(trc: temporal radiance caching renderer

usage:
  trc render SCENE [flags]     render a frame range to OpenEXR (+ PNG previews)
  trc records SCENE [flags]    temporal cache: the record pass alone, writing its cache file
                               (/trc/cache_file); render shades from one with --cache FILE
  trc info [SCENE]             what the scene holds, and whether a GPU context (for --gather gpu)
                               can be made here, with which renderer
  trc compare RESULT REFERENCE [--frames A-B] [--out DIR]
                               error and flicker of a sequence (or frame) against a reference;
                               heat maps, side-by-side images and DIR/summary.json
  trc bench [quick|full] [--out DIR] [--refs DIR] [--scenes a,b] [--resolution WxH] [--frames N]
                               the paper's tables for our scenes against path-traced references
                               (kept in --refs), a markdown summary, DIR/summary.json and a
                               self-contained DIR/report.html
  trc report DIR               rewrite DIR/report.html from DIR/summary.json
  trc farm submit|status|check|cancel ...
                               a shot on a Slurm farm: record job, shading array, final check
                               (trc farm --help)
  trc --help                   this text, with every setting

SCENE is a render-settings file (.json) or a glTF file (.gltf/.glb, with default settings).

render flags (each overrides the settings file):
  --frames A-B | A          frame range (/frames/start, /frames/end)
  --integrator NAME         /integrator
  --spp N                   /spp
  --gather octree|splat|gpu /ic/gather (how the cache gathers records; gpu: OpenGL through EGL)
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

int cmd_render(const std::vector<std::string>& a) {
  RenderArgs args = parse_render_args(a, 1);
  Settings settings = make_settings(args);
  Job job = Job::from(settings);
  Scene scene = load_scene(job);
  auto integrator = create_integrator(settings);
  Session session(scene, job, settings);
  log::info("rendering " + job.scene + " frames " + std::to_string(job.frame_start) + "-" +
            std::to_string(job.frame_end) + " with " + integrator->name() + " to " + job.output);
  session.run(*integrator, args.plain);
  return 0;
}

int cmd_records(const std::vector<std::string>& a) {
  RenderArgs args = parse_render_args(a, 1);
  Settings settings = make_settings(args);
  if (settings.get_string("/integrator") != "trc" ||
      settings.get_string("/trc/gradients") != "interpolated")
    throw InputError(settings.file(), "/integrator",
                     "trc records needs the trc integrator with /trc/gradients = interpolated");
  Job job = Job::from(settings);
  Scene scene = load_scene(job);
  TemporalParams tp = trc_params(settings, job);
  // The radiance records too when the job asks for them, as `trc render`
  // would make them: else its file would not serve that render.
  TemporalCacheIntegrator trc(ic_params(settings, settings.get_bool("/trc/radiance")), tp);
  Session session(scene, job, settings);
  session.check_memory(trc);
  ThreadLimit limit(job.threads);
  log::info("record pass over frames " + std::to_string(job.frame_start) + "-" +
            std::to_string(job.frame_end) + " of " + job.scene);
  trc.record_pass(job.frame_start, job.frame_end, [&](int f) { return session.frame(f); });
  log::info("wrote " + std::to_string(trc.versions().size()) + " record versions to " +
            tp.cache_out);
  return 0;
}

int cmd_compare(const std::vector<std::string>& a) {
  CompareJob job;
  std::vector<std::string> pos;
  bool frames = false;
  for (size_t i = 1; i < a.size(); ++i) {
    if (a[i] == "--frames" && i + 1 < a.size()) {
      std::tie(job.first, job.last) = parse_frame_range("--frames", a[++i]);
      frames = true;
    } else if (a[i] == "--out" && i + 1 < a.size()) {
      job.out = a[++i];
    } else if (!a[i].empty() && a[i][0] == '-') {
      bad_flag(a[i], "unknown flag (trc compare RESULT REFERENCE [--frames A-B] [--out DIR])");
    } else {
      pos.push_back(a[i]);
    }
  }
  if (pos.size() != 2)
    throw InputError("command line", "",
                     "usage: trc compare RESULT REFERENCE [--frames A-B] [--out DIR]");
  job.result = pos[0];
  job.reference = pos[1];
  // A sequence without a range would silently compare frame 0 alone.
  if (!frames &&
      (job.result.find('#') != std::string::npos || job.reference.find('#') != std::string::npos))
    throw InputError("command line", "--frames",
                     "comparing sequences needs --frames A-B (the frames that must all exist)");
  nlohmann::json s = compare_sequences(job);
  std::printf("%s", s["overall"].dump(2).c_str());
  std::printf("\n");
  return 0;
}

int cmd_info(const std::vector<std::string>& a) {
  if (a.size() > 2) throw InputError("command line", "", "usage: trc info [SCENE]");
  // The GPU splat's context: made and released, so this says what a render would get.
  std::string gpu = gpu::describe();
  if (a.size() == 1) {
    std::printf("gpu         %s\n", gpu.c_str());
    return 0;
  }
  RenderArgs args;
  args.scene = a[1];
  Settings settings = make_settings(args);
  Job job = Job::from(settings);
  Scene scene = load_scene(job);
  std::printf("scene       %s\n", scene.file.c_str());
  std::printf("meshes      %zu primitives, %zu instances\n", scene.meshes.size(),
              scene.instances.size());
  std::printf("triangles   %zu (%zu emissive)\n", scene.triangle_count(),
              scene.emissive_triangle_count());
  std::printf("materials   %zu\n", scene.materials.size() - 1);  // the default is not the file's
  for (size_t i = 0; i + 1 < scene.materials.size(); ++i) {
    const Material& m = scene.materials[i];
    std::printf("  %-18s kd (%.3g %.3g %.3g) ks (%.3g %.3g %.3g) e %.3g%s%s\n", m.name.c_str(),
                m.kd.x, m.kd.y, m.kd.z, m.ks.x, m.ks.y, m.ks.z, m.exponent,
                m.is_emissive() ? " emissive" : "", m.base_color.valid() ? " textured" : "");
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
  std::printf("gpu         %s\n", gpu.c_str());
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
    if (a[0] == "farm") return cmd_farm(a);
    if (a[0] == "bench") return cmd_bench(a);
    if (a[0] == "report") return cmd_report(a);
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
