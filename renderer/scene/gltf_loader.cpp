#include "renderer/scene/gltf_loader.h"

#include <Imath/ImathBox.h>
#include <tiny_gltf.h>

#include <filesystem>
#include <functional>
#include <map>
#include <set>

#include "renderer/core/error.h"
#include "renderer/core/files.h"
#include "renderer/core/log.h"
#include "renderer/scene/deform.h"
#include "renderer/scene/gltf_accessor.h"
#include "renderer/scene/gltf_precheck.h"
#include "renderer/scene/tangents.h"

namespace trc {
namespace {

namespace fs = std::filesystem;
using tinygltf::Value;

std::string str(size_t i) {
  return std::to_string(i);
}
std::string str(int i) {
  return std::to_string(i);
}

// tinygltf's messages quote whole data URIs (a 400 KB line for a 400 KB
// buffer) and run over lines: each URI cut to its head and length, one line.
std::string tidy_message(const std::string& m) {
  std::string out;
  for (size_t i = 0; i < m.size();) {
    if (m.compare(i, 5, "data:") == 0) {
      size_t e = i;
      while (e < m.size() && m[e] != ' ' && m[e] != '\'' && m[e] != '"' && m[e] != '\n') ++e;
      if (e - i > 64) {
        out += m.substr(i, 40) + "... (" + std::to_string(e - i) + " characters)";
        i = e;
        continue;
      }
    }
    out += m[i] == '\n' ? ' ' : m[i];
    ++i;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

// Images are read by OIIO's TextureSystem, not decoded by tinygltf. An
// embedded one (bufferView or data URI: tinygltf leaves its uri empty) has its
// bytes kept, per image index, for TextureSet::add_memory.
using EmbeddedImages = std::map<int, std::vector<unsigned char>>;
bool keep_image_undecoded(tinygltf::Image* image, const int index, std::string*, std::string*, int,
                          int, const unsigned char* bytes, int size, void* user) {
  // A bufferView image's pointer is not bound-checked by tinygltf: its bytes
  // are taken later (view_bytes), after the view is checked against its buffer.
  if (image->uri.empty() && image->bufferView < 0 && bytes && size > 0)
    (*static_cast<EmbeddedImages*>(user))[index].assign(bytes, bytes + size);
  return true;
}

bool is_data_uri(const std::string& uri) {
  return uri.rfind("data:", 0) == 0;
}

// tinygltf reads buffers through these: only regular files, at most
// kMaxBinaryFileBytes (a uri "." would otherwise be read as a folder of 2^63 bytes).
bool file_exists(const std::string& path, void*) {
  std::error_code
      ec;  // a name too long for the OS is "no such file", not an exception through tinygltf
  return fs::is_regular_file(path, ec);
}
std::string expand_path(const std::string& path, void*) {
  return path;
}
bool read_whole_file(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void*) {
  try {
    std::string b = read_input_file(path, kMaxBinaryFileBytes, "glTF buffer");
    out->assign(b.begin(), b.end());
    return true;
  } catch (const InputError& e) {
    if (err) *err += e.what();
    return false;
  }
}
bool write_whole_file(std::string*, const std::string&, const std::vector<unsigned char>&, void*) {
  return false;
}

// Emitted radiance (and punctual W/sr) bound: a sun-lit scene's lamps are many
// orders below it, and power sums over huge emitters stay finite in float.
constexpr float kMaxEmission = 1e12f;

bool all_finite(const std::vector<double>& v) {
  for (double d : v)
    if (!std::isfinite(d)) return false;
  return true;
}

Color rgb(const std::vector<double>& v, Color fallback) {
  return v.size() >= 3 ? Color(float(v[0]), float(v[1]), float(v[2])) : fallback;
}

const std::set<std::string> kMaterialExtensions = {"KHR_materials_emissive_strength",
                                                   "KHR_materials_specular", "KHR_materials_ior"};

class Loader {
 public:
  Loader(const std::string& path) : path_(path), dir_(fs::path(path).parent_path()) {}

  Scene load() {
    tinygltf::TinyGLTF gltf;
    gltf.SetImageLoader(keep_image_undecoded, &embedded_);
    gltf.SetFsCallbacks({file_exists, expand_path, read_whole_file, write_whole_file, nullptr});
    std::string err, warn;
    std::string bytes =
        read_input_file(path_, uint64_t(1) << 31, "glTF file");  // tinygltf takes 32-bit sizes
    GltfText text = precheck_gltf(bytes, path_, dir_.string());
    untargeted_ = text.untargeted_channels;
    bool ok;
    std::string base = dir_.empty() ? "." : dir_.string();
    if (text.binary) {
      ok = gltf.LoadBinaryFromMemory(&m_, &err, &warn,
                                     reinterpret_cast<const unsigned char*>(bytes.data()),
                                     unsigned(bytes.size()), base);
    } else {
      ok = gltf.LoadASCIIFromString(&m_, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
    }
    if (!warn.empty()) log::warn(path_ + ": " + tidy_message(warn));
    if (!ok) throw InputError(path_, "", err.empty() ? "cannot load glTF" : tidy_message(err));

    scene_.file = path_;
    try {
      check_extensions();
      load_materials();
      load_meshes();
      load_cameras_and_lights();
      load_skins();
      load_nodes();
      load_animations();
      finish();
    } catch (...) {
      warn_skipped();  // what was skipped before the error may explain it
      throw;
    }
    warn_skipped();
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw InputError(path_, where, what);
  }

  // A feature trc does not model, at `where` (a JSON pointer): warned about
  // once per process after the file is read, with how many places have it and
  // the first, so that a user can find it.
  // `what` ends the message; by default the feature is "not supported".
  void skip(const std::string& feature, const std::string& where,
            const char* what = " not supported; ignored") {
    Skipped& k = skipped_[feature];
    if (k.places++ == 0) k.first = where, k.what = what;
  }
  void warn_skipped() {
    // An unsupported extension the file lists is named at its uses where it
    // has any (a material's), else at its listing.
    for (const auto& [name, where] : unsupported_used_)
      if (!skipped_.count("extension " + name)) skip("extension " + name, where);
    for (const auto& [feature, k] : skipped_)
      log::warn_once(
          "gltf:" + feature,
          path_ + ": " + feature + k.what + " (" +
              (k.places == 1 ? "at " + k.first : str(k.places) + " places, the first " + k.first) +
              ")");
  }
  // "/materials/2 ('Glass')": a pointer with the element's name, where it has one.
  static std::string named(const std::string& where, const std::string& name) {
    return name.empty() ? where : where + " ('" + name + "')";
  }

  void check_extensions() {
    static const std::set<std::string> supported = {
        "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_materials_specular",
        "KHR_materials_ior",   "KHR_texture_transform",           "KHR_mesh_quantization"};
    for (size_t i = 0; i < m_.extensionsRequired.size(); ++i)
      if (!supported.count(m_.extensionsRequired[i]))
        fail("/extensionsRequired/" + str(i),
             "required extension " + m_.extensionsRequired[i] + " is not supported");
    for (size_t i = 0; i < m_.extensionsUsed.size(); ++i) {
      const std::string& e = m_.extensionsUsed[i];
      if (!supported.count(e)) unsupported_used_.emplace(e, "/extensionsUsed/" + str(i));
      if (e == "KHR_mesh_quantization") quantized_ = true;
    }
  }

  TextureWrap wrap(int mode) {
    if (mode == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE) return TextureWrap::Clamp;
    if (mode == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT) return TextureWrap::Mirror;
    return TextureWrap::Repeat;
  }

  // A material's texture: its image in the TextureSet, its TEXCOORD set and
  // KHR_texture_transform. `linear`: data, not color (never sRGB-decoded).
  TextureRef texture_ref(int index, int texcoord, const tinygltf::ExtensionMap& ext, bool linear,
                         const std::string& where) {
    TextureRef r;
    r.id = texture(index, where + "/index", linear);
    r.texcoord = texcoord;
    auto t = ext.find("KHR_texture_transform");
    if (t != ext.end()) {
      const Value& v = t->second;
      auto pair = [&](const char* key, double& x, double& y) {
        if (!v.Has(key)) return;
        const Value& a = v.Get(key);
        if (!a.IsArray() || a.ArrayLen() != 2 || !number(a.Get(0), x) || !number(a.Get(1), y) ||
            !std::isfinite(x) || !std::isfinite(y) || std::abs(x) > 1e6 || std::abs(y) > 1e6)
          fail(where + "/extensions/KHR_texture_transform/" + key, "expected 2 finite numbers");
      };
      double ox = 0, oy = 0, sx = 1, sy = 1, rot = 0;
      pair("offset", ox, oy);
      pair("scale", sx, sy);
      if (v.Has("rotation") && (!number(v.Get("rotation"), rot) || !std::isfinite(rot)))
        fail(where + "/extensions/KHR_texture_transform/rotation", "expected a finite number");
      if (v.Has("texCoord")) {
        double tc;
        if (!number(v.Get("texCoord"), tc) || !(tc >= 0 && tc <= 64))
          fail(where + "/extensions/KHR_texture_transform/texCoord", "expected a set index");
        r.texcoord = int(tc);
      }
      // uv' = T R S uv, with R = [cos sin; -sin cos] (the extension's matrix).
      float c = float(std::cos(rot)), sn = float(std::sin(rot));
      r.a = c * float(sx), r.b = sn * float(sy), r.ox = float(ox);
      r.c = -sn * float(sx), r.d = c * float(sy), r.oy = float(oy);
    }
    if (r.texcoord > 1 || r.texcoord < 0) {
      skip("texture coordinate sets beyond TEXCOORD_1 (TEXCOORD_0 used)", where);
      r.texcoord = 0;
    }
    return r;
  }

  // The bytes of buffer view `index`, checked to lie inside its buffer.
  std::vector<unsigned char> view_bytes(int index, const std::string& where) {
    if (index < 0 || size_t(index) >= m_.bufferViews.size())
      fail(where, "buffer view " + str(index) + " out of range");
    const tinygltf::BufferView& bv = m_.bufferViews[size_t(index)];
    std::string bw = "/bufferViews/" + str(index);
    if (bv.buffer < 0 || size_t(bv.buffer) >= m_.buffers.size())
      fail(bw + "/buffer", "buffer " + str(bv.buffer) + " out of range");
    const std::vector<unsigned char>& data = m_.buffers[size_t(bv.buffer)].data;
    if (bv.byteOffset > data.size() || bv.byteLength > data.size() - bv.byteOffset)
      fail(bw, "extends past the end of buffer " + str(bv.buffer));
    return std::vector<unsigned char>(data.begin() + long(bv.byteOffset),
                                      data.begin() + long(bv.byteOffset + bv.byteLength));
  }

  // Texture index -> TextureSet id.
  int texture(int index, const std::string& where, bool linear = false) {
    if (index < 0 || size_t(index) >= m_.textures.size())
      fail(where,
           "texture " + str(index) + " out of range (" + str(m_.textures.size()) + " textures)");
    auto it = texture_ids_.find({index, linear});
    if (it != texture_ids_.end()) return it->second;
    const tinygltf::Texture& t = m_.textures[size_t(index)];
    std::string tw = "/textures/" + str(index);
    if (t.source < 0 || size_t(t.source) >= m_.images.size())
      fail(tw + "/source", "image " + str(t.source) + " out of range");
    const tinygltf::Image& img = m_.images[size_t(t.source)];
    int id = -1;
    TextureWrap ws = TextureWrap::Repeat, wt = TextureWrap::Repeat;
    bool nearest = false;
    if (t.sampler >= 0) {
      if (size_t(t.sampler) >= m_.samplers.size())
        fail(tw + "/sampler", "sampler " + str(t.sampler) + " out of range");
      ws = wrap(m_.samplers[size_t(t.sampler)].wrapS);
      wt = wrap(m_.samplers[size_t(t.sampler)].wrapT);
      nearest = m_.samplers[size_t(t.sampler)].magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    }
    std::string iw = "/images/" + str(t.source);
    if (img.bufferView >= 0) {
      id = scene_.textures.add_memory(view_bytes(img.bufferView, iw + "/bufferView"), img.mimeType,
                                      ws, wt, nearest, path_, iw, linear);
    } else if (img.uri.empty() || is_data_uri(img.uri)) {
      auto it = embedded_.find(t.source);
      if (it == embedded_.end()) fail(iw, "embedded image has no data (bufferView or data URI)");
      id = scene_.textures.add_memory(it->second, img.mimeType, ws, wt, nearest, path_, iw, linear);
    } else {
      std::string file = (dir_ / decode_uri(img.uri, path_, iw + "/uri")).string();
      id = scene_.textures.add(file, ws, wt, nearest, path_, iw + "/uri", linear);
    }
    texture_ids_[{index, linear}] = id;
    return id;
  }

  static bool number(const Value& v, double& out) {
    if (!v.IsNumber()) return false;
    out = v.GetNumberAsDouble();
    return true;
  }

  Color extras_color(const Value& trc, const char* key, const std::string& where, Color c) {
    if (!trc.Has(key)) return c;
    const Value& v = trc.Get(key);
    double x[3];
    if (!v.IsArray() || v.ArrayLen() != 3 || !number(v.Get(0), x[0]) || !number(v.Get(1), x[1]) ||
        !number(v.Get(2), x[2]))
      fail(where + "/" + key, "expected an array of 3 numbers");
    for (double d : x)
      if (!(d >= 0) || !(d <= 1e6)) fail(where + "/" + key, "must be in [0, 1e6]");
    return Color(float(x[0]), float(x[1]), float(x[2]));
  }

  // A number property of a material extension in [lo, hi], or `fallback`.
  double ext_number(const tinygltf::Material& g, const char* ext, const char* key, double fallback,
                    double lo, double hi, const std::string& w) {
    auto e = g.extensions.find(ext);
    if (e == g.extensions.end() || !e->second.Has(key)) return fallback;
    double v;
    if (!number(e->second.Get(key), v) || !(v >= lo && v <= hi))
      fail(w + "/extensions/" + ext + "/" + key,
           "must be a number in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
    return v;
  }

  // The dielectric F0 of glTF's metallic-roughness: ((ior - 1) / (ior + 1))^2
  // (0.04 at ior 1.5) times KHR_materials_specular's color, clamped to 1,
  // times its factor; its two textures scale the color and the factor per hit.
  void dielectric_f0(const tinygltf::Material& g, const std::string& w, Material& mat) {
    double ior = ext_number(g, "KHR_materials_ior", "ior", 1.5, 1.0, 10.0, w);
    float f = float((ior - 1) / (ior + 1));
    mat.ior_f0 = f * f;
    mat.specular_factor =
        float(ext_number(g, "KHR_materials_specular", "specularFactor", 1, 0, 1, w));
    auto e = g.extensions.find("KHR_materials_specular");
    if (e != g.extensions.end()) {
      std::string ew = w + "/extensions/KHR_materials_specular";
      if (e->second.Has("specularColorFactor")) {
        const Value& c = e->second.Get("specularColorFactor");
        double x[3];
        if (!c.IsArray() || c.ArrayLen() != 3 || !number(c.Get(0), x[0]) ||
            !number(c.Get(1), x[1]) || !number(c.Get(2), x[2]) || !(x[0] >= 0 && x[0] <= 1e3) ||
            !(x[1] >= 0 && x[1] <= 1e3) || !(x[2] >= 0 && x[2] <= 1e3))
          fail(ew + "/specularColorFactor", "expected 3 numbers in [0, 1000]");
        mat.specular_color_factor = Color(float(x[0]), float(x[1]), float(x[2]));
      }
      if (e->second.Has("specularTexture"))
        mat.specular =
            extension_texture(e->second.Get("specularTexture"), true, ew + "/specularTexture");
      if (e->second.Has("specularColorTexture"))
        mat.specular_color = extension_texture(e->second.Get("specularColorTexture"), false,
                                               ew + "/specularColorTexture");
    }
    mat.dielectric_f0 = specular_f0(mat.ior_f0, mat.specular_color_factor, mat.specular_factor);
  }

  // A textureInfo inside an extension, which tinygltf leaves as plain JSON:
  // {index, texCoord, extensions}.
  TextureRef extension_texture(const Value& info, bool linear, const std::string& where) {
    double index, tc = 0;
    if (!info.IsObject() || !info.Has("index") || !number(info.Get("index"), index) ||
        !(index >= 0 && index <= 1e9) || index != std::floor(index))
      fail(where + "/index", "expected a texture index");
    if (info.Has("texCoord") &&
        (!number(info.Get("texCoord"), tc) || !(tc >= 0 && tc <= 64) || tc != std::floor(tc)))
      fail(where + "/texCoord", "expected a texture coordinate set index");
    tinygltf::ExtensionMap ext;
    if (info.Has("extensions")) {
      const Value& e = info.Get("extensions");
      if (!e.IsObject()) fail(where + "/extensions", "expected an object");
      for (const std::string& k : e.Keys()) ext[k] = e.Get(k);
    }
    return texture_ref(int(index), int(tc), ext, linear, where);
  }

  void load_materials() {
    for (size_t i = 0; i < m_.materials.size(); ++i) {
      const tinygltf::Material& g = m_.materials[i];
      std::string w = "/materials/" + str(i);
      const auto& pbr = g.pbrMetallicRoughness;
      Material mat;
      mat.name = g.name;
      if (!all_finite(pbr.baseColorFactor) || !all_finite(g.emissiveFactor))
        fail(w, "non-finite color factor");
      // glTF defines both in [0, 1]; a factor of 1e300 would be an infinite kd or emission in
      // float.
      for (double d : pbr.baseColorFactor)
        if (!(d >= 0 && d <= 1.001))
          fail(w + "/pbrMetallicRoughness/baseColorFactor", "must be in [0, 1]");
      for (double d : g.emissiveFactor)
        if (!(d >= 0 && d <= 1e6))
          fail(w + "/emissiveFactor",
               "must be in [0, 1] (brighter: KHR_materials_emissive_strength)");
      Color base = rgb(pbr.baseColorFactor, Color(1, 1, 1));
      float metallic = float(std::clamp(pbr.metallicFactor, 0.0, 1.0));
      float roughness = float(std::clamp(pbr.roughnessFactor, 0.0, 1.0));
      dielectric_f0(g, w, mat);
      Lobes lobes = pbr_lobes(base, metallic, roughness, mat.dielectric_f0);
      mat.kd = lobes.kd;
      mat.ks = lobes.ks;
      mat.exponent = lobes.exponent;
      mat.base_factor = base;
      mat.metallic = metallic;
      mat.roughness = roughness;
      std::string pw = w + "/pbrMetallicRoughness";
      if (pbr.baseColorTexture.index >= 0)
        mat.base_color =
            texture_ref(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                        pbr.baseColorTexture.extensions, false, pw + "/baseColorTexture");
      if (pbr.metallicRoughnessTexture.index >= 0)
        mat.metallic_roughness = texture_ref(
            pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
            pbr.metallicRoughnessTexture.extensions, true, pw + "/metallicRoughnessTexture");
      if (g.normalTexture.index >= 0) {
        mat.normal = texture_ref(g.normalTexture.index, g.normalTexture.texCoord,
                                 g.normalTexture.extensions, true, w + "/normalTexture");
        if (!std::isfinite(g.normalTexture.scale) || std::abs(g.normalTexture.scale) > 1e3)
          fail(w + "/normalTexture/scale", "must be a finite number");
        mat.normal_scale = float(g.normalTexture.scale);
      }
      // A global-illumination renderer computes occlusion; the baked map would count it twice.
      if (g.occlusionTexture.index >= 0) skip("occlusionTexture", named(w, g.name));
      if (g.emissiveTexture.index >= 0)
        mat.emissive = texture_ref(g.emissiveTexture.index, g.emissiveTexture.texCoord,
                                   g.emissiveTexture.extensions, false, w + "/emissiveTexture");
      mat.alpha = pbr.baseColorFactor.size() >= 4 ? float(pbr.baseColorFactor[3]) : 1.f;
      if (g.alphaMode == "MASK") {
        mat.mask = true;
        if (!(g.alphaCutoff >= 0 && g.alphaCutoff <= 1))
          fail(w + "/alphaCutoff", "must be in [0, 1]");
        mat.alpha_cutoff = float(g.alphaCutoff);
      } else if (g.alphaMode != "OPAQUE") {
        skip("alphaMode " + g.alphaMode + " (rendered opaque)", named(w, g.name));
      }
      for (const auto& e : g.extensions)
        if (!kMaterialExtensions.count(e.first))
          skip("extension " + e.first, named(w + "/extensions", g.name));
      float strength = 1;
      auto es = g.extensions.find("KHR_materials_emissive_strength");
      if (es != g.extensions.end() && es->second.Has("emissiveStrength")) {
        double s;
        if (!number(es->second.Get("emissiveStrength"), s) || !(s >= 0) || !std::isfinite(s))
          fail(w + "/extensions/KHR_materials_emissive_strength/emissiveStrength",
               "must be a finite number >= 0");
        strength = float(s);
      }
      mat.emission = rgb(g.emissiveFactor, Color(0)) * strength;
      if (!(max_component(mat.emission) <= kMaxEmission))
        fail(w + (es != g.extensions.end()
                      ? "/extensions/KHR_materials_emissive_strength/emissiveStrength"
                      : "/emissiveFactor"),
             "emission " + std::to_string(max_component(mat.emission)) +
                 " is beyond 1e12 (sums of it overflow)");
      mat.double_sided = g.doubleSided;
      if (g.extras.Has("trc")) {
        const Value& t = g.extras.Get("trc");
        std::string tw = w + "/extras/trc";
        if (!t.IsObject()) fail(tw, "expected an object");
        for (const std::string& key : t.Keys())
          if (key != "kd" && key != "ks" && key != "exponent")
            fail(tw + "/" + key, "unknown material override (known: kd, ks, exponent)");
        if (t.Has("kd")) mat.kd_from_base_color = false;
        mat.pbr = false;  // the lobes are the override's, not metallic-roughness
        mat.kd = extras_color(t, "kd", tw, mat.kd);
        mat.ks = extras_color(t, "ks", tw, mat.ks);
        if (t.Has("exponent")) {
          double e;
          if (!number(t.Get("exponent"), e) || !(e >= 0) || !(e <= 1e7))
            fail(tw + "/exponent", "must be a number in [0, 1e7]");
          mat.exponent = float(e);
        }
      }
      if (max_component(mat.kd + mat.ks) > 1.f)
        log::warn(path_ + ": " + w +
                  ": kd + ks exceeds 1: the material reflects more than it receives");
      scene_.materials.push_back(mat);
    }
    default_material_ = int(scene_.materials.size());
    Material def;
    def.name = "(default)";
    scene_.materials.push_back(def);  // glTF's default material: white, rough
  }

  void load_meshes() {
    AccessorReader acc(m_, path_);
    mesh_prims_.resize(m_.meshes.size());
    size_t degenerate = 0;
    for (size_t mi = 0; mi < m_.meshes.size(); ++mi) {
      const tinygltf::Mesh& gm = m_.meshes[mi];
      for (size_t pi = 0; pi < gm.primitives.size(); ++pi) {
        const tinygltf::Primitive& p = gm.primitives[pi];
        std::string w = "/meshes/" + str(mi) + "/primitives/" + str(pi);
        if (p.mode != TINYGLTF_MODE_TRIANGLES && p.mode != TINYGLTF_MODE_TRIANGLE_STRIP &&
            p.mode != TINYGLTF_MODE_TRIANGLE_FAN && p.mode != -1) {
          skip("point and line primitives", w);
          continue;
        }
        auto pos = p.attributes.find("POSITION");
        if (pos == p.attributes.end()) {  // the spec: such a primitive is not rendered
          skip("primitives without POSITION (skipped, as the spec says)", w);
          continue;
        }
        Mesh mesh;
        mesh.name = gm.name.empty() ? "mesh" + str(mi) : gm.name;
        // KHR_mesh_quantization allows 8- and 16-bit integer positions (the
        // accessor reader converts them, normalized or not; the node's matrix dequantizes).
        int ptype = acc.component_type(pos->second, w + "/attributes/POSITION");
        bool small_int = ptype == TINYGLTF_COMPONENT_TYPE_BYTE ||
                         ptype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                         ptype == TINYGLTF_COMPONENT_TYPE_SHORT ||
                         ptype == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT;
        if (ptype != TINYGLTF_COMPONENT_TYPE_FLOAT && !(quantized_ && small_int))
          fail("/accessors/" + str(pos->second) + "/componentType",
               quantized_ ? "POSITION must be float or an 8- or 16-bit integer "
                            "(KHR_mesh_quantization)"
                          : "POSITION must be float (5126) without KHR_mesh_quantization");
        std::vector<float> v = acc.floats(pos->second, 3, w + "/attributes/POSITION");
        size_t nv = v.size() / 3;
        for (size_t i = 0; i < nv; ++i)
          mesh.positions.emplace_back(v[3 * i], v[3 * i + 1], v[3 * i + 2]);
        auto nrm = p.attributes.find("NORMAL");
        if (nrm != p.attributes.end()) {
          std::vector<float> n = acc.floats(nrm->second, 3, w + "/attributes/NORMAL");
          if (n.size() != v.size()) fail(w + "/attributes/NORMAL", "count differs from POSITION's");
          for (size_t i = 0; i < nv; ++i)
            mesh.normals.push_back(
                normalize_or(V3f(n[3 * i], n[3 * i + 1], n[3 * i + 2]), V3f(0, 0, 1)));
        }
        load_uvs(acc, p, "TEXCOORD_0", w, nv, mesh.uvs);
        load_uvs(acc, p, "TEXCOORD_1", w, nv, mesh.uvs1);
        load_skin_attributes(acc, p, w, mesh);
        load_targets(acc, p, w, gm, mesh);
        auto col = p.attributes.find("COLOR_0");
        if (col != p.attributes.end()) {
          int comps = m_.accessors.size() > size_t(col->second) && col->second >= 0 &&
                              m_.accessors[size_t(col->second)].type == TINYGLTF_TYPE_VEC4
                          ? 4
                          : 3;
          std::vector<float> c = acc.floats(col->second, comps, w + "/attributes/COLOR_0");
          if (c.size() / size_t(comps) != nv)
            fail(w + "/attributes/COLOR_0", "count differs from POSITION's");
          for (size_t i = 0; i < nv; ++i) {
            Color v(c[comps * i], c[comps * i + 1], c[comps * i + 2]);
            if (!std::isfinite(v.x + v.y + v.z) || v.x < 0 || v.y < 0 || v.z < 0 || v.x > 1.001f ||
                v.y > 1.001f || v.z > 1.001f)
              fail(w + "/attributes/COLOR_0", "color " + str(i) + " is not in [0, 1]");
            mesh.colors.push_back(v);
            if (comps == 4) mesh.alphas.push_back(std::clamp(c[4 * i + 3], 0.f, 1.f));
          }
        }
        std::vector<uint32_t> idx;
        if (p.indices >= 0) {
          idx = acc.indices(p.indices, w + "/indices");
          for (size_t i = 0; i < idx.size(); ++i)
            if (idx[i] >= nv)
              fail(w + "/indices", "index " + str(size_t(idx[i])) + " at position " + str(i) +
                                       " out of range (" + str(nv) + " vertices)");
        } else {
          for (size_t i = 0; i < nv; ++i) idx.push_back(uint32_t(i));
        }
        std::vector<uint32_t> tris;
        if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
          for (size_t i = 2; i < idx.size(); ++i) {
            bool even = (i % 2) == 0;
            tris.insert(tris.end(),
                        {idx[i - 2], even ? idx[i - 1] : idx[i], even ? idx[i] : idx[i - 1]});
          }
        } else if (p.mode == TINYGLTF_MODE_TRIANGLE_FAN) {
          for (size_t i = 2; i < idx.size(); ++i)
            tris.insert(tris.end(), {idx[0], idx[i - 1], idx[i]});
        } else {
          if (idx.size() % 3)
            fail(w + "/indices", "count " + str(idx.size()) + " is not a multiple of 3");
          tris = idx;
        }
        for (size_t t = 0; t < tris.size(); t += 3) {
          const V3f &a = mesh.positions[tris[t]], &b = mesh.positions[tris[t + 1]],
                    &c = mesh.positions[tris[t + 2]];
          if ((b - a).cross(c - a).length2() <= 0.f) {
            ++degenerate;
            continue;
          }
          mesh.indices.insert(mesh.indices.end(), {tris[t], tris[t + 1], tris[t + 2]});
        }
        if (p.material >= 0 && size_t(p.material) >= m_.materials.size())
          fail(w + "/material", "material " + str(p.material) + " out of range (" +
                                    str(m_.materials.size()) + " materials)");
        mesh.material = p.material >= 0 ? p.material : default_material_;
        if (mesh.indices.empty()) continue;
        texture_coordinates(mesh, w);
        load_tangents(acc, p, w, mesh);
        mesh.bound();
        emission_means(mesh);
        mesh_prims_[mi].push_back(int(scene_.meshes.size()));
        scene_.meshes.push_back(std::move(mesh));
      }
    }
    if (degenerate) log::warn(path_ + ": dropped " + str(degenerate) + " degenerate triangles");
  }

  // A texture that reads a TEXCOORD set its primitive lacks: TEXCOORD_0
  // stands in for a missing TEXCOORD_1 (as for the sets beyond it); with no
  // set at all the texture reads one texel everywhere. Both warned about.
  void texture_coordinates(Mesh& mesh, const std::string& w) {
    const Material& m = scene_.materials[size_t(mesh.material)];
    bool reads[2] = {false, false};
    for (const TextureRef* r : {&m.base_color, &m.emissive, &m.metallic_roughness, &m.normal,
                                &m.specular, &m.specular_color})
      if (r->valid()) reads[r->texcoord == 1 ? 1 : 0] = true;
    if (reads[1] && mesh.uvs1.empty() && !mesh.uvs.empty()) {
      mesh.uvs1 = mesh.uvs;
      skip("a texture reads TEXCOORD_1, which its primitive lacks", w + "/attributes",
           ": TEXCOORD_0 used");
    }
    if ((reads[0] && mesh.uvs.empty()) || (reads[1] && mesh.uvs1.empty()))
      skip("a texture on a primitive without texture coordinates", w + "/attributes",
           ": it reads one texel everywhere");
  }

  // The mean of an emissive texture over each triangle (4 x 4 stratified
  // points): light sampling picks emitters by it, so a black part of the
  // texture is not sampled as a light (a triangle whose points all miss its
  // few lit texels is still found by BSDF rays, with MIS weight 1: unbiased).
  void emission_means(Mesh& mesh) {
    const Material& m = scene_.materials[size_t(mesh.material)];
    if (!m.emissive.valid() || !m.is_emissive()) return;
    mesh.emission_mean.resize(mesh.triangle_count());
    for (size_t t = 0; t < mesh.triangle_count(); ++t) {
      Color sum(0);
      for (int i = 0; i < 4; ++i)
        for (int j = 0; j < 4; ++j) {
          float u1 = (float(i) + 0.5f) / 4.f, u2 = (float(j) + 0.5f) / 4.f;
          float r = std::sqrt(u1), b1 = 1.f - r, b2 = u2 * r;  // uniform on the triangle
          V2f p = texture_uv(mesh, t, b1, b2, m.emissive);
          sum += scene_.textures.lookup(m.emissive.id, p.x, p.y);
        }
      mesh.emission_mean[t] = sum / 16.f;
    }
  }

  // A normal map's tangent frames, per corner: the file's TANGENT (glTF: unit
  // xyz, w = +-1), else MikkTSpace's from the map's texture coordinates as
  // the map reads them (its KHR_texture_transform applied), as glTF asks.
  void load_tangents(const AccessorReader& acc, const tinygltf::Primitive& p, const std::string& w,
                     Mesh& mesh) {
    const Material& m = scene_.materials[size_t(mesh.material)];
    const std::vector<V2f>& set = m.normal.texcoord == 1 ? mesh.uvs1 : mesh.uvs;
    if (!m.normal.valid() || set.empty()) return;
    auto a = p.attributes.find("TANGENT");
    if (a != p.attributes.end()) {
      std::string where = w + "/attributes/TANGENT";
      std::vector<float> t = acc.floats(a->second, 4, where);
      if (t.size() != 4 * mesh.positions.size()) fail(where, "count differs from POSITION's");
      mesh.tangents.reserve(mesh.indices.size());
      for (uint32_t i : mesh.indices) {
        V3f v(t[4 * i], t[4 * i + 1], t[4 * i + 2]);  // finite: the accessor reader checks
        float s = t[4 * i + 3];
        v = normalize_or(v, V3f(0));  // a zero tangent: the triangle's own dp/du at the hit
        mesh.tangents.emplace_back(v.x, v.y, v.z, s < 0.f ? -1.f : 1.f);
      }
      return;
    }
    std::vector<V2f> uv(set.size());
    for (size_t i = 0; i < set.size(); ++i) uv[i] = m.normal.apply(set[i]);
    mesh.tangents = mikktspace_tangents(mesh.positions, mesh.normals, uv, mesh.indices);
  }

  // A TEXCOORD_n attribute, when the primitive has it: one per position.
  void load_uvs(const AccessorReader& acc, const tinygltf::Primitive& p, const std::string& name,
                const std::string& w, size_t nv, std::vector<V2f>& out) {
    auto a = p.attributes.find(name);
    if (a == p.attributes.end()) return;
    std::vector<float> t = acc.floats(a->second, 2, w + "/attributes/" + name);
    if (t.size() / 2 != nv) fail(w + "/attributes/" + name, "count differs from POSITION's");
    for (size_t i = 0; i < nv; ++i) out.emplace_back(t[2 * i], t[2 * i + 1]);
  }

  // JOINTS_0 and WEIGHTS_0 (four influences per vertex; further sets are warned about).
  void load_skin_attributes(const AccessorReader& acc, const tinygltf::Primitive& p,
                            const std::string& w, Mesh& mesh) {
    auto j = p.attributes.find("JOINTS_0"), wt = p.attributes.find("WEIGHTS_0");
    if (p.attributes.count("JOINTS_1")) skip("more than 4 joints per vertex", w + "/attributes");
    if (j == p.attributes.end() && wt == p.attributes.end()) return;
    if (j == p.attributes.end() || wt == p.attributes.end())
      fail(w + "/attributes", "JOINTS_0 and WEIGHTS_0 come together");
    size_t nv = mesh.positions.size();
    std::vector<float> jf = acc.floats(j->second, 4, w + "/attributes/JOINTS_0");
    std::vector<float> wf = acc.floats(wt->second, 4, w + "/attributes/WEIGHTS_0");
    if (jf.size() != 4 * nv || wf.size() != 4 * nv)
      fail(w + "/attributes", "JOINTS_0 and WEIGHTS_0 counts differ from POSITION's");
    mesh.joints.resize(jf.size());
    mesh.joint_weights.resize(wf.size());
    for (size_t i = 0; i < jf.size(); ++i) {
      if (!(jf[i] >= 0 && jf[i] < 65536) || !(wf[i] >= 0 && wf[i] <= 1.001f))
        fail(w + "/attributes", "vertex " + str(i / 4) + " has a joint or weight out of range");
      mesh.joints[i] = uint16_t(jf[i]);
      mesh.joint_weights[i] = wf[i];
    }
    // Weights sum to 1 (glTF requires it; exporters round): normalized, or rigid to joint 0.
    for (size_t v = 0; v < nv; ++v) {
      float sum = 0;
      for (int k = 0; k < 4; ++k) sum += mesh.joint_weights[4 * v + size_t(k)];
      for (int k = 0; k < 4; ++k)
        mesh.joint_weights[4 * v + size_t(k)] =
            sum > 0 ? mesh.joint_weights[4 * v + size_t(k)] / sum : (k == 0 ? 1.f : 0.f);
    }
  }

  // Morph targets: POSITION (and NORMAL) offsets per target; the mesh's default weights.
  void load_targets(const AccessorReader& acc, const tinygltf::Primitive& p, const std::string& w,
                    const tinygltf::Mesh& gm, Mesh& mesh) {
    if (p.targets.empty()) return;
    size_t nv = mesh.positions.size();
    // Refused before allocating: a few bytes of JSON can name thousands of targets.
    if (p.targets.size() > 1024 || p.targets.size() * nv > (size_t(1) << 24))
      fail(w + "/targets", str(p.targets.size()) + " morph targets of " + str(nv) +
                               " vertices are more than trc keeps (2^24 offsets)");
    mesh.targets = int(p.targets.size());
    mesh.target_positions.assign(nv * p.targets.size(), V3f(0));
    bool normals = !mesh.normals.empty();
    if (normals) mesh.target_normals.assign(nv * p.targets.size(), V3f(0));
    for (size_t t = 0; t < p.targets.size(); ++t) {
      std::string tw = w + "/targets/" + str(t);
      for (const auto& [name, index] : p.targets[t]) {
        if (name != "POSITION" && name != "NORMAL") {
          skip("morph target attribute " + name, tw + "/" + name);
          continue;
        }
        if (name == "NORMAL" && !normals) continue;
        std::vector<float> d = acc.floats(index, 3, tw + "/" + name);
        if (d.size() != 3 * nv) fail(tw + "/" + name, "count differs from POSITION's");
        std::vector<V3f>& out = name == "POSITION" ? mesh.target_positions : mesh.target_normals;
        for (size_t i = 0; i < nv; ++i) {
          V3f v(d[3 * i], d[3 * i + 1], d[3 * i + 2]);
          // Bounded so that weighted sums of offsets stay within kMaxCoordinate.
          if (!is_finite(v) || std::abs(v.x) > 1e6f || std::abs(v.y) > 1e6f || std::abs(v.z) > 1e6f)
            fail(tw + "/" + name, "offset " + str(i) + " is not finite or beyond 1e6");
          out[t * nv + i] = v;
        }
      }
    }
    mesh.default_weights.assign(p.targets.size(), 0.f);
    for (size_t t = 0; t < gm.weights.size() && t < p.targets.size(); ++t) {
      if (!(std::abs(gm.weights[t]) <= 1e3)) fail(w, "mesh morph weights must be in [-1e3, 1e3]");
      mesh.default_weights[t] = float(gm.weights[t]);
    }
  }

  void load_skins() {
    AccessorReader acc(m_, path_);
    for (size_t i = 0; i < m_.skins.size(); ++i) {
      const tinygltf::Skin& g = m_.skins[i];
      std::string w = "/skins/" + str(i);
      Skin skin;
      skin.name = g.name.empty() ? "skin" + str(i) : g.name;
      for (size_t k = 0; k < g.joints.size(); ++k) {
        if (g.joints[k] < 0 || size_t(g.joints[k]) >= m_.nodes.size())
          fail(w + "/joints/" + str(k), "node " + str(g.joints[k]) + " out of range");
        skin.joints.push_back(g.joints[k]);
      }
      if (skin.joints.empty()) fail(w + "/joints", "a skin needs joints");
      skin.inverse_bind.assign(skin.joints.size(), M44f());
      if (g.inverseBindMatrices >= 0) {
        std::vector<float> m = acc.floats(g.inverseBindMatrices, 16, w + "/inverseBindMatrices");
        if (m.size() != 16 * skin.joints.size())
          fail(w + "/inverseBindMatrices", "needs one matrix per joint");
        for (size_t k = 0; k < skin.joints.size(); ++k) {
          double d[16];
          for (int c = 0; c < 16; ++c) d[c] = m[16 * k + size_t(c)];
          if (!std::all_of(d, d + 16, [](double x) { return std::isfinite(x); }))
            fail(w + "/inverseBindMatrices", "matrix " + str(k) + " is not finite");
          skin.inverse_bind[k] = matrix_from_gltf(d);
        }
      }
      scene_.skins.push_back(std::move(skin));
    }
  }

  void load_cameras_and_lights() {
    for (size_t i = 0; i < m_.cameras.size(); ++i) {
      const tinygltf::Camera& c = m_.cameras[i];
      if (c.type != "perspective") {
        skip("orthographic cameras", named("/cameras/" + str(i), c.name));
        ++scene_.orthographic_cameras;
        continue;
      }
      if (!(c.perspective.yfov > 0 && c.perspective.yfov < M_PI))
        fail("/cameras/" + str(i) + "/perspective/yfov", "must be in (0, pi)");
    }
    for (size_t i = 0; i < m_.lights.size(); ++i) {
      const tinygltf::Light& l = m_.lights[i];
      std::string w = "/extensions/KHR_lights_punctual/lights/" + str(i);
      PunctualLight pl;
      pl.name = l.name.empty() ? "light" + str(i) : l.name;
      if (!all_finite(l.color) || !std::isfinite(l.intensity) || l.intensity < 0)
        fail(w, "color and intensity must be finite, intensity >= 0");
      if (l.intensity * std::max({1.0, l.color.size() > 2 ? std::abs(l.color[0]) : 1.0,
                                  l.color.size() > 2 ? std::abs(l.color[1]) : 1.0,
                                  l.color.size() > 2 ? std::abs(l.color[2]) : 1.0}) >
          683.0 * kMaxEmission)
        fail(w + "/intensity", "intensity times color is beyond 6.8e14 (sums of it overflow)");
      // Photometric to radiometric at 683 lm/W, as Blender's glTF I/O and Cycles agree.
      Color c = rgb(l.color, Color(1)) * float(l.intensity / 683.0);
      pl.intensity = c;
      if (l.type == "point") {
        pl.type = LightType::Point;
      } else if (l.type == "spot") {
        pl.type = LightType::Spot;
        double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
        if (!(inner >= 0 && inner < outer && outer <= M_PI / 2))
          fail(w + "/spot", "need 0 <= innerConeAngle < outerConeAngle <= pi/2");
        pl.cos_inner = float(std::cos(inner));
        pl.cos_outer = float(std::cos(outer));
      } else if (l.type == "directional") {
        pl.type = LightType::Directional;
      } else {
        fail(w + "/type", "unknown light type '" + l.type + "'");
      }
      if (l.range > 0) skip("light range (lights fall off as 1/d^2)", named(w, l.name));
      lights_.push_back(pl);
    }
  }

  void load_nodes() {
    size_t n = m_.nodes.size();
    scene_.nodes.resize(n);
    for (size_t i = 0; i < n; ++i) {
      const tinygltf::Node& g = m_.nodes[i];
      Node& node = scene_.nodes[i];
      std::string w = "/nodes/" + str(i);
      node.name = g.name.empty() ? "node" + str(i) : g.name;
      if (!g.matrix.empty()) {
        if (g.matrix.size() != 16) fail(w + "/matrix", "must have 16 numbers");
        if (!all_finite(g.matrix)) fail(w + "/matrix", "matrix is not finite");
        node.has_matrix = true;
        node.matrix = matrix_from_gltf(g.matrix.data());
        if (std::abs(node.matrix.determinant()) < 1e-12f) fail(w + "/matrix", "matrix is singular");
      }
      if (!g.translation.empty()) {
        if (g.translation.size() != 3 || !all_finite(g.translation))
          fail(w + "/translation", "must be 3 finite numbers");
        node.rest.translation =
            V3f(float(g.translation[0]), float(g.translation[1]), float(g.translation[2]));
      }
      if (!g.rotation.empty()) {
        if (g.rotation.size() != 4 || !all_finite(g.rotation))
          fail(w + "/rotation", "must be 4 finite numbers");
        Quatf q(float(g.rotation[3]), float(g.rotation[0]), float(g.rotation[1]),
                float(g.rotation[2]));
        if (q.length() < 1e-6f) fail(w + "/rotation", "quaternion has length 0");
        node.rest.rotation = q.normalized();
      }
      if (!g.scale.empty()) {
        if (g.scale.size() != 3 || !all_finite(g.scale))
          fail(w + "/scale", "must be 3 finite numbers");
        node.rest.scale = V3f(float(g.scale[0]), float(g.scale[1]), float(g.scale[2]));
      }
      if (g.mesh >= 0 && size_t(g.mesh) >= m_.meshes.size())
        fail(w + "/mesh",
             "mesh " + str(g.mesh) + " out of range (" + str(m_.meshes.size()) + " meshes)");
      if (g.camera >= 0 && size_t(g.camera) >= m_.cameras.size())
        fail(w + "/camera",
             "camera " + str(g.camera) + " out of range (" + str(m_.cameras.size()) + " cameras)");
      if (g.skin >= 0 && (size_t(g.skin) >= m_.skins.size() || g.mesh < 0))
        fail(w + "/skin", "skin " + str(g.skin) + " out of range (" + str(m_.skins.size()) +
                              " skins), or on a node without a mesh");
      for (double x : g.weights)
        if (!(std::abs(x) <= 1e3)) fail(w + "/weights", "morph weights must be in [-1e3, 1e3]");
      for (double x : g.weights) node.weights.push_back(float(x));
      for (size_t c = 0; c < g.children.size(); ++c) {
        int ch = g.children[c];
        if (ch < 0 || size_t(ch) >= n)
          fail(w + "/children/" + str(c),
               "node " + str(ch) + " out of range (" + str(n) + " nodes)");
        if (scene_.nodes[size_t(ch)].parent >= 0 || size_t(ch) == i)
          fail(w + "/children/" + str(c), "node " + str(ch) + " has more than one parent");
        scene_.nodes[size_t(ch)].parent = int(i);
        node.children.push_back(ch);
      }
      auto le = g.extensions.find("KHR_lights_punctual");
      if (le != g.extensions.end()) {
        double li;
        if (!le->second.Has("light") || !number(le->second.Get("light"), li) || li < 0 ||
            size_t(li) >= lights_.size())
          fail(w + "/extensions/KHR_lights_punctual/light",
               "light index out of range (" + str(lights_.size()) + " lights)");
        node.light = int(li);
      }
    }
    // The rendered scene: its roots, walked depth first (parents before children).
    std::vector<int> roots;
    if (!m_.scenes.empty()) {
      int s = m_.defaultScene >= 0 ? m_.defaultScene : 0;
      if (size_t(s) >= m_.scenes.size()) fail("/scene", "scene " + str(s) + " out of range");
      const auto& sn = m_.scenes[size_t(s)].nodes;
      for (size_t j = 0; j < sn.size(); ++j) {
        if (sn[j] < 0 || size_t(sn[j]) >= n)
          fail("/scenes/" + str(s) + "/nodes/" + str(j), "node " + str(sn[j]) + " out of range");
        if (scene_.nodes[size_t(sn[j])].parent >= 0)
          fail("/scenes/" + str(s) + "/nodes/" + str(j), "node " + str(sn[j]) + " is not a root");
        roots.push_back(sn[j]);
      }
    } else {
      for (size_t i = 0; i < n; ++i)
        if (scene_.nodes[i].parent < 0) roots.push_back(int(i));
    }
    std::vector<char> visited(n, 0);
    std::function<void(int)> walk = [&](int i) {
      if (visited[size_t(i)]) fail("/nodes/" + str(i), "node hierarchy has a cycle");
      visited[size_t(i)] = 1;
      scene_.node_order.push_back(i);
      const tinygltf::Node& g = m_.nodes[size_t(i)];
      if (g.mesh >= 0)
        for (int prim : mesh_prims_[size_t(g.mesh)]) {
          Instance inst{i, prim, g.skin, false};
          const Mesh& mesh = scene_.meshes[size_t(prim)];
          if (g.skin >= 0 && mesh.joints.empty()) inst.skin = -1;  // nothing to skin
          if (inst.skin >= 0)
            for (uint16_t j : mesh.joints)
              if (j >= scene_.skins[size_t(g.skin)].joints.size())
                fail("/nodes/" + str(i) + "/skin",
                     "a vertex of mesh " + str(g.mesh) + " names joint " + str(int(j)) + " of " +
                         str(scene_.skins[size_t(g.skin)].joints.size()));
          scene_.instances.push_back(inst);
        }
      if (g.camera >= 0 && m_.cameras[size_t(g.camera)].type == "perspective") {
        const tinygltf::Camera& c = m_.cameras[size_t(g.camera)];
        CameraDesc cd;
        cd.name = c.name.empty() ? scene_.nodes[size_t(i)].name : c.name;
        cd.node = i;
        cd.yfov = float(c.perspective.yfov);
        cd.znear = float(c.perspective.znear);
        // Only to warn about (the image's is used): an absurd value is none.
        double ar = c.perspective.aspectRatio;
        cd.aspect_ratio = ar >= 1e-4 && ar <= 1e4 ? float(ar) : 0.f;
        scene_.cameras.push_back(cd);
      }
      if (scene_.nodes[size_t(i)].light >= 0) {
        PunctualLight pl = lights_[size_t(scene_.nodes[size_t(i)].light)];
        pl.node = i;
        scene_.lights.push_back(pl);
      }
      for (int c : scene_.nodes[size_t(i)].children) walk(c);
    };
    for (int r : roots) walk(r);
  }

  void load_animations() {
    AccessorReader acc(m_, path_);
    for (size_t a = 0; a < m_.animations.size(); ++a) {
      const tinygltf::Animation& ga = m_.animations[a];
      scene_.clips.push_back(ga.name.empty() ? "animation" + str(a) : ga.name);
      // tinygltf left out the channels without a target node: the others'
      // places in the file skip over them.
      std::vector<size_t> none = a < untargeted_.size() ? untargeted_[a] : std::vector<size_t>();
      for (size_t u : none)
        skip("animation channels without a target node",
             "/animations/" + str(a) + "/channels/" + str(u) +
                 (ga.name.empty() ? "" : " (of '" + ga.name + "')"),
             " (an extension's target) not supported; ignored");
      for (size_t c = 0, in_file = 0; c < ga.channels.size(); ++c, ++in_file) {
        const tinygltf::AnimationChannel& ch = ga.channels[c];
        while (std::find(none.begin(), none.end(), in_file) != none.end()) ++in_file;
        std::string w = "/animations/" + str(a) + "/channels/" + str(in_file);
        Track t;
        t.clip = int(a);
        if (ch.target_path == "weights") {
          t.path = TrsPath::Weights;
          int mesh = ch.target_node >= 0 && size_t(ch.target_node) < m_.nodes.size()
                         ? m_.nodes[size_t(ch.target_node)].mesh
                         : -1;
          if (mesh < 0 || m_.meshes[size_t(mesh)].primitives.empty() ||
              m_.meshes[size_t(mesh)].primitives[0].targets.empty())
            fail(w + "/target/node", "weights animated on a node without morph targets");
          t.width = int(m_.meshes[size_t(mesh)].primitives[0].targets.size());
        } else if (ch.target_path == "translation")
          t.path = TrsPath::Translation;
        else if (ch.target_path == "rotation")
          t.path = TrsPath::Rotation;
        else if (ch.target_path == "scale")
          t.path = TrsPath::Scale;
        else
          fail(w + "/target/path", "unknown path '" + ch.target_path + "'");
        if (ch.target_node < 0 || size_t(ch.target_node) >= m_.nodes.size())
          fail(w + "/target/node", "node " + str(ch.target_node) + " out of range");
        if (t.path != TrsPath::Weights && scene_.nodes[size_t(ch.target_node)].has_matrix)
          fail(w + "/target/node",
               "animated node " + str(ch.target_node) + " has a matrix (glTF forbids this)");
        t.node = ch.target_node;
        if (ch.sampler < 0 || size_t(ch.sampler) >= ga.samplers.size())
          fail(w + "/sampler", "sampler " + str(ch.sampler) + " out of range");
        const tinygltf::AnimationSampler& s = ga.samplers[size_t(ch.sampler)];
        std::string sw = "/animations/" + str(a) + "/samplers/" + str(ch.sampler);
        if (s.interpolation == "LINEAR" || s.interpolation.empty())
          t.interpolation = Interpolation::Linear;
        else if (s.interpolation == "STEP")
          t.interpolation = Interpolation::Step;
        else if (s.interpolation == "CUBICSPLINE")
          t.interpolation = Interpolation::CubicSpline;
        else
          fail(sw + "/interpolation", "unknown interpolation '" + s.interpolation + "'");
        t.times = acc.floats(s.input, 1, sw + "/input");
        if (t.times.empty()) fail(sw + "/input", "no keys");
        for (size_t k = 1; k < t.times.size(); ++k)
          if (!(t.times[k] > t.times[k - 1]))
            fail(sw + "/input", "key times must increase (key " + str(k) + ")");
        t.values =
            acc.floats(s.output, t.path == TrsPath::Weights ? 1 : t.components(), sw + "/output");
        size_t per_key =
            size_t(t.components()) * (t.interpolation == Interpolation::CubicSpline ? 3 : 1);
        if (t.values.size() != t.times.size() * per_key)
          fail(sw + "/output", "has " + str(t.values.size() / size_t(std::max(1, t.components()))) +
                                   " elements, expected " +
                                   str(t.times.size() * per_key / size_t(t.components())));
        if (t.path == TrsPath::Weights)
          for (float x : t.values)
            if (!(std::abs(x) <= 1e3f))
              fail(sw + "/output", "morph weights must be in [-1e3, 1e3]");
        if (t.path == TrsPath::Rotation && t.interpolation != Interpolation::CubicSpline)
          for (size_t k = 0; k < t.times.size(); ++k) {
            const float* q = &t.values[4 * k];
            if (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3] < 1e-12f)
              fail(sw + "/output", "rotation key " + str(k) + " has length 0");
          }
        scene_.tracks.push_back(std::move(t));
      }
    }
    scene_.mark_animated();
  }

  void finish() {
    if (scene_.cameras.empty()) add_default_camera();
    // A scene without a light is lit by the environment (render/environment.h).
  }

  // A file without a perspective camera on a node (most exported models):
  // one that looks down -Z, the glTF camera's own axis, at the centre of the
  // scene's bounds, from where the bounds' sphere just fits a field of view
  // of 39.6 degrees across the image's shorter side (Blender's default 50 mm
  // lens on its 36 mm sensor). The bounds are those at rest and at 32 times
  // over the span of the file's keys, so that what moves stays in view.
  void add_default_camera() {
    constexpr float kDefaultFov = 0.6911f;  // 2 atan(18 / 50)
    float end = 0;
    for (const Track& t : scene_.tracks)
      if (!t.times.empty()) end = std::max(end, t.times.back());
    std::vector<float> times = {0.f};
    for (int k = 1; end > 0 && k <= 32; ++k) times.push_back(end * float(k) / 32.f);
    Imath::Box3f box;
    std::vector<V3f> world, normals;
    for (size_t k = 0; k < times.size(); ++k) {
      float time = times[k];
      SceneState at = scene_.at(time);
      for (size_t i = 0; i < scene_.instances.size(); ++i) {
        const Instance& inst = scene_.instances[i];
        if (time > 0.f && !scene_.instance_animated(i)) continue;  // taken at rest
        if (needs_deform(scene_, i)) {  // skinned or morphed: where its vertices are then
          if (k % 4 != 0) continue;     // 9 of the times: a skin's whole mesh each
          deform_instance(scene_, at, i, world, normals);
          world.pop_back();  // the spare element
          for (const V3f& p : world) box.extendBy(p);
          continue;
        }
        const M44f& m = at.world[size_t(inst.node)];
        const Mesh& mesh = scene_.meshes[size_t(inst.mesh)];
        if (time == 0.f) {
          for (const V3f& p : mesh.positions) box.extendBy(transform_point(m, p));
        } else {  // a moving rigid mesh: its bounds' corners
          for (int c = 0; c < 8; ++c)
            box.extendBy(
                transform_point(m, V3f(c & 1 ? mesh.hi.x : mesh.lo.x, c & 2 ? mesh.hi.y : mesh.lo.y,
                                       c & 4 ? mesh.hi.z : mesh.lo.z)));
        }
      }
    }
    V3f c(0), d(1);
    if (!box.isEmpty() && is_finite(box.min) && is_finite(box.max)) {
      c = (box.min + box.max) * 0.5f;
      d = box.max - box.min;
    }
    float r = std::max(0.5f * d.length(), 1e-6f);
    float dist = r / std::sin(0.5f * kDefaultFov);
    Node node;
    node.name = "(default camera)";
    node.rest.translation = c + V3f(0, 0, dist);
    int index = int(scene_.nodes.size());
    scene_.nodes.push_back(node);
    scene_.node_order.push_back(index);
    CameraDesc cd;
    cd.name = node.name;
    cd.node = index;
    cd.yfov = kDefaultFov;
    cd.znear = std::max(1e-4f, (dist - r) * 0.5f);
    cd.fov_on_shorter_side = true;
    scene_.cameras.push_back(cd);
    log::warn_once("gltf:default camera",
                   path_ +
                       ": no perspective camera on a node: a default camera looks down -Z at "
                       "the scene's bounds over its animation (/camera)");
  }

  std::string path_;
  fs::path dir_;
  tinygltf::Model m_;
  Scene scene_;
  std::vector<std::vector<int>> mesh_prims_;         // glTF mesh -> our meshes (one per primitive)
  std::vector<PunctualLight> lights_;                // glTF lights, placed by nodes
  std::map<std::pair<int, bool>, int> texture_ids_;  // (texture, linear) -> TextureSet id
  EmbeddedImages embedded_;                          // image index -> bytes, for images in the file
  int default_material_ = 0;
  bool quantized_ = false;  // KHR_mesh_quantization: integer attributes allowed
  struct Skipped {
    size_t places = 0;
    std::string first;
    const char* what = "";
  };
  std::map<std::string, Skipped> skipped_;               // feature -> where (skip())
  std::vector<std::vector<size_t>> untargeted_;          // GltfText::untargeted_channels
  std::map<std::string, std::string> unsupported_used_;  // extensionsUsed entry -> its pointer
};

}  // namespace

Scene load_gltf(const std::string& path) {
  return Loader(path).load();
}

}  // namespace trc
