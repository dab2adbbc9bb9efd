// Typed, bounds-checked reads of glTF accessors (dense and sparse). Every
// failure is an InputError naming the accessor's JSON pointer.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tinygltf {
class Model;
}

namespace trc {

class AccessorReader {
 public:
  AccessorReader(const tinygltf::Model& model, const std::string& file)
      : model_(model), file_(file) {}

  // Accessor `index` (referenced from `where`) as `components` floats per element;
  // normalized integer components are mapped to [0, 1] or [-1, 1] as glTF specifies.
  std::vector<float> floats(int index, int components, const std::string& where) const;
  // A SCALAR accessor of unsigned integers (mesh indices).
  std::vector<uint32_t> indices(int index, const std::string& where) const;
  size_t count(int index, const std::string& where) const;
  // Its componentType (TINYGLTF_COMPONENT_TYPE_*).
  int component_type(int index, const std::string& where) const;

 private:
  const tinygltf::Model& model_;
  std::string file_;
};

}  // namespace trc
