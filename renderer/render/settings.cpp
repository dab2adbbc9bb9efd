#include "renderer/render/settings.h"

#include <cmath>
#include <cstdint>
#include <sstream>

#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/scene/json_syntax.h"

namespace trc {

void SettingsRegistry::add(SettingSpec spec) {
  specs_.push_back(std::move(spec));
}

const SettingSpec* SettingsRegistry::find(const std::string& pointer) const {
  for (const SettingSpec& s : specs_)
    if (s.pointer == pointer) return &s;
  return nullptr;
}

namespace {

const char* type_name(SettingType t) {
  switch (t) {
    case SettingType::Bool:
      return "bool";
    case SettingType::Int:
      return "int";
    case SettingType::Number:
      return "number";
    case SettingType::String:
      return "string";
    case SettingType::IntPair:
      return "[int, int]";
    case SettingType::IntOrString:
      return "int or string";
  }
  return "";
}

bool in_range(const SettingSpec& s, double v) {
  return v >= s.min && v <= s.max;
}

std::string range_text(const SettingSpec& s) {
  std::ostringstream o;
  o.precision(12);
  if (std::isfinite(s.min) && std::isfinite(s.max))
    o << "in [" << s.min << ", " << s.max << "]";
  else if (std::isfinite(s.min))
    o << ">= " << s.min;
  else if (std::isfinite(s.max))
    o << "<= " << s.max;
  return o.str();
}

// Checks a value against its spec; returns an error text, or "" when valid.
std::string validate(const SettingSpec& s, const Json& v) {
  switch (s.type) {
    case SettingType::Bool:
      if (!v.is_boolean()) return "expected true or false";
      return "";
    case SettingType::Int:
      if (!is_int32(v)) return "expected an integer";
      if (!in_range(s, v.get<double>())) return "must be " + range_text(s);
      return "";
    case SettingType::Number:
      if (!v.is_number() || !std::isfinite(v.get<double>())) return "expected a finite number";
      if (!in_range(s, v.get<double>())) return "must be " + range_text(s);
      return "";
    case SettingType::String:
      if (!v.is_string()) return "expected a string";
      if (!s.choices.empty()) {
        for (const std::string& c : s.choices)
          if (c == v.get<std::string>()) return "";
        std::string all;
        for (const std::string& c : s.choices) all += (all.empty() ? "" : ", ") + c;
        return "'" + v.get<std::string>() + "' is not one of: " + all;
      }
      return "";
    case SettingType::IntPair:
      if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() ||
          !v[1].is_number_integer() || !is_int32(v[0]) || !is_int32(v[1]))
        return "expected [int, int]";
      if (!in_range(s, v[0].get<double>()) || !in_range(s, v[1].get<double>()))
        return "each must be " + range_text(s);
      return "";
    case SettingType::IntOrString:
      if (is_int32(v) && v.get<int64_t>() >= 0) return "";
      if (v.is_string()) return "";
      return "expected an index >= 0 or a name";
  }
  return "";
}

// Leaves of a JSON object as (pointer, value); a key that names a setting is a
// leaf even when its value is an array or object.
void flatten(const Json& j, const std::string& prefix,
             std::vector<std::pair<std::string, Json>>& out, const SettingsRegistry& reg) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    std::string p = prefix + "/" + it.key();
    if (it->is_object() && !reg.find(p))
      flatten(*it, p, out, reg);
    else
      out.emplace_back(p, *it);
  }
}

