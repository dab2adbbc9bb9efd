#include "renderer/scene/gltf_accessor.h"

#include <tiny_gltf.h>

#include <cstring>

#include "renderer/core/error.h"

namespace trc {
namespace {

constexpr size_t kMaxZeroElements = size_t(1) << 22;  // at most 512 MiB of doubles (MAT4)

struct View {  // where an accessor's elements are in memory
  const unsigned char* data = nullptr;
  size_t stride = 0;
};

size_t component_size(int type) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return 1;
    case TINYGLTF_COMPONENT_TYPE_SHORT:
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
      return 2;
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
    case TINYGLTF_COMPONENT_TYPE_FLOAT:
      return 4;
    default:
      return 0;
  }
}

double read_component(const unsigned char* p, int type, bool normalized) {
  switch (type) {
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
      int8_t v;
      std::memcpy(&v, p, 1);
      return normalized ? std::max(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
      return normalized ? *p / 255.0 : *p;
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
      int16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? std::max(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
      uint16_t v;
      std::memcpy(&v, p, 2);
      return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
      uint32_t v;
      std::memcpy(&v, p, 4);
      return v;
    }
    case TINYGLTF_COMPONENT_TYPE_FLOAT: {
      float v;
      std::memcpy(&v, p, 4);
      return v;
    }
  }
  return 0;
}

// Checks that `count` elements of `elem_size` bytes at `offset` in buffer view `bv` fit.
View locate(const tinygltf::Model& m, const std::string& file, int bv_index, size_t offset,
            size_t count, size_t elem_size, const std::string& where) {
  if (bv_index < 0 || size_t(bv_index) >= m.bufferViews.size())
    throw InputError(file, where + "/bufferView",
                     "buffer view " + std::to_string(bv_index) + " out of range (" +
                         std::to_string(m.bufferViews.size()) + " buffer views)");
  const tinygltf::BufferView& bv = m.bufferViews[size_t(bv_index)];
  std::string bvw = "/bufferViews/" + std::to_string(bv_index);
  if (bv.buffer < 0 || size_t(bv.buffer) >= m.buffers.size())
    throw InputError(file, bvw + "/buffer",
                     "buffer " + std::to_string(bv.buffer) + " out of range");
  const tinygltf::Buffer& buf = m.buffers[size_t(bv.buffer)];
  // Written so that no sum can wrap: offsets near 2^64 must fail, not pass.
  if (bv.byteOffset > buf.data.size() || bv.byteLength > buf.data.size() - bv.byteOffset)
    throw InputError(file, bvw,
                     "extends past the end of buffer " + std::to_string(bv.buffer) + " (" +
                         std::to_string(bv.byteOffset) + " + " + std::to_string(bv.byteLength) +
                         " > " + std::to_string(buf.data.size()) + " bytes)");
  size_t stride = bv.byteStride ? bv.byteStride : elem_size;
  if (bv.byteStride && bv.byteStride < elem_size)
    throw InputError(file, bvw + "/byteStride",
                     "stride " + std::to_string(bv.byteStride) + " is smaller than an element (" +
                         std::to_string(elem_size) + " bytes, " + where + ")");
  bool fits = offset <= bv.byteLength && elem_size <= bv.byteLength - offset;
  if (fits && count > 0) fits = (count - 1) <= (bv.byteLength - offset - elem_size) / stride;
  if (count > 0 && !fits)
    throw InputError(file, where,
                     std::to_string(count) + " elements do not fit in buffer view " +
                         std::to_string(bv_index) + " (" + std::to_string(bv.byteLength) +
                         " bytes)");
  return {buf.data.data() + bv.byteOffset + offset, stride};
}

int type_components(int type) {
  switch (type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    case TINYGLTF_TYPE_MAT4:
      return 16;
    default:
      return 0;
  }
}

const tinygltf::Accessor& get(const tinygltf::Model& m, const std::string& file, int index,
                              const std::string& where) {
  if (index < 0 || size_t(index) >= m.accessors.size())
    throw InputError(file, where,
                     "accessor " + std::to_string(index) + " out of range (" +
                         std::to_string(m.accessors.size()) + " accessors)");
  return m.accessors[size_t(index)];
}

// All components of an accessor as doubles (dense data, then sparse substitution).
std::vector<double> read_all(const tinygltf::Model& m, const std::string& file, int index, int want,
                             const std::string& where) {
  const tinygltf::Accessor& a = get(m, file, index, where);
  std::string aw = "/accessors/" + std::to_string(index);
  int comps = type_components(a.type);
  if (comps != want)
    throw InputError(file, aw + "/type",
                     "has " + std::to_string(comps) + " components, expected " +
                         std::to_string(want) + " (referenced from " + where + ")");
  size_t csize = component_size(a.componentType);
  if (!csize) throw InputError(file, aw + "/componentType", "unknown component type");
  // Bounds before allocation: elements backed by a buffer view fit in it; an
  // accessor of zeros (no view) is at most kMaxZeroElements.
  View v;
  if (a.bufferView >= 0)
    v = locate(m, file, a.bufferView, a.byteOffset, a.count, csize * size_t(comps), aw);
  else if (a.count > kMaxZeroElements)
    throw InputError(file, aw + "/count",
                     std::to_string(a.count) + " elements without a buffer view (more than " +
                         std::to_string(kMaxZeroElements) + ")");
  std::vector<double> out(a.count * size_t(comps), 0.0);
  if (a.bufferView >= 0) {
    for (size_t i = 0; i < a.count; ++i)
      for (int c = 0; c < comps; ++c)
        out[i * size_t(comps) + size_t(c)] = read_component(
            v.data + i * v.stride + size_t(c) * csize, a.componentType, a.normalized);
  }
  if (a.sparse.isSparse) {
    std::string sw = aw + "/sparse";
    if (a.sparse.count < 0 || size_t(a.sparse.count) > a.count)
      throw InputError(file, sw + "/count", "must be in [0, count]");
    size_t n = size_t(a.sparse.count);
    int itype = a.sparse.indices.componentType;
    size_t isize = component_size(itype);
    if (itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        itype != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      throw InputError(file, sw + "/indices/componentType",
                       "sparse indices must be unsigned integers");
    View iv = locate(m, file, a.sparse.indices.bufferView, size_t(a.sparse.indices.byteOffset), n,
                     isize, sw + "/indices");
    View vv = locate(m, file, a.sparse.values.bufferView, size_t(a.sparse.values.byteOffset), n,
                     csize * size_t(comps), sw + "/values");
    for (size_t i = 0; i < n; ++i) {
      size_t target = size_t(read_component(iv.data + i * isize, itype, false));
      if (target >= a.count)
        throw InputError(file, sw + "/indices",
                         "index " + std::to_string(target) + " out of range (" +
                             std::to_string(a.count) + " elements)");
      for (int c = 0; c < comps; ++c)
        out[target * size_t(comps) + size_t(c)] = read_component(
            vv.data + i * csize * size_t(comps) + size_t(c) * csize, a.componentType, a.normalized);
    }
  }
  return out;
}

}  // namespace

int AccessorReader::component_type(int index, const std::string& where) const {
  return get(model_, file_, index, where).componentType;
}

size_t AccessorReader::count(int index, const std::string& where) const {
  return get(model_, file_, index, where).count;
}

std::vector<float> AccessorReader::floats(int index, int components,
                                          const std::string& where) const {
  std::vector<double> d = read_all(model_, file_, index, components, where);
  std::vector<float> f(d.size());
  for (size_t i = 0; i < d.size(); ++i) {
    f[i] = float(d[i]);
    if (!std::isfinite(f[i]))
      throw InputError(
          file_, "/accessors/" + std::to_string(index),
          "element " + std::to_string(i / size_t(components)) + " is not a finite number");
  }
  return f;
}

std::vector<uint32_t> AccessorReader::indices(int index, const std::string& where) const {
  const tinygltf::Accessor& a = get(model_, file_, index, where);
  if (a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
      a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
      a.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
    throw InputError(file_, "/accessors/" + std::to_string(index) + "/componentType",
                     "mesh indices must be unsigned integers");
  std::vector<double> d = read_all(model_, file_, index, 1, where);
  return std::vector<uint32_t>(d.begin(), d.end());
}

}  // namespace trc
