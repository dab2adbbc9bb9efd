// Rays, hits, and the self-intersection rule for secondary rays.
#pragma once

#include <cmath>

#include "renderer/core/math.h"

namespace trc {

struct Ray {
  V3f o, d;  // d need not be unit; t is in units of |d|
  float tnear = 0, tfar = INFINITY;
};

// Where a traced ray went: the points o + s d for s in [0, t] (t = INFINITY:
// it escaped; for a shadow ray, its whole extent).
struct RaySegment {
  V3f o, d;
  float t = INFINITY;
};

// What a ray hit: the instance (glTF node + primitive) and the triangle,
// so later passes can move the point with its object's transform.
struct Hit {
  float t = INFINITY;
  int instance = -1;
  int prim = -1;
  float u = 0, v = 0;  // barycentrics of vertices 1 and 2
  bool valid() const { return instance >= 0; }
};

// Secondary rays start off the surface by a few float steps of the hit
// coordinates' magnitude, on the side they leave to, and ignore hits closer
// than a small tnear: an offset point in a corner can land on the adjacent
// wall, where the offset alone does not help.
inline float surface_epsilon(const V3f& p) {
  float m = std::max(std::abs(p.x), std::max(std::abs(p.y), std::abs(p.z)));
  return (m + 1.f) * 0x1p-19f;  // 16 float steps at the magnitude of p (>= 1)
}
inline V3f offset_origin(const V3f& p, const V3f& ng_unit, const V3f& dir) {
  float eps = surface_epsilon(p);
  return ng_unit.dot(dir) >= 0.f ? p + eps * ng_unit : p - eps * ng_unit;
}
// A record's gather starts a few epsilons toward the eye that saw its point.
// On a seam (a wall's lowest row of points, on the floor's plane) a ray bound
// into the other surface starts on that plane, meets it under tnear and passes
// beneath: a record there saw half its hemisphere as a miss (E a third of its
// neighbours', on cube_in_a_box). The way to the eye is free space, so a step
// along it leaves both planes. No step where the eye is behind the surface.
inline V3f gather_origin(const V3f& p, const V3f& ng_unit, const V3f& eye) {
  V3f d = eye - p;
  float len = d.length();
  if (!(len > 0.f) || !(d.dot(ng_unit) > 0.f)) return p;
  return p + d * (std::min(32.f * surface_epsilon(p), 0.5f * len) / len);
}

inline Ray spawn_ray(const V3f& p, const V3f& ng_unit, const V3f& dir) {
  Ray r;
  r.o = offset_origin(p, ng_unit, dir);
  r.d = dir;
  r.tnear = surface_epsilon(p);
  return r;
}
// Shadow ray from p to q, both on surfaces; stops short of q by the same epsilons.
inline Ray spawn_shadow_ray(const V3f& p, const V3f& ng_unit, const V3f& q) {
  Ray r = spawn_ray(p, ng_unit, q - p);
  float dist = (q - r.o).length();
  r.d = (q - r.o) / dist;
  r.tfar = std::max(r.tnear, dist - 2.f * surface_epsilon(q));
  return r;
}

}  // namespace trc
