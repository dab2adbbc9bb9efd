// The job every integrator shares, read from Settings: what to render, which
// frames, where the frames go. Each setting is declared (and documented) in
// job.cpp's add_render_settings().
#pragma once

#include <cstdint>
#include <string>

#include "renderer/render/settings.h"

namespace trc {

struct Job {
  std::string settings_file;
  std::string scene;  // glTF path, resolved against the settings file's folder
  int width = 320, height = 240;
  int frame_start = 0, frame_end = 0;  // inclusive
  double fps = 24;
  Json camera;     // index or name
  Json animation;  // clip index or name; "" for every clip
  std::string integrator;
  uint64_t seed = 0;
  int threads = 0;
  std::string light_pick = "facing";           // /lights/pick: "facing", "power" or "tree"
  std::string light_sampling = "solid_angle";  // /lights/sampling: "solid_angle" or "area"
  bool emitter_scene = true;                   // /lights/emitter_scene
  std::string output;          // path pattern with a run of '#' for the frame number
  bool half = true;            // EXR pixel type
  bool preview = true;         // PNG beside each EXR
  bool resume = false;         // skip frames whose EXR exists
  double memory_limit_gb = 0;  // /limits/memory_gb (0 = 80% of physical memory)
  uint64_t memory_limit_bytes() const;

  static Job from(const Settings& s);
  float time_of(int frame) const { return float(frame / fps); }
  int frame_count() const { return frame_end - frame_start + 1; }
  // The output path of a frame: the '#' run replaced by the zero-padded number.
  std::string frame_path(int frame) const;
  std::string preview_path(int frame) const;
};

// The job's scene: its glTF file, with the job's animation clip chosen.
class Scene;
Scene load_scene(const Job& job);

}  // namespace trc
