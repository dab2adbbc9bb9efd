#include "renderer/scene/gltf_precheck.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

#include "renderer/core/error.h"
#include "renderer/scene/json_syntax.h"

namespace trc {
namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;

uint32_t u32(const std::string& b, size_t at) {
  uint32_t v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

// GLB: 12-byte header (magic, version 2, total length), then chunks; the first is the JSON.
std::string glb_json(const std::string& b, const std::string& file) {
  if (b.size() < 20)
    throw InputError(file, "GLB header", "truncated (" + std::to_string(b.size()) + " bytes)");
  uint32_t version = u32(b, 4), length = u32(b, 8);
  if (version != 2)
    throw InputError(file, "GLB header", "version " + std::to_string(version) + ", expected 2");
  if (length != b.size())
    throw InputError(file, "GLB header",
                     "length " + std::to_string(length) + " but the file has " +
                         std::to_string(b.size()) + " bytes");
  uint32_t jlen = u32(b, 12), type = u32(b, 16);
  if (type != 0x4E4F534A) throw InputError(file, "GLB chunk 0", "is not the JSON chunk");
  if (jlen > b.size() - 20)
    throw InputError(file, "GLB chunk 0", "extends past the end of the file");
  size_t next = 20 + size_t(jlen);
  if (next < b.size()) {  // the optional BIN chunk
    if (b.size() - next < 8) throw InputError(file, "GLB chunk 1", "truncated header");
    uint32_t blen = u32(b, next);
    if (blen > b.size() - next - 8)
      throw InputError(file, "GLB chunk 1", "extends past the end of the file");
  }
  return b.substr(20, jlen);
}

// Field type rules. A path is a list of keys; "*" walks every element of an array.
enum class Kind { Index, Count, Number, Bool, String, Numbers, Indices, Object, Array };

struct Rule {
  const char* path;
  Kind kind;
  int size = 0;                // Numbers: exact element count (0 = any)
  const char* into = nullptr;  // Index, Indices: the array (a path from the top) indexed
};

const char* kind_text(Kind k) {
  switch (k) {
    case Kind::Index:
      return "an index (an integer >= 0)";
    case Kind::Count:
      return "an integer >= 0";
    case Kind::Number:
      return "a finite number";
    case Kind::Bool:
      return "true or false";
    case Kind::String:
      return "a string";
    case Kind::Numbers:
      return "an array of numbers";
    case Kind::Indices:
      return "an array of indices";
    case Kind::Object:
      return "an object";
    case Kind::Array:
      return "an array";
  }
  return "";
}

bool is_index(const Json& v) {
  return is_int32(v) && v.get<int64_t>() >= 0;
}

bool is_count(const Json& v) {  // byte offsets and lengths, counts: within 2^53, exact in a double
  if (v.is_number_unsigned()) return v.get<uint64_t>() <= (uint64_t(1) << 53);
  if (v.is_number_integer()) return v.get<int64_t>() >= 0;
  return false;
}

bool matches(const Json& v, const Rule& r) {
  switch (r.kind) {
    case Kind::Index:
      return is_index(v);
    case Kind::Count:
      return is_count(v);
    case Kind::Number:
      return v.is_number() && std::isfinite(v.get<double>());
    case Kind::Bool:
      return v.is_boolean();
    case Kind::String:
      return v.is_string();
    case Kind::Numbers:
      if (!v.is_array() || (r.size && v.size() != size_t(r.size))) return false;
      for (const Json& e : v)
        if (!e.is_number()) return false;
      return true;
    case Kind::Indices:
      if (!v.is_array()) return false;
      for (const Json& e : v)
        if (!is_index(e)) return false;
      return true;
    case Kind::Object:
      return v.is_object();
    case Kind::Array:
      return v.is_array();
  }
  return false;
}

const Rule kRules[] = {
    {"asset", Kind::Object},
    {"scene", Kind::Index, 0, "scenes"},
    {"scenes", Kind::Array},
    {"scenes/*/nodes", Kind::Indices, 0, "nodes"},
    {"nodes", Kind::Array},
    {"nodes/*", Kind::Object},
    {"nodes/*/translation", Kind::Numbers, 3},
    {"nodes/*/rotation", Kind::Numbers, 4},
    {"nodes/*/scale", Kind::Numbers, 3},
    {"nodes/*/matrix", Kind::Numbers, 16},
    {"nodes/*/weights", Kind::Numbers},
    {"nodes/*/mesh", Kind::Index, 0, "meshes"},
    {"nodes/*/camera", Kind::Index, 0, "cameras"},
    {"nodes/*/skin", Kind::Index, 0, "skins"},
    {"nodes/*/children", Kind::Indices, 0, "nodes"},
    {"nodes/*/name", Kind::String},
    {"nodes/*/extensions/KHR_lights_punctual/light", Kind::Index, 0,
     "extensions/KHR_lights_punctual/lights"},
    {"meshes", Kind::Array},
    {"meshes/*/primitives", Kind::Array},
    {"meshes/*/primitives/*/attributes", Kind::Object},
    {"meshes/*/primitives/*/attributes/*", Kind::Index, 0, "accessors"},
    {"meshes/*/primitives/*/indices", Kind::Index, 0, "accessors"},
    {"meshes/*/primitives/*/material", Kind::Index, 0, "materials"},
    {"meshes/*/primitives/*/mode", Kind::Count},
    {"accessors", Kind::Array},
    {"accessors/*/bufferView", Kind::Index, 0, "bufferViews"},
    {"accessors/*/byteOffset", Kind::Count},
    {"accessors/*/componentType", Kind::Count},
    {"accessors/*/count", Kind::Count},
    {"accessors/*/type", Kind::String},
    {"accessors/*/normalized", Kind::Bool},
    {"accessors/*/sparse/count", Kind::Count},
    {"accessors/*/sparse/indices/bufferView", Kind::Index, 0, "bufferViews"},
    {"accessors/*/sparse/indices/byteOffset", Kind::Count},
    {"accessors/*/sparse/indices/componentType", Kind::Count},
    {"accessors/*/sparse/values/bufferView", Kind::Index, 0, "bufferViews"},
    {"accessors/*/sparse/values/byteOffset", Kind::Count},
    {"bufferViews", Kind::Array},
    {"bufferViews/*/buffer", Kind::Index, 0, "buffers"},
    {"bufferViews/*/byteOffset", Kind::Count},
    {"bufferViews/*/byteLength", Kind::Count},
    {"bufferViews/*/byteStride", Kind::Count},
    {"buffers", Kind::Array},
    {"buffers/*/byteLength", Kind::Count},
    {"buffers/*/uri", Kind::String},
    {"materials", Kind::Array},
    {"materials/*/name", Kind::String},
    {"materials/*/doubleSided", Kind::Bool},
    {"materials/*/alphaMode", Kind::String},
    {"materials/*/alphaCutoff", Kind::Number},
    {"materials/*/emissiveFactor", Kind::Numbers, 3},
    {"materials/*/pbrMetallicRoughness/baseColorFactor", Kind::Numbers, 4},
    {"materials/*/pbrMetallicRoughness/metallicFactor", Kind::Number},
    {"materials/*/pbrMetallicRoughness/roughnessFactor", Kind::Number},
    {"materials/*/pbrMetallicRoughness/baseColorTexture/index", Kind::Index, 0, "textures"},
    {"materials/*/pbrMetallicRoughness/baseColorTexture/texCoord", Kind::Index},
    {"materials/*/extensions/KHR_materials_emissive_strength/emissiveStrength", Kind::Number},
    {"textures", Kind::Array},
    {"textures/*/source", Kind::Index, 0, "images"},
    {"textures/*/sampler", Kind::Index, 0, "samplers"},
    {"images", Kind::Array},
    {"images/*/uri", Kind::String},
    {"images/*/bufferView", Kind::Index, 0, "bufferViews"},
    {"samplers", Kind::Array},
    {"samplers/*/wrapS", Kind::Count},
    {"samplers/*/wrapT", Kind::Count},
    {"samplers/*/magFilter", Kind::Count},
    {"cameras", Kind::Array},
    {"cameras/*/type", Kind::String},
    {"cameras/*/perspective/yfov", Kind::Number},
    {"cameras/*/perspective/znear", Kind::Number},
    {"cameras/*/perspective/zfar", Kind::Number},
    {"cameras/*/perspective/aspectRatio", Kind::Number},
    {"extensions/KHR_lights_punctual/lights", Kind::Array},
    {"extensions/KHR_lights_punctual/lights/*/type", Kind::String},
    {"extensions/KHR_lights_punctual/lights/*/color", Kind::Numbers, 3},
    {"extensions/KHR_lights_punctual/lights/*/intensity", Kind::Number},
    {"extensions/KHR_lights_punctual/lights/*/range", Kind::Number},
    {"extensions/KHR_lights_punctual/lights/*/spot/innerConeAngle", Kind::Number},
    {"extensions/KHR_lights_punctual/lights/*/spot/outerConeAngle", Kind::Number},
    {"animations", Kind::Array},
    {"animations/*/channels", Kind::Array},
    {"animations/*/channels/*/sampler", Kind::Index},
    {"animations/*/channels/*/target/node", Kind::Index, 0, "nodes"},
    {"animations/*/channels/*/target/path", Kind::String},
    {"animations/*/samplers", Kind::Array},
    {"animations/*/samplers/*/input", Kind::Index, 0, "accessors"},
    {"animations/*/samplers/*/output", Kind::Index, 0, "accessors"},
    {"animations/*/samplers/*/interpolation", Kind::String},
    {"extensionsUsed", Kind::Array},
    {"extensionsRequired", Kind::Array},
};

std::vector<std::string> split(const char* path) {
  std::vector<std::string> out;
  std::string cur;
  for (const char* c = path; *c; ++c) {
    if (*c == '/')
      out.push_back(cur), cur.clear();
    else
      cur += *c;
  }
  out.push_back(cur);
  return out;
}

// The size of the array at `path` (from the top): 0 where it is absent, -1
// where it is not an array (its own type rule names that).
int64_t array_size(const Json& root, const char* path) {
  const Json* a = &root;
  for (const std::string& key : split(path)) {
    if (!a->is_object() || !a->contains(key)) return 0;
    a = &(*a)[key];
  }
  return a->is_array() ? int64_t(a->size()) : -1;
}

// An index (or each of an array of them) names an element of the rule's
// `into` array, of n elements: tinygltf's own message for one past the end
// names no place.
void check_range(const Json& v, const std::string& at, const Rule& r, int64_t n,
                 const std::string& file) {
  auto check = [&](const Json& e, const std::string& where) {
    int64_t i = e.get<int64_t>();
    if (i >= n)
      throw InputError(
          file, where,
          "index " + std::to_string(i) + ", but the file has " + std::to_string(n) + " " + r.into);
  };
  if (v.is_array()) {
    for (size_t i = 0; i < v.size(); ++i) check(v[i], at + "/" + std::to_string(i));
  } else {
    check(v, at);
  }
}

// Visits every value at `keys[k..]` below `v` (pointer `at`); absent fields
// are fine. `into_size`: array_size() of the rule's `into`.
void visit(const Json& v, const std::vector<std::string>& keys, size_t k, const std::string& at,
           const Rule& r, int64_t into_size, const std::string& file) {
  if (k == keys.size()) {
    if (!matches(v, r))
      throw InputError(file, at,
                       std::string("expected ") + kind_text(r.kind) + ", got " + v.dump());
    if (r.into && into_size >= 0) check_range(v, at, r, into_size, file);
    return;
  }
  if (keys[k] == "*") {
    if (v.is_array()) {
      for (size_t i = 0; i < v.size(); ++i)
        visit(v[i], keys, k + 1, at + "/" + std::to_string(i), r, into_size, file);
    } else if (v.is_object()) {
      for (auto it = v.begin(); it != v.end(); ++it)
        visit(*it, keys, k + 1, at + "/" + it.key(), r, into_size, file);
    }
    return;
  }
  if (!v.is_object() || !v.contains(keys[k])) return;
  visit(v[keys[k]], keys, k + 1, at + "/" + keys[k], r, into_size, file);
}

// The bytes a base64 data URI holds, from its text alone (tinygltf's own
// message for a bad one is the whole URI, with no place and no cause).
// The media types are the ones tinygltf reads as data (others it takes for
// file names); whitespace after the data is ignored, as tinygltf does.
uint64_t data_uri_bytes(const std::string& uri, const std::string& file, const std::string& where) {
  static const char* kTypes[] = {"application/octet-stream",
                                 "application/gltf-buffer",
                                 "image/jpeg",
                                 "image/png",
                                 "image/bmp",
                                 "image/gif",
                                 "text/plain"};
  size_t comma = uri.find(',');
  std::string head = uri.substr(0, comma == std::string::npos ? uri.size() : comma);
  bool known = false;
  for (const char* t : kTypes) known = known || head == "data:" + std::string(t) + ";base64";
  if (comma == std::string::npos || !known)
    throw InputError(file, where,
                     "a data URI '" + head.substr(0, 64) +
                         ",...' that trc cannot read (base64 of application/octet-stream, "
                         "application/gltf-buffer, image/jpeg, image/png, image/bmp, image/gif "
                         "or text/plain)");
  size_t end = uri.size();
  while (end > comma + 1 && std::isspace(static_cast<unsigned char>(uri[end - 1]))) --end;
  size_t n = end - comma - 1, pad = 0;
  for (size_t k = comma + 1; k < end; ++k) {
    char c = uri[k];
    bool ok = std::isalnum(static_cast<unsigned char>(c)) || c == '+' || c == '/';
    if (c == '=' && end - k <= 2) ok = true, ++pad;
    if (!ok || (pad && c != '='))
      throw InputError(file, where,
                       "data URI is not valid base64: character " + std::to_string(k - comma - 1) +
                           " of its data is " +
                           (std::isprint(static_cast<unsigned char>(c))
                                ? "'" + std::string(1, c) + "'"
                                : "byte " + std::to_string(int(uint8_t(c)))));
  }
  size_t len = n - pad;
  if (len % 4 == 1)
    throw InputError(file, where,
                     "data URI is not valid base64: its data is cut short (" + std::to_string(n) +
                         " characters)");
  return uint64_t(len / 4) * 3 + (len % 4 ? len % 4 - 1 : 0);
}

}  // namespace

std::string decode_uri(const std::string& s, const std::string& file, const std::string& where) {
  auto hex = [](char c) {
    if (c >= '0' && c <= '9') return c - '0';
    if (c >= 'a' && c <= 'f') return c - 'a' + 10;
    if (c >= 'A' && c <= 'F') return c - 'A' + 10;
    return -1;
  };
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '%') {
      out += s[i];
      continue;
    }
    int a = i + 1 < s.size() ? hex(s[i + 1]) : -1, b = i + 2 < s.size() ? hex(s[i + 2]) : -1;
    if (a < 0 || b < 0)
      throw InputError(file, where, "malformed percent-escape in URI '" + s + "'");
    out += char(a * 16 + b);
    i += 2;
  }
  return out;
}

