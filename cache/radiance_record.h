// A radiance record (Krivanek et al. 2005): incoming radiance at p over the
// hemisphere of n, as hemispherical-harmonics coefficients in the record's
// frame (t, n x t, n), with a translation gradient per coefficient and
// channel. No rotation gradient: coefficients are re-expressed in the
// shading frame instead (see radiance_interpolation.h).
#pragma once

#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc {

struct RadianceRecord {
  V3f p;
  V3f n;  // unit normal
  V3f t;  // unit tangent: the frame's x axis (Frame(n).t at creation)
  float R = 0;
  int32_t frame = 0;
  uint32_t coverage = 0;
  int order = 0;                // bands: order^2 coefficients
  std::vector<Color> lambda;    // order^2
  std::vector<V3f> grad;        // order^2 * 3: d lambda_k[c] / dp (world), index k * 3 + c
};

inline size_t heap_bytes(const RadianceRecord& r) {
  return r.lambda.capacity() * sizeof(Color) + r.grad.capacity() * sizeof(V3f);
}

}  // namespace trc
