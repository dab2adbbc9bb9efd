// Base color textures through OIIO's TextureSystem (filtered, mip-mapped,
// cached, thread-safe). The only texture user of OIIO.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

enum class TextureWrap { Repeat, Clamp, Mirror };

class TextureSet {
 public:
  TextureSet();
  ~TextureSet();
  TextureSet(TextureSet&&) noexcept;
  TextureSet& operator=(TextureSet&&) noexcept;

  // Registers an image file; throws InputError (naming `origin`) when it cannot be opened,
  // or, for a PNG or JPEG (decoded whole here), when it cannot be decoded.
  // `nearest`: glTF's NEAREST magnification filter (no interpolation between texels).
  // `linear`: the values are data (metallic-roughness, normals), never sRGB-decoded.
  int add(const std::string& path, TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
          const std::string& gltf_file, const std::string& origin, bool linear = false);
  // Registers an image held in memory (a .glb's bufferView, a data URI): the
  // same TextureSystem reads it through an IOProxy, so it is decoded, mip-mapped
  // and filtered exactly as the same file on disk. `mime` picks the decoder
  // (image/png, image/jpeg; else the bytes' signature).
  int add_memory(std::vector<unsigned char> bytes, const std::string& mime, TextureWrap wrap_s,
                 TextureWrap wrap_t, bool nearest, const std::string& gltf_file,
                 const std::string& origin, bool linear = false);
  // Linear RGB at texture coordinates (s, t); glTF's uv origin is the image's top left, as OIIO's.
  Color lookup(int id, float s, float t) const;
  // The alpha channel there (1 where the image has none).
  float alpha(int id, float s, float t) const;
  size_t size() const { return entries_.size(); }
  const std::string& path(int id) const { return entries_[size_t(id)].path; }

 private:
  struct Embedded;  // an in-memory image's bytes and its IOProxy
  struct Entry {
    std::string name;  // the TextureSystem's
    std::string path;  // the user's: the file, or "embedded:" and the image's place
    TextureWrap wrap_s, wrap_t;
    bool nearest;
    void* handle;
    bool srgb;
    std::shared_ptr<Embedded> embedded;
  };
  void release();
  // `png`: else JPEG. `label` names the image in errors.
  int add_bytes(std::vector<unsigned char> bytes, bool png, const std::string& path,
                const std::string& label, TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                const std::string& gltf_file, const std::string& origin, bool linear);
  int register_entry(const std::string& name, const std::string& path, const std::string& label,
                     TextureWrap wrap_s, TextureWrap wrap_t, bool nearest,
                     const std::string& gltf_file, const std::string& origin,
                     std::shared_ptr<Embedded> embedded, bool linear);
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::vector<Entry> entries_;
};

}  // namespace trc