GltfText precheck_gltf(const std::string& bytes, const std::string& file, const std::string& dir) {
  GltfText t;
  t.binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  t.json = t.binary ? glb_json(bytes, file) : bytes;
  check_json_syntax(t.json, file);
  Json j = Json::parse(t.json);
  if (!j.is_object())
    throw InputError(file, "", "not a glTF document (top level is not an object)");
  for (const Rule& r : kRules)
    visit(j, split(r.path), 0, "", r, r.into ? array_size(j, r.into) : 0, file);
  if (!j.contains("asset") || !j["asset"].contains("version") || !j["asset"]["version"].is_string())
    throw InputError(file, "/asset/version", "missing (every glTF 2.0 file has one)");
  std::string version = j["asset"]["version"];
  if (version.rfind("2.", 0) != 0)
    throw InputError(file, "/asset/version", "'" + version + "': this trc reads glTF 2.x");
  if (j["asset"].contains("minVersion")) {
    const Json& mv = j["asset"]["minVersion"];
    if (!mv.is_string() || mv.get<std::string>() != "2.0")
      throw InputError(file, "/asset/minVersion", mv.dump() + ": this trc reads glTF 2.0");
  }
  // Compressed geometry, before tinygltf trips over its accessors (they have
  // no bufferView): name the extension and what to do.
  if (j.contains("extensionsRequired") && j["extensionsRequired"].is_array())
    for (size_t i = 0; i < j["extensionsRequired"].size(); ++i) {
      const Json& e = j["extensionsRequired"][i];
      if (!e.is_string()) continue;
      std::string name = e.get<std::string>();
      if (name == "KHR_draco_mesh_compression" || name == "EXT_meshopt_compression" ||
          name == "KHR_meshopt_compression")
        throw InputError(file, "/extensionsRequired/" + std::to_string(i),
                         name +
                             " (compressed meshes) is not supported: decompress the file "
                             "first (e.g. gltf-transform copy)");
    }
  for (size_t i = 0; j.contains("bufferViews") && i < j["bufferViews"].size(); ++i) {
    const Json& bv = j["bufferViews"][i];
    if (bv.contains("byteStride")) {
      uint64_t s = bv["byteStride"].get<uint64_t>();
      if (s < 4 || s > 252 || s % 4)
        throw InputError(file, "/bufferViews/" + std::to_string(i) + "/byteStride",
                         "must be a multiple of 4 in [4, 252], got " + std::to_string(s));
    }
  }
  // Animation channels: tinygltf drops one that lacks a required field
  // without a word, and one without a target node.
  for (size_t a = 0; j.contains("animations") && a < j["animations"].size(); ++a) {
    const Json& an = j["animations"][a];
    t.untargeted_channels.emplace_back();
    if (!an.is_object() || !an.contains("channels")) continue;
    for (size_t c = 0; c < an["channels"].size(); ++c) {
      const Json& ch = an["channels"][c];
      std::string where = "/animations/" + std::to_string(a) + "/channels/" + std::to_string(c);
      if (!ch.is_object()) throw InputError(file, where, "not an object");
      for (const char* field : {"sampler", "target"})
        if (!ch.contains(field))
          throw InputError(file, where + "/" + field, "missing (every channel has one)");
      if (!ch["target"].is_object()) throw InputError(file, where + "/target", "not an object");
      if (!ch["target"].contains("path"))
        throw InputError(file, where + "/target/path", "missing (every channel target has one)");
      if (!ch["target"].contains("node")) t.untargeted_channels[a].push_back(c);
    }
  }
  for (const char* section : {"buffers", "images"}) {
    if (!j.contains(section)) continue;
    for (size_t i = 0; i < j[section].size(); ++i) {
      const Json& e = j[section][i];
      if (!e.is_object() || !e.contains("uri")) continue;
      std::string uri = e["uri"];
      std::string where = "/" + std::string(section) + "/" + std::to_string(i) + "/uri";
      if (uri.rfind("data:", 0) == 0) {
        uint64_t bytes = data_uri_bytes(uri, file, where);
        if (std::string(section) == "buffers" && e.contains("byteLength") &&
            e["byteLength"].get<uint64_t>() != bytes)
          throw InputError(file, "/buffers/" + std::to_string(i) + "/byteLength",
                           std::to_string(e["byteLength"].get<uint64_t>()) +
                               ", but its data URI holds " + std::to_string(bytes) + " bytes");
        continue;
      }
      fs::path p = fs::path(dir) / decode_uri(uri, file, where);
      std::error_code ec;
      if (!fs::is_regular_file(p, ec))
        throw InputError(file, where, "cannot read '" + p.string() + "' (not a file)");
    }
  }
  return t;
}

}  // namespace trc
