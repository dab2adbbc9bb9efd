// An irradiance record: data only. Everything the interpolation, the octree
// and the temporal policy need, in 128 bytes (the paper's records averaged
// about 250 bytes; the budget for a live record is 200 with its
// octree slot).
#pragma once

#include <cstdint>

#include "renderer/core/math.h"

namespace trc {

struct IrradianceRecord {
  V3f p;               // position (world)
  V3f n;               // unit normal (world), on the side the record was seen from
  Color E;             // indirect irradiance, W/m^2
  float R;             // harmonic-mean distance after clamps and limits; influence radius is a * R
  V3f grad_r[3];       // rotation gradient, per channel (world): E(n) ~ E + (n_K x n) . grad_r
  V3f grad_p[3];       // translation gradient, per channel (world): E(p) ~ E + (p - p_K) . grad_p
  int32_t frame = 0;   // creation frame t_K
  uint32_t coverage = 0;  // pixels its splat touched in the last frame it was used
};

static_assert(sizeof(IrradianceRecord) <= 128, "irradiance records must stay compact");
inline size_t heap_bytes(const IrradianceRecord&) { return 0; }

}  // namespace trc
