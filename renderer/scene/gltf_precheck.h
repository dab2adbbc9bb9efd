// What trc checks before tinygltf sees a glTF file: the GLB container, the
// JSON's syntax and nesting depth (tinygltf's parser recurses), the asset
// version, the JSON types of the fields the loader reads (tinygltf skips a
// wrongly typed field silently: ["a", 0, 0] as a translation would be the
// origin), and external files named by their pointer.
#pragma once

#include <string>
#include <vector>

namespace trc {

struct GltfText {
  std::string json;     // the document
  bool binary = false;  // from a GLB container
  // Per animation, the channels with no target node (legal: an extension may
  // name what they animate), which tinygltf drops: the loader warns about
  // them and numbers the others by their place in the file.
  std::vector<std::vector<size_t>> untargeted_channels;
};

// `bytes` are the whole file. Throws InputError naming `file` and the place.
GltfText precheck_gltf(const std::string& bytes, const std::string& file, const std::string& dir);

// Percent-decoding of a relative URI; InputError on a malformed escape.
std::string decode_uri(const std::string& uri, const std::string& file, const std::string& where);

}  // namespace trc