std::string nearest(const std::string& p, const SettingsRegistry& reg) {
  // Suggest a known key by edit distance, for typos in farm jobs.
  auto dist = [](const std::string& a, const std::string& b) {
    std::vector<size_t> d(b.size() + 1);
    for (size_t j = 0; j <= b.size(); ++j) d[j] = j;
    for (size_t i = 1; i <= a.size(); ++i) {
      size_t prev = d[0];
      d[0] = i;
      for (size_t j = 1; j <= b.size(); ++j) {
        size_t cur = d[j];
        d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] != b[j - 1])});
        prev = cur;
      }
    }
    return d[b.size()];
  };
  std::string best;
  size_t bd = 4;
  for (const SettingSpec& s : reg.all()) {
    size_t d = dist(p, s.pointer);
    if (d < bd) bd = d, best = s.pointer;
  }
  return best;
}

}  // namespace

std::string SettingsRegistry::help_text() const {
  std::ostringstream o;
  for (const SettingSpec& s : specs_) {
    o << "  " << s.pointer << "  (" << type_name(s.type);
    if (!s.default_value.is_null())
      o << ", default " << s.default_value.dump();
    else
      o << ", required";
    std::string r = range_text(s);
    if (!r.empty()) o << ", " << r;
    if (!s.choices.empty()) {
      o << ", one of:";
      for (const std::string& c : s.choices) o << " " << c;
    }
    o << ")\n      " << s.doc << "\n";
  }
  return o.str();
}

Settings::Settings(const SettingsRegistry& reg, const std::string& file) : reg_(&reg), file_(file) {
  for (const SettingSpec& s : reg.all()) values_[s.pointer] = s.default_value;
}

Settings Settings::load(const SettingsRegistry& reg, const std::string& path) {
  std::string text = read_input_file(path, kMaxJsonFileBytes, "settings file");
  check_json_syntax(text, path);  // also bounds the nesting that flatten() recurses through
  Json j = Json::parse(text);
  if (!j.is_object()) throw InputError(path, "", "the top level must be a JSON object");
  Settings s(reg, path);
  std::vector<std::pair<std::string, Json>> leaves;
  flatten(j, "", leaves, reg);
  for (auto& [p, v] : leaves) s.set(p, v, path);
  return s;
}

void Settings::set(const std::string& pointer, const Json& value, const std::string& origin) {
  const SettingSpec* spec = reg_->find(pointer);
  // Settings that moved: name the new place rather than a near miss.
  static const std::map<std::string, std::string> moved = {
      {"/path/spp", "/spp"},
      {"/ic/spp", "/spp"},
      {"/path/same_samples_every_frame", "/sampler/same_every_frame"}};
  if (!spec && moved.count(pointer))
    throw InputError(origin, pointer,
                     "setting moved to " + moved.at(pointer) + " (one count for every integrator)");
  if (!spec) {
    std::string hint = nearest(pointer, *reg_);
    throw InputError(origin, pointer,
                     "unknown setting" + (hint.empty() ? "" : " (did you mean " + hint + "?)"));
  }
  std::string err = validate(*spec, value);
  if (!err.empty()) throw InputError(origin, pointer, err + ", got " + value.dump());
  values_[pointer] = value;
}

void Settings::set_text(const std::string& pointer, const std::string& text,
                        const std::string& origin) {
  Json v;
  try {
    v = Json::parse(text);
  } catch (const Json::parse_error&) {
    v = text;
  }
  const SettingSpec* spec = reg_->find(pointer);
  if (spec && spec->type == SettingType::String && !v.is_string()) v = text;
  set(pointer, v, origin);
}

const Json& Settings::at(const std::string& pointer) const {
  auto it = values_.find(pointer);
  TRC_CHECK(it != values_.end(), "setting " + pointer + " is not registered");
  return it->second;
}

std::string Settings::directory() const {
  size_t slash = file_.find_last_of('/');
  return slash == std::string::npos ? "." : file_.substr(0, slash);
}

Json Settings::to_json() const {
  Json j = Json::object();
  for (const auto& [p, v] : values_) j[Json::json_pointer(p)] = v;
  return j;
}

void Settings::require_complete() const {
  for (const auto& [p, v] : values_)
    if (v.is_null()) throw InputError(file_, p, "required setting is missing");
}

}  // namespace trc
