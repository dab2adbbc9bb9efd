// Radiance cache splatting (Gautron et al. 2005; the paper's GPU path) on the
// CPU: each record's sphere of influence is bounded on screen by a rectangle;
// every pixel inside evaluates the record's weight against the G-buffer and
// accumulates w E_K(p) and w. The image is their ratio. Pixels left with no
// weight are where records are missing; each record counts the pixels it
// touched (its coverage, the paper's occlusion query).
//
// Work is split by screen tiles, each summing its records in ascending id, so
// the result is independent of the thread count and equal to the octree
// gather's bit for bit.
#pragma once

#include <vector>

#include "cache/gbuffer.h"
#include "cache/record_store.h"
#include "renderer/render/camera.h"

namespace trc {

struct SplatResult {
  std::vector<Color> E;          // per pixel, the interpolated irradiance
  std::vector<float> weight;     // per pixel, sum of weights (0: not covered)
  std::vector<uint32_t> strongest;  // per pixel, id of the heaviest record
};

// Screen rectangle [x0, x1) x [y0, y1) that bounds the sphere (c, r); false when empty.
bool splat_bounds(const Camera& cam, const V3f& c, float r, int& x0, int& y0, int& x1, int& y1);

// Splats every live record; sets each record's coverage.
SplatResult splat_records(RecordStore& store, const Camera& cam, const GBuffer& gb);
// Sum of weights per pixel only (placement's zero-weight test); the store is not changed.
std::vector<float> splat_weights(const RecordStore& store, const Camera& cam, const GBuffer& gb);

}  // namespace trc
