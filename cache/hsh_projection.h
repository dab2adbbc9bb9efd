// Projection of a gathered hemisphere onto hemispherical harmonics, with the
// translation gradient of every coefficient (pure math).
//   lambda_k = pi / (M N) sum_j L_j H_k(w_j) / cos(theta_j)   (cosine-distributed samples)
// Gradients generalize the irradiance translation gradient (formulas.md) from
// the weight cos(theta) to H_k: as p moves by delta, the boundary between
// elevation cells j-1, j moves by -(delta . u) cos(theta)/r, and the boundary
// between azimuth cells k-1, k by -(delta . v)/(r sin(theta)), so
//   u-term: (2 pi / N) sin(theta_b) cos(theta_b) H_k(theta_b, phi_c) (L_j - L_{j-1}) / min r
//   v-term: (theta_{j+} - theta_{j-}) H_k(theta_c, phi_b) (L_k - L_{k-1}) / min r
// which are the Ward-Heckbert terms when H_k = cos(theta).
#pragma once

#include <vector>

#include "cache/hemisphere.h"

namespace trc {

struct HshProjection {
  int order = 0;
  std::vector<Color> lambda;  // order^2
  std::vector<V3f> grad;      // order^2 * 3, local frame (z = 0), index k * 3 + c
};

HshProjection project_hsh(const HemisphereSamples& s, int order);

// Radiance reconstructed from coefficients in local direction d, clamped at >= 0.
Color eval_hsh(const std::vector<Color>& lambda, int order, const V3f& d);

}  // namespace trc
