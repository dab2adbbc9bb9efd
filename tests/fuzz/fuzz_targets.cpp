#include "fuzz_targets.h"

#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "cache/cache_file.h"
#include "integrators/registry.h"
#include "renderer/core/error.h"
#include "renderer/core/log.h"
#include "renderer/render/job.h"
#include "renderer/scene/gltf_loader.h"

namespace trc::fuzz {
namespace {

namespace fs = std::filesystem;

std::string g_message;

// A file of its own per process: the readers take paths.
std::string put(const uint8_t* data, size_t size, const std::string& name) {
  static const fs::path dir = fs::temp_directory_path() / ("trc_fuzz_" + std::to_string(getpid()));
  static bool made = [] {
    fs::create_directories(dir);
    log::set_level(log::Level::Error);  // warnings once per input would drown the fuzzer's output
    return true;
  }();
  (void)made;
  std::string p = (dir / name).string();
  std::ofstream(p, std::ios::binary | std::ios::trunc)
      .write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return p;
}

template <class F>
Outcome guarded(F&& f) {
  try {
    f();
    return Outcome::Accepted;
  } catch (const InputError& e) {
    g_message = e.what();
    return Outcome::Refused;
  }
}

}  // namespace

Outcome gltf(const uint8_t* data, size_t size) {
  bool glb = size >= 4 && std::string(reinterpret_cast<const char*>(data), 4) == "glTF";
  std::string p = put(data, size, glb ? "in.glb" : "in.gltf");
  return guarded([&] {
    Scene scene = load_gltf(p);
    // What a session checks before building the accel and at every frame.
    scene.check_bounds(scene.at(0.f), "at rest");
    scene.check_bounds(scene.at(scene.anim_end), "at the end");
  });
}

Outcome settings(const uint8_t* data, size_t size) {
  std::string p = put(data, size, "in.trc.json");
  return guarded([&] {
    Settings s = Settings::load(all_settings(), p);
    Job::from(s);
    create_integrator(s);
  });
}

Outcome cache_file(const uint8_t* data, size_t size) {
  // The checksum made to match, as a file made by someone else would: what
  // is fuzzed is every check behind it.
  std::string bytes(reinterpret_cast<const char*>(data), size);
  if (bytes.size() >= 16) {
    uint64_t sum = bytes_hash(bytes.substr(0, bytes.size() - 8));
    std::memcpy(bytes.data() + bytes.size() - 8, &sum, 8);
  }
  std::string p = put(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), "in.trccache");
  return guarded([&] {
    CacheFileData d = read_cache_file(p);
    // What shading does with a file: every version evaluated at every frame of its life.
    for (const RecordVersion& v : d.versions) v.at(v.end - 1);
    for (const RadianceVersion& v : d.radiance) v.at(v.end - 1);
  });
}

const std::string& last_message() {
  return g_message;
}

}  // namespace trc::fuzz
