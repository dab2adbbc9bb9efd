// Bounds of a set of emitters for many-light sampling (pure math), after
// pbrt-v4's LightBounds (Conty Estevez and Kulla, "Importance Sampling of
// Many Lights with Adaptive Tree Splitting", 2018): a box, the total power,
// a cone holding every emitter's normal (axis w, half-angle theta_o), and how
// far past its normal a surface emits (theta_e: pi/2 for a one-sided
// triangle). LightBvh's importance() bounds how much light a set can send to
// a point from these: zero only where no emitter of the set can light it at
// all, so a sampler that picks in proportion to it is unbiased.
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

// A cone that holds both: the smallest of this construction, widened by a
// margin for rounding.
inline DirectionCone cone_union(const DirectionCone& a, const DirectionCone& b) {
  if (a.empty()) return b;
  if (b.empty()) return a;
  float ta = std::acos(std::clamp(a.cos_theta, -1.f, 1.f));
  float tb = std::acos(std::clamp(b.cos_theta, -1.f, 1.f));
  float td = angle_between(a.w, b.w);
  if (std::min(td + tb, kPi) <= ta) return a;
  if (std::min(td + ta, kPi) <= tb) return b;
  // 1e-4 rad: the rotation below rounds, and a cone a hair too narrow could
  // call a lit point dark.
  constexpr float kMargin = 1e-4f;
  float to = (ta + td + tb) / 2.f;
  if (to + kMargin >= kPi) return DirectionCone::entire_sphere();
  V3f axis = a.w.cross(b.w);
  float len = axis.length();
  // Axes nearly parallel or opposite: the cross product is mostly rounding.
  // About a's axis, every direction of b lies within td + tb (and a's within ta <= td + tb).
  if (!(len > 1e-3f)) return {a.w, std::cos(std::min(kPi, td + tb + kMargin))};
  axis /= len;
  // Rodrigues: a.w rotated by (to - ta) about axis, toward b.w.
  float r = to - ta, c = std::cos(r), s = std::sin(r);
  V3f w = a.w * c + axis.cross(a.w) * s + axis * (axis.dot(a.w) * (1.f - c));
  return {normalize_or(w, a.w), std::cos(to + kMargin)};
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

inline float safe_sqrt(float x) {
  return std::sqrt(std::max(0.f, x));
}

}  // namespace trc
