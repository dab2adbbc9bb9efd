// A radiance record's outgoing glossy radiance at a shading point.
// Its coefficients are extrapolated with their translation gradients, then
// re-expressed in the shading frame: rotation about the normal is exact (the
// record's tangent, projected into the shading plane, gives the angle); the
// tilt between the record's normal and the shading normal is not corrected:
// the incoming field is taken as turning with the normal. The weight keeps
// that tilt small (sqrt(1 - n . n_K) < a); a test measures the error it leaves
// against a record gathered at the tilted normal: under 5 % of the glossy
// radiance for tilts of 2-10 degrees, the level of the records' own noise
// (test_radiance_cache.cpp, TiltErrorIsSmallAndMeasured).
#pragma once

#include "cache/hsh.h"
#include "cache/radiance_record.h"

namespace trc {

// sum_k lambda'_k F_k: F are the BRDF coefficients of the view direction in
// `shading` (Frame of the shading normal). Not clamped: callers clamp the average.
inline Color glossy_contribution(const RadianceRecord& r, const V3f& p, const Frame& shading,
                                 const float* F) {
  const int K = hsh::count(r.order);
  V3f d = p - r.p;
  float ch[3][hsh::kMaxOrder * hsh::kMaxOrder], rot[hsh::kMaxOrder * hsh::kMaxOrder];
  V3f t = r.t - shading.n * r.t.dot(shading.n);
  float gamma = std::atan2(t.dot(shading.b), t.dot(shading.t));
  Color out(0);
  for (int c = 0; c < 3; ++c) {
    for (int k = 0; k < K; ++k) ch[c][k] = r.lambda[size_t(k)][c] + d.dot(r.grad[size_t(k) * 3 + size_t(c)]);
    hsh::rotate_z(r.order, ch[c], gamma, rot);
    float s = 0;
    for (int k = 0; k < K; ++k) s += rot[k] * F[k];
    out[c] = s;
  }
  return out;
}

}  // namespace trc
