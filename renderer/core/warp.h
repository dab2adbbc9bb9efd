// Sampling warps from [0,1)^2 to directions and shapes, with their pdfs.
// Directions are in a local frame with z along the normal.
#pragma once

#include <cmath>

#include "renderer/core/math.h"

namespace trc::warp {

inline V3f cosine_hemisphere(float u1, float u2) {
  float r = std::sqrt(u1);
  float phi = 2.f * kPi * u2;
  return V3f(r * std::cos(phi), r * std::sin(phi), std::sqrt(std::max(0.f, 1.f - u1)));
}
inline float cosine_hemisphere_pdf(float cos_theta) {
  return cos_theta > 0.f ? cos_theta * kInvPi : 0.f;
}

// Lobe p(w) = (e + 1)/(2 pi) cos^e(alpha) around +z.
inline V3f phong_lobe(float e, float u1, float u2) {
  float cos_a = std::pow(u1, 1.f / (e + 1.f));
  float sin_a = std::sqrt(std::max(0.f, 1.f - cos_a * cos_a));
  float phi = 2.f * kPi * u2;
  return V3f(sin_a * std::cos(phi), sin_a * std::sin(phi), cos_a);
}
inline float phong_lobe_pdf(float e, float cos_a) {
  return cos_a > 0.f ? (e + 1.f) * (0.5f * kInvPi) * std::pow(cos_a, e) : 0.f;
}

// Uniform barycentrics on a triangle (b0, b1); b2 = 1 - b0 - b1.
inline V2f uniform_triangle(float u1, float u2) {
  float s = std::sqrt(u1);
  return V2f(1.f - s, u2 * s);
}

inline V3f uniform_sphere(float u1, float u2) {
  float z = 1.f - 2.f * u1;
  float r = std::sqrt(std::max(0.f, 1.f - z * z));
  float phi = 2.f * kPi * u2;
  return V3f(r * std::cos(phi), r * std::sin(phi), z);
}

// Power heuristic with beta = 2 (Veach).
inline float power_heuristic(float pa, float pb) {
  float a = pa * pa, b = pb * pb;
  return a + b > 0.f ? a / (a + b) : 0.f;
}

}  // namespace trc::warp
