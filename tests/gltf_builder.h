// Small glTF documents for tests, written to a temporary folder: a JSON
// document built with nlohmann plus one external .bin buffer.
#pragma once

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace trc::test {

using Json = nlohmann::json;

inline std::string temp_dir(const std::string& name) {
  auto p = std::filesystem::temp_directory_path() / ("trc_test_" + name);
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

class GltfBuilder {
 public:
  GltfBuilder() {
    doc["asset"] = {{"version", "2.0"}};
    doc["scene"] = 0;
    doc["scenes"] = Json::array({{{"nodes", Json::array()}}});
    for (const char* k : {"nodes", "meshes", "materials", "accessors", "bufferViews", "cameras"})
      doc[k] = Json::array();
  }

  int floats(const std::vector<float>& v, const char* type) {
    int comps = std::string(type) == "SCALAR" ? 1
                : std::string(type) == "VEC2" ? 2
                : std::string(type) == "VEC3" ? 3
                : std::string(type) == "MAT4" ? 16
                                              : 4;
    int view = add_view(v.data(), v.size() * 4);
    doc["accessors"].push_back({{"bufferView", view},
                                {"componentType", 5126},
                                {"count", v.size() / size_t(comps)},
                                {"type", type}});
    return int(doc["accessors"].size()) - 1;
  }
  int indices(const std::vector<uint32_t>& v) {
    int view = add_view(v.data(), v.size() * 4);
    doc["accessors"].push_back(
        {{"bufferView", view}, {"componentType", 5125}, {"count", v.size()}, {"type", "SCALAR"}});
    return int(doc["accessors"].size()) - 1;
  }
  int material(const Json& m) {
    doc["materials"].push_back(m);
    return int(doc["materials"].size()) - 1;
  }
  // A Lambert material with exact kd (through extras) and optional emission.
  int lambert(float kd, float emission = 0) {
    Json m = {{"extras", {{"trc", {{"kd", {kd, kd, kd}}}}}}};
    if (emission > 0) {
      m["emissiveFactor"] = {1, 1, 1};
      m["extensions"] = {{"KHR_materials_emissive_strength", {{"emissiveStrength", emission}}}};
    }
    return material(m);
  }
  int mesh(const std::vector<float>& positions, const std::vector<uint32_t>& idx, int material) {
    Json prim = {{"attributes", {{"POSITION", floats(positions, "VEC3")}}}, {"material", material}};
    if (!idx.empty()) prim["indices"] = indices(idx);
    doc["meshes"].push_back({{"primitives", Json::array({prim})}});
    return int(doc["meshes"].size()) - 1;
  }
  // Square of half-size h in the plane y = height, facing +y (or -y when down).
  int quad_y(float h, float height, int material, bool down = false) {
    std::vector<float> p = {-h, height, -h, -h, height, h, h, height, h, h, height, -h};
    std::vector<uint32_t> i =
        down ? std::vector<uint32_t>{0, 2, 1, 0, 3, 2} : std::vector<uint32_t>{0, 1, 2, 0, 2, 3};
    return mesh(p, i, material);
  }
  int node(const Json& n, bool root = true) {
    doc["nodes"].push_back(n);
    int i = int(doc["nodes"].size()) - 1;
    if (root) doc["scenes"][0]["nodes"].push_back(i);
    return i;
  }
  int camera(const std::vector<float>& translation, float yfov = 0.8f,
             const std::vector<float>& rotation = {0, 0, 0, 1}) {
    doc["cameras"].push_back(
        {{"type", "perspective"}, {"perspective", {{"yfov", yfov}, {"znear", 0.01}}}});
    return node({{"camera", doc["cameras"].size() - 1},
                 {"translation", translation},
                 {"rotation", rotation}});
  }
  int light(const Json& l, const std::vector<float>& translation,
            const std::vector<float>& rotation = {0, 0, 0, 1}) {
    doc["extensionsUsed"] = {"KHR_lights_punctual"};
    doc["extensions"]["KHR_lights_punctual"]["lights"].push_back(l);
    int li = int(doc["extensions"]["KHR_lights_punctual"]["lights"].size()) - 1;
    return node({{"translation", translation},
                 {"rotation", rotation},
                 {"extensions", {{"KHR_lights_punctual", {{"light", li}}}}}});
  }
  // One animation clip moving `node`'s translation through keys (linear):
  // values holds three floats per time.
  void animate_translation(int node, const std::vector<float>& times,
                           const std::vector<float>& values) {
    int in = floats(times, "SCALAR"), out = floats(values, "VEC3");
    doc["animations"].push_back(
        {{"samplers", {{{"input", in}, {"output", out}}}},
         {"channels", {{{"sampler", 0}, {"target", {{"node", node}, {"path", "translation"}}}}}}});
  }
  // Writes name.gltf and name.bin into dir; returns the .gltf path.
  std::string write(const std::string& dir, const std::string& name = "scene") {
    Json d = doc;
    d["buffers"] = Json::array({{{"uri", name + ".bin"}, {"byteLength", bin.size()}}});
    std::ofstream(dir + "/" + name + ".bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bin.data()), std::streamsize(bin.size()));
    std::ofstream(dir + "/" + name + ".gltf") << d.dump(1);
    return dir + "/" + name + ".gltf";
  }

  // Writes name.glb into dir (the document and its buffer in one file, the
  // buffer without a uri, as the spec has it); returns its path.
  std::string write_glb(const std::string& dir, const std::string& name = "scene") {
    Json d = doc;
    std::vector<uint8_t> b = bin;
    while (b.size() % 4) b.push_back(0);
    d["buffers"] = Json::array({{{"byteLength", b.size()}}});
    std::string json = d.dump();
    while (json.size() % 4) json.push_back(' ');
    std::vector<uint8_t> out;
    auto u32 = [&](uint32_t v) {
      for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
    };
    u32(0x46546C67);  // "glTF"
    u32(2);
    u32(uint32_t(12 + 8 + json.size() + 8 + b.size()));
    u32(uint32_t(json.size()));
    u32(0x4E4F534A);  // "JSON"
    out.insert(out.end(), json.begin(), json.end());
    u32(uint32_t(b.size()));
    u32(0x004E4942);  // "BIN"
    out.insert(out.end(), b.begin(), b.end());
    std::ofstream(dir + "/" + name + ".glb", std::ios::binary)
        .write(reinterpret_cast<const char*>(out.data()), std::streamsize(out.size()));
    return dir + "/" + name + ".glb";
  }
  // A bufferView holding raw bytes (an embedded image); returns its index.
  int bytes_view(const std::vector<uint8_t>& bytes) { return add_view(bytes.data(), bytes.size()); }

  Json doc;
  std::vector<uint8_t> bin;

 private:
  int add_view(const void* data, size_t bytes) {
    size_t off = bin.size();
    bin.resize(off + bytes);
    std::memcpy(bin.data() + off, data, bytes);
    doc["bufferViews"].push_back({{"buffer", 0}, {"byteOffset", off}, {"byteLength", bytes}});
    return int(doc["bufferViews"].size()) - 1;
  }
};

// A settings file next to a scene.
inline std::string write_settings(const std::string& dir, const Json& s,
                                  const std::string& name = "job.json") {
  std::ofstream(dir + "/" + name) << s.dump(1);
  return dir + "/" + name;
}

// A still room: `floor` under a back wall of `wall` (materials of b), a
// camera at (0, 1, 3) facing them and an emissive quad above (strength 10).
// Writes scene.gltf into dir; returns the path of its settings file.
inline std::string still_room(GltfBuilder& b, const std::string& dir, int floor, int wall) {
  b.node({{"mesh", b.mesh({-2, 0, -2, -2, 0, 2, 2, 0, 2, 2, 0, -2}, {0, 1, 2, 0, 2, 3}, floor)}});
  b.node({{"mesh", b.mesh({-2, 0, -2, 2, 0, -2, 2, 3, -2, -2, 3, -2}, {0, 1, 2, 0, 2, 3}, wall)}});
  b.camera({0, 1, 3});
  int lamp = b.material(
      {{"emissiveFactor", {1, 1, 1}},
       {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 10.0}}}}}});
  b.node({{"mesh", b.quad_y(0.3f, 2.5f, lamp, true)}});
  b.write(dir);
  return write_settings(dir, {{"scene", "scene.gltf"}});
}

}  // namespace trc::test
