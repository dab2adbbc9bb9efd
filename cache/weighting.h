// Ward's weight and the record set S(p) (paper eqs. 1-4), pure functions.
//   error  e_K(p) = |p - p_K| / R_K + sqrt(1 - n . n_K)      w_K = 1 / e_K
//   K in S(p)  iff  e_K(p) < a  and K is not behind p
//   E_K(p) = E_K + (n_K x n) . grad_r + (p - p_K) . grad_p, clamped at >= 0 per channel
#pragma once

#include <cmath>

#include "cache/record.h"

namespace trc {

// Any record kind with p, n, R (irradiance and radiance records share the weight).

// Ward's error term; 0 at the record itself.
template <class Rec>
inline float ward_error(const Rec& r, const V3f& p, const V3f& n) {
  float cosn = std::min(1.f, n.dot(r.n));
  return (p - r.p).length() / r.R + std::sqrt(std::max(0.f, 1.f - cosn));
}

// Weight for an error; the cap keeps a query at a record's own position finite.
inline float ward_weight(float error) { return 1.f / std::max(error, 1e-6f); }

// "Behind" test (Ward): p is in front of the record's tangent plane, averaged with
// the query normal, within a small tolerance relative to the record's radius.
template <class Rec>
inline bool in_front(const Rec& r, const V3f& p, const V3f& n) {
  return (p - r.p).dot(0.5f * (n + r.n)) > -0.01f * r.R;
}

// The record's contribution at (p, n) if it is in S(p): returns false otherwise.
template <class Rec>
inline bool record_weight(const Rec& r, const V3f& p, const V3f& n, float a, float& w) {
  float e = ward_error(r, p, n);
  if (!(e < a) || !in_front(r, p, n)) return false;
  w = ward_weight(e);
  return true;
}

// Irradiance extrapolated from the record with its gradients (paper eq. 4).
inline Color extrapolate(const IrradianceRecord& r, const V3f& p, const V3f& n) {
  V3f axis = r.n.cross(n), d = p - r.p;
  float c[3];
  for (int i = 0; i < 3; ++i)
    c[i] = std::max(0.f, r.E[i] + axis.dot(r.grad_r[i]) + d.dot(r.grad_p[i]));
  return Color(c[0], c[1], c[2]);
}

}  // namespace trc
