// Hemispherical harmonics (Gautron, Krivanek, Pattanaik, Bouatouch 2004):
// an orthonormal basis on the upper hemisphere (theta in [0, pi/2]), built
// from associated Legendre functions of x = 2 cos(theta) - 1:
//   H_l^0        = K_l^0 P_l^0(x)
//   H_l^m (m>0)  = sqrt(2) K_l^m cos(m phi) P_l^m(x)
//   H_l^m (m<0)  = sqrt(2) K_l^|m| sin(|m| phi) P_l^|m|(x)
//   K_l^m        = sqrt((2l + 1) (l - |m|)! / (2 pi (l + |m|)!))
// P_l^m includes the Condon-Shortley phase (-1)^m, everywhere. K is computed
// through log-gamma, so high orders do not overflow. Order n means bands
// l < n: n^2 functions, index k = l^2 + l + m.
#pragma once

#include <vector>

#include "renderer/core/math.h"

namespace trc::hsh {

constexpr int kMaxOrder = 16;  // 256 functions
inline int count(int order) { return order * order; }
inline int index(int l, int m) { return l * l + l + m; }

// All n^2 basis values at a local direction (z = normal, z >= 0), into out[0..n^2).
void eval(int order, const V3f& dir, float* out);
// The same at (cos theta, phi), in double precision (tests, tables).
void eval(int order, double cos_theta, double phi, double* out);

// Rotates coefficients about the normal by gamma: the function f(theta, phi)
// becomes f(theta, phi - gamma). Exact; mixes each (l, m), (l, -m) pair.
void rotate_z(int order, const float* in, float gamma, float* out);

}  // namespace trc::hsh
