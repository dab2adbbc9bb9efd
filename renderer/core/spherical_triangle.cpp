#include "renderer/core/spherical_triangle.h"

namespace trc {

namespace {

// The part of v orthogonal to unit w, normalized (fallback: any unit vector
// orthogonal to w).
V3f orthogonal_part(const V3f& v, const V3f& w) {
  return normalize_or(v - v.dot(w) * w, Frame(w).t);
}

}  // namespace

float spherical_triangle_solid_angle(const V3f& p, const V3f& v0, const V3f& v1, const V3f& v2) {
  V3f a = normalize_or(v0 - p, V3f(0)), b = normalize_or(v1 - p, V3f(0)),
      c = normalize_or(v2 - p, V3f(0));
  if (a == V3f(0) || b == V3f(0) || c == V3f(0)) return 0.f;
  float triple = std::abs(a.dot(b.cross(c)));
  float omega = 2.f * std::atan2(triple, 1.f + a.dot(b) + b.dot(c) + c.dot(a));
  return std::isfinite(omega) ? std::max(omega, 0.f) : 0.f;
}

V3f sample_spherical_triangle(const V3f& p, const V3f& v0, const V3f& v1, const V3f& v2,
                              float solid_angle, float u1, float u2) {
  // Arvo's notation: vertices A, B, C on the unit sphere; alpha the angle at
  // A; c the arc A-B. The first number picks the sub-triangle A-B-C' of area
  // u1 * solid_angle (C' on arc A-C), the second a point on arc B-C' with the
  // right density.
  V3f A = normalize_or(v0 - p, V3f(0, 0, 1)), B = normalize_or(v1 - p, V3f(0, 0, 1)),
      C = normalize_or(v2 - p, V3f(0, 0, 1));
  V3f n_ab = normalize_or(A.cross(B), V3f(0, 0, 1));
  V3f n_ac = normalize_or(A.cross(C), V3f(0, 0, 1));
  // alpha from its cosine and sine (no inverse trigonometry), and
  // sin, cos of (area - alpha) from one sincos of the area.
  float cos_alpha = std::clamp(n_ab.dot(n_ac), -1.f, 1.f);
  float sin_alpha = std::min(1.f, n_ab.cross(n_ac).length());
  float area = u1 * solid_angle;
  float sin_a = std::sin(area), cos_a = std::cos(area);
  float s = sin_a * cos_alpha - cos_a * sin_alpha;
  float t = cos_a * cos_alpha + sin_a * sin_alpha;
  float u = t - cos_alpha;
  float v = s + sin_alpha * A.dot(B);
  float den = (v * s + u * t) * sin_alpha;
  float q = den != 0.f ? ((v * t - u * s) * cos_alpha - v) / den : 1.f;
  q = std::clamp(q, -1.f, 1.f);
  V3f c_hat = q * A + std::sqrt(std::max(0.f, 1.f - q * q)) * orthogonal_part(C, A);
  float z = 1.f - u2 * (1.f - c_hat.dot(B));
  z = std::clamp(z, -1.f, 1.f);
  return normalize_or(z * B + std::sqrt(std::max(0.f, 1.f - z * z)) * orthogonal_part(c_hat, B), B);
}

}  // namespace trc
