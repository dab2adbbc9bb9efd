// The normalized Phong lobe projected on hemispherical harmonics, for each
// view direction: F_k(w_o) = integral f_s(w, w_o) cos(theta) H_k(w) dw with
// f_s = (e + 2) / (2 pi) max(0, cos alpha)^e (a white lobe; multiply by ks).
// Tabulated once per exponent over the view elevation at phi_o = 0, by
// stratified lobe sampling; other azimuths by exact rotation about the normal.
// Outgoing glossy radiance is then ks * sum_k lambda_k F_k(w_o).
#pragma once

#include <vector>

#include "renderer/core/math.h"

namespace trc {

class PhongHshTable {
 public:
  PhongHshTable(float exponent, int order, int theta_steps = 64, int samples_per_axis = 96);
  // F(w_o) for a local view direction (z = normal), into F[0..order^2).
  void eval(const V3f& wo_local, float* F) const;
  float exponent() const { return e_; }
  int order() const { return order_; }

 private:
  float e_;
  int order_, steps_;
  std::vector<float> rows_;  // steps_ rows of order^2, view elevation theta_o = i / (steps - 1) * pi / 2
};

// Largest Phong exponent that `order` bands reproduce well enough to be cached
// (the documented fallback rule: sharper lobes are traced): e <= 2 n^2.
inline float max_cached_exponent(int order) { return 2.f * float(order * order); }

}  // namespace trc
