// Bounds of a set of emitters for many-light sampling (pure math), after
// pbrt-v4's LightBounds (Conty Estevez and Kulla, "Importance Sampling of
// Many Lights with Adaptive Tree Splitting", 2018): a box, the total power,
// a cone holding every emitter's normal (axis w, half-angle theta_o), and how
// far past its normal a surface emits (theta_e: pi/2 for a one-sided
// triangle). importance() bounds how much light the set can send to a point:
// zero only where no emitter of the set can light it at all, so a sampler
// that picks in proportion to it is unbiased.
#pragma once

#include <Imath/ImathBox.h>

#include "renderer/core/math.h"

namespace trc {

// A cone of directions: every w' with w'.w >= cos_theta. Empty: cos_theta = +inf.
struct DirectionCone {
  V3f w{0, 0, 1};
  float cos_theta = INFINITY;
  bool empty() const { return cos_theta == INFINITY; }
  static DirectionCone entire_sphere() { return {V3f(0, 0, 1), -1.f}; }
};

// The angle between unit vectors, accurate near 0 and pi (unlike acos of the dot).
inline float angle_between(const V3f& a, const V3f& b) {
  if (a.dot(b) < 0.f) return kPi - 2.f * std::asin(std::min(1.f, (a + b).length() / 2.f));
  return 2.f * std::asin(std::min(1.f, (b - a).length() / 2.f));
}

// The smallest cone (of this construction) that holds both.
inline DirectionCone cone_union(const DirectionCone& a, const DirectionCone& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  float ta = std::acos(std::clamp(a.cos_theta, -1.f, 1.f));
  float tb = std::acos(std::clamp(b.cos_theta, -1.f, 1.f));
  float td = angle_between(a.w, b.w);
  if (std::min(td + tb, kPi) <= ta) return a;
  if (std::min(td + ta, kPi) <= tb) return b;
  // A margin of 1e-4 rad: the rotation below rounds, and a cone a hair too
  // narrow could call a lit point dark.
  float to = (ta + td + tb) / 2.f + 1e-4f;
  if (to >= kPi) return DirectionCone::entire_sphere();
  V3f axis = a.w.cross(b.w);
  float len = axis.length();
  if (!(len > 0.f)) return DirectionCone::entire_sphere();
  axis /= len;
  // Rodrigues: a.w rotated by (to - ta) about axis, toward b.w.
  float r = to - ta, c = std::cos(r), s = std::sin(r);
  V3f w = a.w * c + axis.cross(a.w) * s + axis * (axis.dot(a.w) * (1.f - c));
  return {normalize_or(w, a.w), std::cos(to)};
}

struct LightBounds {
  Imath::Box3f box;  // empty: no emitter
  V3f w{0, 0, 1};    // the normals' cone axis
  float phi = 0;     // power (the pick's weight)
  float cos_o = 1;   // the normals' cone: cos theta_o
  float cos_e = 0;   // the emission's spread past the normals: cos theta_e
  bool two_sided = false;
};

inline LightBounds bounds_union(const LightBounds& a, const LightBounds& b) {
  if (a.phi == 0.f) return b;
  if (b.phi == 0.f) return a;
  DirectionCone c = cone_union({a.w, a.cos_o}, {b.w, b.cos_o});
  LightBounds u;
  u.box = a.box;
  u.box.extendBy(b.box);
  u.w = c.w;
  u.phi = a.phi + b.phi;
  u.cos_o = c.cos_theta;
  u.cos_e = std::min(a.cos_e, b.cos_e);
  u.two_sided = a.two_sided || b.two_sided;
  return u;
}

// cos(max(0, A - B)) and sin(max(0, A - B)) from the angles' sines and cosines.
inline float cos_sub_clamped(float sin_a, float cos_a, float sin_b, float cos_b) {
  return cos_a > cos_b ? 1.f : cos_a * cos_b + sin_a * sin_b;
}
inline float sin_sub_clamped(float sin_a, float cos_a, float sin_b, float cos_b) {
  return cos_a > cos_b ? 0.f : sin_a * cos_b - cos_a * sin_b;
}
inline float safe_sqrt(float x) {
  return std::sqrt(std::max(0.f, x));
}

// How much light the set may send to point p of geometric normal n (a
// reflecting surface: only its front side, n . wi > 0, receives). A bound's
// shape, not a value: power times the largest cosine at the emitters and at p
// over the box's directions, over the squared distance to the box's centre
// (at least the box's squared half-diagonal, so a point at or in the box does
// not get an infinite weight).
inline float importance(const LightBounds& b, const V3f& p, const V3f& n) {
  if (b.phi == 0.f) return 0.f;
  V3f pc = (b.box.min + b.box.max) * 0.5f;
  V3f to_p = p - pc;
  float d2 = to_p.length2();
  float r2 = (b.box.max - b.box.min).length2() * 0.25f;  // bounding sphere about pc
  // The cone of directions from p to the box: everything when p is inside.
  float cos_b = -1.f, sin_b = 0.f;
  if (d2 > r2) {
    float sin2 = r2 / d2;
    cos_b = safe_sqrt(1.f - sin2);
    sin_b = std::sqrt(sin2);
  }
  float d = std::sqrt(d2);
  V3f wi = d > 0.f ? to_p / d : V3f(0, 0, 1);  // box centre to p
  float cos_w = b.w.dot(wi);
  if (b.two_sided) cos_w = std::abs(cos_w);
  float sin_w = safe_sqrt(1.f - cos_w * cos_w);
  float sin_o = safe_sqrt(1.f - b.cos_o * b.cos_o);
  // The angle from the normals' cone to p, less the box's spread as seen from p.
  float cos_x = cos_sub_clamped(sin_w, cos_w, sin_o, b.cos_o);
  float sin_x = sin_sub_clamped(sin_w, cos_w, sin_o, b.cos_o);
  float cos_l = cos_sub_clamped(sin_x, cos_x, sin_b, cos_b);
  if (cos_l <= b.cos_e) return 0.f;
  // At p: the angle from n to the box, less the box's spread.
  float cos_i = -wi.dot(n);
  float sin_i = safe_sqrt(1.f - cos_i * cos_i);
  float cos_p = cos_sub_clamped(sin_i, cos_i, sin_b, cos_b);
  if (cos_p <= 0.f) return 0.f;
  return b.phi * cos_l * cos_p / std::max(d2, r2);
}

}  // namespace trc
