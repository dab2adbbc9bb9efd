// Record radius policy, pure functions (Krivanek et al. 2006; Tabellion &
// Lamorlette 2004):
//   1. gradient limiting: R <- min(R, E_c / |grad_p E_c|) per channel, so the
//      linear extrapolation cannot reach negative irradiance inside the radius;
//   2. clamp to [R_min, R_max], the screen-space limits; when R is raised by
//      R_min, grad_p is scaled by R / R_min so it does not extrapolate further;
//   3. neighbour clamping (applied by the store): R_new <- min(R_new, R_j + |p - p_j|).
#pragma once

#include <cmath>

#include "renderer/core/math.h"

namespace trc {

struct RadiusResult {
  float R;
  float gradient_scale;  // multiply grad_p by this
};

inline RadiusResult limit_radius(float harmonic, const Color& E, const V3f grad_p[3], float R_min,
                                 float R_max) {
  float R = harmonic;
  for (int c = 0; c < 3; ++c) {
    float g = grad_p[c].length();
    if (g > 0.f && std::isfinite(g)) R = std::min(R, std::max(E[c], 0.f) / g);
  }
  RadiusResult out{std::clamp(R, R_min, R_max), 1.f};
  if (out.R > R) out.gradient_scale = R / out.R;  // R may be 0: the gradient is dropped
  return out;
}

// Radius limits from the record's pixel footprint (world size of one pixel at
// its distance): its influence radius a R is kept within [min_px, max_px] pixels.
inline void screen_radius_limits(float footprint, float a, float min_px, float max_px, float& R_min,
                                 float& R_max) {
  R_min = min_px * footprint / a;
  R_max = max_px * footprint / a;
}

}  // namespace trc
