// The render flags shared by `trc render`, `trc records` and `trc farm`:
// each flag is a settings override, applied on top of the settings file.
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "renderer/render/settings.h"

namespace trc {

struct RenderArgs {
  std::string scene;
  std::vector<std::pair<std::string, std::string>>
      sets;  // pointer, text ("@spp": the integrator's spp)
  bool plain = false;
};

[[noreturn]] void bad_flag(const std::string& flag, const std::string& what);

// a[start..]: SCENE and render flags (see trc --help). InputError on a bad flag.
RenderArgs parse_render_args(const std::vector<std::string>& a, size_t start);

// A whole number (all of v), at least `min`; InputError naming `flag` otherwise.
int parse_whole(const std::string& flag, const std::string& v,
                int min = std::numeric_limits<int>::min());

// "A-B" or "A" into a range; InputError naming `flag` otherwise.
std::pair<int, int> parse_frame_range(const std::string& flag, const std::string& v);

// The settings file (or a glTF with default settings) with the flags applied.
Settings make_settings(const RenderArgs& args);

}  // namespace trc
