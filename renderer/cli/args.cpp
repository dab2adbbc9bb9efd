#include "renderer/cli/args.h"

#include <filesystem>

#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"

namespace trc {

[[noreturn]] void bad_flag(const std::string& flag, const std::string& what) {
  throw InputError("command line", flag, what);
}

int parse_whole(const std::string& flag, const std::string& v, int min) {
  try {
    size_t used = 0;
    int n = std::stoi(v, &used);
    if (used == v.size() && n >= min) return n;
  } catch (const std::exception&) {
  }
  bad_flag(flag, std::string(min == 1 ? "expected a positive whole number"
                             : min == std::numeric_limits<int>::min()
                                 ? "expected a whole number"
                                 : "expected a whole number >= " + std::to_string(min)) +
                     ", got '" + v + "'");
}

std::pair<int, int> parse_frame_range(const std::string& flag, const std::string& v) {
  size_t dash = v.find('-', 1);
  try {
    size_t used = 0;
    int s = std::stoi(v, &used);
    if (dash == std::string::npos) {
      if (used != v.size()) throw std::invalid_argument(v);
      return {s, s};
    }
    size_t used2 = 0;
    int e = std::stoi(v.substr(dash + 1), &used2);
    if (used != dash || dash + 1 + used2 != v.size()) throw std::invalid_argument(v);
    return {s, e};
  } catch (const std::exception&) {
    bad_flag(flag, "expected A-B or A, got '" + v + "'");
  }
}

RenderArgs parse_render_args(const std::vector<std::string>& a, size_t start) {
  RenderArgs out;
  auto value = [&](size_t& i) -> std::string {
    if (i + 1 >= a.size()) bad_flag(a[i], "needs a value");
    return a[++i];
  };
  for (size_t i = start; i < a.size(); ++i) {
    const std::string& f = a[i];
    if (f == "--frames") {
      auto [s, e] = parse_frame_range(f, value(i));
      out.sets.push_back({"/frames/start", std::to_string(s)});
      out.sets.push_back({"/frames/end", std::to_string(e)});
    } else if (f == "--integrator") {
      out.sets.push_back({"/integrator", value(i)});
    } else if (f == "--gather") {
      out.sets.push_back({"/ic/gather", value(i)});
    } else if (f == "--spp") {
      out.sets.push_back({"/spp", value(i)});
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
      if (eq == std::string::npos || v[0] != '/')
        bad_flag(f, "expected /POINTER=VALUE, got '" + v + "'");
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

namespace {
bool is_gltf(const std::string& p) {
  std::string ext = std::filesystem::path(p).extension().string();
  return ext == ".gltf" || ext == ".glb";
}
}  // namespace

Settings make_settings(const RenderArgs& args) {
  Settings s = is_gltf(args.scene) ? Settings(all_settings(), args.scene)
                                   : Settings::load(all_settings(), args.scene);
  if (is_gltf(args.scene))
    s.set("/scene", std::filesystem::path(args.scene).filename().string(), "command line");
  for (const auto& [p, v] : args.sets) s.set_text(p, v, "command line");
  return s;
}

}  // namespace trc
