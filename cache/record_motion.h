// Records that ride with their objects (issue 16): an irradiance record born
// on an animated instance is kept in that instance's object space and placed
// in the world each frame by the instance's matrix (pure math).
// With Imath's row vectors, p_w = p_o M. Normals go by the inverse transpose.
// A translation gradient g (E(p) ~ E + (p - p_K) . g) goes the same way as a
// normal, without normalising: (x M) . g_w = x . g_o with g_o = M g_w, i.e.
// g_w = M^-T g_o. A rotation gradient (E(n) ~ E + (n_K x n) . g) turns with
// the rotation: for M = s R that is the normals' map times s (a cross product
// of unit normals does not scale), s = |det M|^(1/3).
#pragma once

#include <cmath>

#include "cache/record.h"
#include "renderer/core/math.h"

namespace trc {

struct RecordPlacement {
  M44f xform;    // object to world at the frame
  M44f inverse;  // world to object
};

inline float uniform_scale(const M44f& m) {
  float s = std::cbrt(std::abs(m.determinant()));  // an affine map's: its linear part's
  return s > 0.f && std::isfinite(s) ? s : 1.f;
}

// The record carried by a map whose points go by `points` and whose normals
// and gradients by the inverse transpose of that map, given as `normals`
// (to the world: xform, inverse; to object space: inverse, xform). `scale`
// undoes the map's uniform scale on the rotation gradient.
inline IrradianceRecord carry_record(const IrradianceRecord& r, const M44f& points,
                                     const M44f& normals, float scale) {
  IrradianceRecord o = r;
  o.p = transform_point(points, r.p);
  o.n = normalize_or(transform_normal(normals, r.n), r.n);
  for (int c = 0; c < 3; ++c) {
    o.grad_p[c] = transform_normal(normals, r.grad_p[c]);
    o.grad_r[c] = transform_normal(normals, r.grad_r[c]) * scale;
  }
  return o;
}

// The world record at this placement of an object-space record.
inline IrradianceRecord record_to_world(const IrradianceRecord& o, const RecordPlacement& at) {
  return carry_record(o, at.xform, at.inverse, uniform_scale(at.xform));
}
// Its inverse: the object-space record of a world record.
inline IrradianceRecord record_to_object(const IrradianceRecord& w, const RecordPlacement& at) {
  return carry_record(w, at.inverse, at.xform, 1.f / uniform_scale(at.xform));
}

inline V3f normal_to_world(const V3f& n, const RecordPlacement& at) {
  return normalize_or(transform_normal(at.inverse, n), n);
}
inline V3f normal_to_object(const V3f& n, const RecordPlacement& at) {
  return normalize_or(transform_normal(at.xform, n), n);
}

}  // namespace trc
