#include "renderer/render/job.h"

#include <unistd.h>

#include <cmath>
#include <filesystem>

#include "renderer/core/error.h"
#include "renderer/film/image_io.h"
#include "renderer/render/environment.h"
#include "renderer/scene/gltf_loader.h"

namespace trc {

void add_render_settings(SettingsRegistry& reg, const std::vector<std::string>& integrators) {
  using T = SettingType;
  reg.add({"/scene", T::String, nullptr,
           "glTF 2.0 file (.gltf or .glb), relative to the settings file's folder"});
  reg.add({"/resolution", T::IntPair, Json::array({320, 240}), "image width and height in pixels",
           1, 16384});
  reg.add({"/frames/start", T::Int, 0, "first frame to render (inclusive)", 0, 1e7});
  reg.add({"/frames/end", T::Int, 0, "last frame to render (inclusive, >= start)", 0, 1e7});
  reg.add({"/fps", T::Number, 24, "frames per second: frame f shows the scene at time f / fps",
           1e-3, 1e4});
  reg.add({"/camera", T::IntOrString, 0,
           "camera: index among the scene's camera nodes (glTF order) or camera/node name"});
  reg.add({"/animation", T::IntOrString, "",
           "animation clip: index among the file's animations or its name; \"\" plays every "
           "clip (with a warning when several drive the same node)"});
  reg.add({"/integrator", T::String, "path", "light transport algorithm", -INFINITY, INFINITY,
           integrators});
  reg.add({"/seed", T::Int, 0, "random seed of every sample stream", 0, 2147483647});
  reg.add({"/spp", T::Int, 16,
           "camera samples per pixel, for every integrator: each sample is shaded at its own hit "
           "(the caches "
           "interpolate their records there)",
           1, 1 << 20});
  reg.add({"/sampler/kind",
           T::String,
           "sobol",
           "camera sample streams: 'sobol' (Owen-scrambled (0,2)-sequence per dimension pair: "
           "stratified "
           "pixel jitter, light points and BSDF directions) or 'random' (independent numbers, for "
           "comparison)",
           -INFINITY,
           INFINITY,
           {"sobol", "random"}});
  reg.add({"/sampler/same_every_frame", T::Bool, true,
           "every frame draws the same sample sequence per pixel (as Cycles' non-animated seed): "
           "what does "
           "not change stays the same from frame to frame, so noise does not flicker; each frame "
           "alone is as "
           "accurate"});
  reg.add({"/lights/pick",
           T::String,
           "facing",
           "how a shading point picks the emitter (emissive triangle) it samples: 'facing' (in "
           "proportion to power, but a one-sided emitter drawn for a point that sees its back "
           "gives the sample to its partner, the triangle of its mesh facing most nearly the "
           "other way: a closed lamp's far side to its near side; the picks change only where a "
           "point crosses a triangle's plane, so noise stays put from frame to frame), 'power' "
           "(in proportion to power alone: the same pick at every point) or 'tree' (a tree of "
           "light bounds: in proportion to what each can send to that point, near and facing it "
           "first; for many lights spread out, where it takes several times fewer samples; it "
           "costs a walk of the tree per sample, and its picks move with the point, so the noise "
           "flickers more)",
           -INFINITY,
           INFINITY,
           {"tree", "facing", "power"}});
  reg.add({"/lights/emitter_scene", T::Bool, true,
           "the emissive meshes also in a ray-tracing scene of their own: a BSDF ray that can "
           "only gather emission (a path's last, the caches' camera samples' MIS ray, and the "
           "BSDF half of a kept glossy hit's direct light) meets the emitters there, then one "
           "shadow ray up to the emitter it met (or toward the sky where it met none and the sky "
           "was sampled), instead of a closest hit in the whole scene; the same light (except "
           "between coincident surfaces) for less time (false: for comparison)"});
  reg.add({"/lights/sampling",
           T::String,
           "solid_angle",
           "where a light sample lands on the picked emitter triangle: 'solid_angle' (uniformly "
           "over the directions it fills as seen from the shading point, so a point close to a "
           "big lamp gets no spikes from its near edge or grazing parts; points farther from a "
           "triangle's bounding sphere than two reaches (about its size), triangles under 3e-4 sr, "
           "and points almost on one (over 6.22 sr) sample its area, where "
           "the two hardly differ and area costs less) or 'area' (uniformly over its surface, "
           "for comparison)",
           -INFINITY,
           INFINITY,
           {"solid_angle", "area"}});
  reg.add(
      {"/threads", T::Int, 0, "worker threads (0 = all cores); never changes the pixels", 0, 1024});
  reg.add({"/output/path", T::String, "out/frame.####.exr",
           "EXR path pattern, relative to the working directory; a run of '#' is the zero-padded "
           "frame number"});
  reg.add({"/output/pixel",
           T::String,
           "half",
           "EXR pixel type",
           -INFINITY,
           INFINITY,
           {"half", "float"}});
  reg.add({"/output/preview", T::Bool, true,
           "also write a PNG preview per frame (display transform through OCIO)"});
  reg.add(
      {"/limits/memory_gb", T::Number, 0,
       "memory a render may use, in GiB (0 = 80% of this machine's physical memory): a job whose "
       "estimate (film, EXR buffer, G-buffers) is above it is refused before anything is "
       "allocated; trc's kept gather hits are held to what it leaves (the frame that would pass "
       "it stops the job)",
       0, 1e6});
  add_environment_settings(reg);
  reg.add({"/output/resume", T::Bool, false,
           "skip frames whose EXR already exists (a finished frame is never rewritten)"});
}

Job Job::from(const Settings& s) {
  s.require_complete();
  Job j;
  j.settings_file = s.file();
  std::filesystem::path scene = s.get_string("/scene");
  j.scene = scene.is_absolute() ? scene.string()
                                : (std::filesystem::path(s.directory()) / scene).string();
  auto res = s.get_int_pair("/resolution");
  j.width = res[0];
  j.height = res[1];
  j.frame_start = s.get_int("/frames/start");
  j.frame_end = s.get_int("/frames/end");
  if (j.frame_end < j.frame_start)
    throw InputError(
        s.file(), "/frames",
        "empty frame range " + std::to_string(j.frame_start) + "-" + std::to_string(j.frame_end));
  j.fps = s.get_number("/fps");
  j.camera = s.at("/camera");
  j.animation = s.at("/animation");
  j.integrator = s.get_string("/integrator");
  j.seed = uint64_t(s.get_int("/seed"));
  j.threads = s.get_int("/threads");
  j.light_pick = s.get_string("/lights/pick");
  j.light_sampling = s.get_string("/lights/sampling");
  j.emitter_scene = s.get_bool("/lights/emitter_scene");
  j.output = s.get_string("/output/path");
  size_t hashes = j.output.find('#');
  if (hashes == std::string::npos && j.frame_count() > 1)
    throw InputError(s.file(), "/output/path",
                     "needs a run of '#' for the frame number when rendering several frames");
  if (j.output.size() < 4 || j.output.substr(j.output.size() - 4) != ".exr")
    throw InputError(s.file(), "/output/path", "must end in .exr");
  j.half = s.get_string("/output/pixel") == "half";
  j.preview = s.get_bool("/output/preview");
  j.resume = s.get_bool("/output/resume");
  j.memory_limit_gb = s.get_number("/limits/memory_gb");
  return j;
}

Scene load_scene(const Job& job) {
  Scene scene = load_gltf(job.scene);
  scene.select_clip(job.animation, job.settings_file);
  return scene;
}

uint64_t Job::memory_limit_bytes() const {
  if (memory_limit_gb > 0) return uint64_t(memory_limit_gb * double(uint64_t(1) << 30));
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGE_SIZE);
  return pages > 0 && page > 0 ? uint64_t(double(pages) * double(page) * 0.8) : uint64_t(8) << 30;
}

std::string Job::frame_path(int frame) const {
  return pattern_path(output, frame);
}

std::string Job::preview_path(int frame) const {
  std::string p = frame_path(frame);
  return p.substr(0, p.size() - 4) + ".png";
}

}  // namespace trc
