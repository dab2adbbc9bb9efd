// Render settings: a JSON file of known keys, each declared once (pointer,
// type, default, range, documentation) where the code that reads it lives.
// Unknown keys, wrong types and out-of-range values are InputErrors naming the
// file and the JSON pointer. CLI flags override values through set().
#pragma once

#include <array>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace trc {

using Json = nlohmann::json;

enum class SettingType { Bool, Int, Number, String, IntPair, IntOrString };

struct SettingSpec {
  std::string pointer;  // e.g. "/path/spp"
  SettingType type;
  Json default_value;   // null: required
  std::string doc;
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  std::vector<std::string> choices;  // allowed strings, when not empty

  SettingSpec(std::string p, SettingType t, Json def, std::string d,
              double lo = -std::numeric_limits<double>::infinity(),
              double hi = std::numeric_limits<double>::infinity(), std::vector<std::string> ch = {})
      : pointer(std::move(p)), type(t), default_value(std::move(def)), doc(std::move(d)), min(lo),
        max(hi), choices(std::move(ch)) {}
};

// The explicit list of every setting; modules append theirs at startup.
class SettingsRegistry {
 public:
  void add(SettingSpec spec);
  const SettingSpec* find(const std::string& pointer) const;
  const std::vector<SettingSpec>& all() const { return specs_; }
  // Every setting with type, default and doc, for --help and the README.
  std::string help_text() const;

 private:
  std::vector<SettingSpec> specs_;
};

// The job settings every integrator shares (scene, frames, camera, output...).
void add_render_settings(SettingsRegistry& reg, const std::vector<std::string>& integrators);

class Settings {
 public:
  // Defaults for everything in `reg` (which must outlive this); `file` names the origin.
  explicit Settings(const SettingsRegistry& reg, const std::string& file = "(defaults)");
  // Parses and validates a settings file.
  static Settings load(const SettingsRegistry& reg, const std::string& path);

  // Validated assignment; `origin` names the source in messages (file or "--flag").
  void set(const std::string& pointer, const Json& value, const std::string& origin);
  // From command-line text: parsed as JSON when it is valid JSON, else taken as a string.
  void set_text(const std::string& pointer, const std::string& text, const std::string& origin);

  bool get_bool(const std::string& p) const { return at(p).get<bool>(); }
  int get_int(const std::string& p) const { return at(p).get<int>(); }
  double get_number(const std::string& p) const { return at(p).get<double>(); }
  std::string get_string(const std::string& p) const { return at(p).get<std::string>(); }
  std::array<int, 2> get_int_pair(const std::string& p) const {
    return {at(p)[0].get<int>(), at(p)[1].get<int>()};
  }
  const Json& at(const std::string& pointer) const;

  const std::string& file() const { return file_; }
  std::string directory() const;  // the settings file's folder, for relative scene paths
  // Every value, as a nested JSON object (EXR metadata, cache headers).
  Json to_json() const;
  // Throws when a required setting (null default) is still unset.
  void require_complete() const;

 private:
  const SettingsRegistry* reg_;
  std::string file_;
  std::map<std::string, Json> values_;  // pointer -> value
};

}  // namespace trc
