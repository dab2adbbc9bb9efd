// Radiance cache splatting on the GPU (the paper's own path): OpenGL 4.5
// core through a headless EGL context (renderer/gpu). Each record is one
// instanced quad over the same conservative screen rectangle as the CPU
// splat (splat_bounds, records behind the camera included); a fragment
// shader evaluates Ward's weight, the behind test and the record's
// contribution exactly as cache/weighting.h and radiance_interpolation.h do;
// float32 additive blending sums w c and w. OpenGL blends in primitive
// order, and the quads are drawn in ascending record id, so the sums are
// taken in the CPU splat's order: the two differ only by the shader's
// rounding (see tests/test_gl_splat.cpp). Coverage per record is counted by
// atomic adds into a storage buffer.
//
// The G-buffer is uploaded as shader storage indexed as GBuffer::index, so a
// strip of camera samples (spp > 1) is splatted as the CPU splat does: the
// framebuffer is W * S pixels wide, S samples of a pixel side by side, in as
// many passes of S samples as the driver's viewport allows.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "cache/gbuffer.h"
#include "cache/radiance_record.h"
#include "cache/record_store.h"
#include "cache/splat.h"
#include "renderer/render/camera.h"

namespace trc {

using RadianceStore = BasicRecordStore<RadianceRecord>;

class GlSplat {
 public:
  // Makes the context and compiles the shaders: gpu::Unavailable where no
  // context can be made here, gpu::GlError where a shader fails.
  GlSplat();
  ~GlSplat();
  GlSplat(const GlSplat&) = delete;
  GlSplat& operator=(const GlSplat&) = delete;

  const std::string& renderer() const;

  // The records of the following runs of their kind: the live records of a
  // store, with their screen rectangles for `cam` (copied to the GPU now).
  // One set of each kind is held.
  void load(const RecordStore& store, const Camera& cam);
  void load(const RadianceStore& store, const Camera& cam);

  struct Options {
    bool radiance = false;     // which loaded set: irradiance or radiance records
    bool shade = false;        // value (irradiance, or glossy radiance) as well as weight
    const float* F = nullptr;  // radiance shading: the view's BRDF coefficients, K per point
    bool strongest = false;    // per point, the heaviest record's id (a second pass)
    std::vector<uint32_t>* coverage = nullptr;  // points touched per record id
  };
  // Splats the loaded records over the points of gb where mask is set.
  SplatResult run(const GBuffer& gb, const std::vector<uint8_t>& mask, const Options& o);

  // Splat runs since the last call (a frame's statistics).
  uint64_t take_runs() { return std::exchange(runs_, 0); }

  // True on a software renderer (llvmpipe), whose division and square root
  // are IEEE's: there the weights are the CPU's bit for bit.
  bool software() const;

  // Caps the storage block size and the framebuffer width the splat assumes
  // (0: the driver's), so that tests can make it split records into batches,
  // G-buffers into row chunks and samples into groups, as a large frame on
  // a small driver does. The storage cap applies from the next load.
  void limit(size_t storage_bytes, int width = 0);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  uint64_t runs_ = 0;
};

// Placement's coverage function through the GPU (as splat_coverage).
template <class Store>
std::function<std::vector<char>(const Store&, const std::vector<size_t>&)> gl_splat_coverage(
    GlSplat& gpu, const Camera& cam, const GBuffer& gb, const std::vector<uint8_t>& mask) {
  return [&gpu, &cam, &gb, &mask](const Store& store, const std::vector<size_t>& pixels) {
    gpu.load(store, cam);
    GlSplat::Options o;
    o.radiance = std::is_same<Store, RadianceStore>::value;
    std::vector<float> w = gpu.run(gb, mask, o).weight;
    std::vector<char> out(pixels.size());
    for (size_t i = 0; i < pixels.size(); ++i) out[i] = w[pixels[i]] > 0.f;
    return out;
  };
}

// Each record's coverage (points of mask whose S(p) holds it), through the
// GPU: as count_coverage_by_weight.
template <class Store>
void gl_count_coverage(GlSplat& gpu, Store& store, const Camera& cam, const GBuffer& gb,
                       const std::vector<uint8_t>& mask) {
  std::vector<uint32_t> cov;
  GlSplat::Options o;
  o.radiance = std::is_same<Store, RadianceStore>::value;
  o.coverage = &cov;
  gpu.load(store, cam);
  gpu.run(gb, mask, o);
  for (uint32_t id = 0; id < store.id_bound(); ++id)
    if (store.alive(id)) store.at(id).coverage = id < cov.size() ? cov[id] : 0;
}

}  // namespace trc
