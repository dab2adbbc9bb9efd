// The solid angle a triangle subtends at a point, and directions drawn
// uniformly over it (Arvo 1995, "Stratified sampling of spherical
// triangles"). Pure math; compiled in one place (spherical_triangle.cpp), so
// the sampling side and the MIS side of direct light get the same floats.
#pragma once

#include "renderer/core/math.h"

namespace trc {

// Solid angle of triangle (v0, v1, v2) seen from p, in steradians (Van
// Oosterom and Strackee's formula: stable for small triangles, where the
// angle sum's excess cancels in float). 0 when p lies on its plane outside
// the triangle or on a vertex; 2 pi on its plane inside it.
float spherical_triangle_solid_angle(const V3f& p, const V3f& v0, const V3f& v1, const V3f& v2);

// A unit direction from p, uniform in solid angle over the triangle, from
// (u1, u2) in [0, 1)^2; `solid_angle` is spherical_triangle_solid_angle()'s
// value for the same arguments (the sampled area's range, so the density is
// exactly 1 / solid_angle). The map is continuous, so stratified pairs stay
// stratified over the triangle's solid angle. Needs solid_angle well above
// float noise (direct.cpp keeps it to kMinSphericalSolidAngle and above).
V3f sample_spherical_triangle(const V3f& p, const V3f& v0, const V3f& v1, const V3f& v2,
                              float solid_angle, float u1, float u2);

// Below this solid angle Arvo's map loses its precision in float (it
// subtracts nearly equal cosines), and the area pdf hardly varies over so
// small a triangle: direct light samples its area instead.
// Above kMaxSphericalSolidAngle the point lies almost on the triangle, where
// the angles themselves lose precision. pbrt-v4 draws the same two lines.
constexpr float kMinSphericalSolidAngle = 3e-4f;
constexpr float kMaxSphericalSolidAngle = 6.22f;

}  // namespace trc
