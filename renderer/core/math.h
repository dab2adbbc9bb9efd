// Small math vocabulary on top of Imath. Imath uses row vectors: p' = p * M,
// so a child's world matrix is local * parent_world.
#pragma once

#include <Imath/ImathColor.h>
#include <Imath/ImathMatrix.h>
#include <Imath/ImathQuat.h>
#include <Imath/ImathVec.h>

#include <algorithm>
#include <cmath>

namespace trc {

using V2f = Imath::V2f;
using V3f = Imath::V3f;
using V4f = Imath::V4f;
using M44f = Imath::M44f;
using Quatf = Imath::Quatf;
using Color = Imath::C3f;

constexpr float kPi = 3.14159265358979323846f;
constexpr float kInvPi = 1.0f / kPi;

inline float luminance(const Color& c) {
  return 0.2126f * c.x + 0.7152f * c.y + 0.0722f * c.z;
}
inline float max_component(const Color& c) {
  return std::max(c.x, std::max(c.y, c.z));
}
inline bool is_black(const Color& c) {
  return c.x == 0.f && c.y == 0.f && c.z == 0.f;
}
inline bool is_finite(const V3f& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
inline Color mul(const Color& a, const Color& b) {
  return Color(a.x * b.x, a.y * b.y, a.z * b.z);
}

inline V3f normalize_or(const V3f& v, const V3f& fallback) {
  float l = v.length();
  return l > 0.f && std::isfinite(l) ? v / l : fallback;
}

// Mirror direction of w about n (both unit, w pointing away from the surface).
inline V3f reflect(const V3f& w, const V3f& n) {
  return 2.f * w.dot(n) * n - w;
}

// Orthonormal basis around a unit normal (Duff et al. 2017, branchless).
struct Frame {
  V3f t, b, n;
  Frame() : t(1, 0, 0), b(0, 1, 0), n(0, 0, 1) {}
  explicit Frame(const V3f& normal) : n(normal) {
    float sign = std::copysign(1.0f, n.z);
    float a = -1.0f / (sign + n.z);
    float c = n.x * n.y * a;
    t = V3f(1.0f + sign * n.x * n.x * a, sign * c, -sign * n.x);
    b = V3f(c, sign + n.y * n.y * a, -n.y);
  }
  V3f to_world(const V3f& v) const { return v.x * t + v.y * b + v.z * n; }
  V3f to_local(const V3f& v) const { return V3f(v.dot(t), v.dot(b), v.dot(n)); }
};

inline V3f transform_point(const M44f& m, const V3f& p) {
  V3f r;
  m.multVecMatrix(p, r);
  return r;
}
inline V3f transform_dir(const M44f& m, const V3f& d) {
  V3f r;
  m.multDirMatrix(d, r);
  return r;
}
// The sign of the determinant of m's linear part: negative for a mirroring
// transform, which turns a tangent frame's handedness around.
// (Node matrices are affine: the 4x4 determinant is the linear part's.)
inline float handedness(const M44f& m) {
  return m.determinant() < 0.f ? -1.f : 1.f;
}
// Normals transform with the inverse transpose; for row vectors that is n * (M^-1)^T.
inline V3f transform_normal(const M44f& inverse, const V3f& n) {
  return V3f(inverse[0][0] * n.x + inverse[0][1] * n.y + inverse[0][2] * n.z,
             inverse[1][0] * n.x + inverse[1][1] * n.y + inverse[1][2] * n.z,
             inverse[2][0] * n.x + inverse[2][1] * n.y + inverse[2][2] * n.z);
}

}  // namespace trc
