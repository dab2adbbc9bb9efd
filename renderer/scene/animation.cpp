#include "renderer/scene/animation.h"

#include <algorithm>

namespace trc {
namespace {

// Finds key k with times[k] <= t < times[k+1] and the fraction s in [0, 1).
// Returns false when t is outside the keys (then k is the key to hold).
bool locate(const std::vector<float>& times, float t, size_t& k, float& s) {
  if (times.size() < 2 || t <= times.front()) {
    k = 0;
    s = 0;
    return false;
  }
  if (t >= times.back()) {
    k = times.size() - 1;
    s = 0;
    return false;
  }
  k = size_t(std::upper_bound(times.begin(), times.end(), t) - times.begin()) - 1;
  s = (t - times[k]) / (times[k + 1] - times[k]);
  return true;
}

// Component c of key k's value (skipping tangents for cubic splines).
float value(const Track& tr, size_t k, int c) {
  int n = tr.components();
  size_t stride = tr.interpolation == Interpolation::CubicSpline ? 3 * n : n;
  size_t offset = tr.interpolation == Interpolation::CubicSpline ? n : 0;
  return tr.values[k * stride + offset + c];
}
float in_tangent(const Track& tr, size_t k, int c) {
  return tr.values[k * 3 * tr.components() + c];
}
float out_tangent(const Track& tr, size_t k, int c) {
  return tr.values[k * 3 * tr.components() + 2 * tr.components() + c];
}

// Evaluates component c; `linear` decides the in-between rule for LINEAR.
float component(const Track& tr, float t, int c) {
  size_t k;
  float s;
  if (!locate(tr.times, t, k, s)) return value(tr, k, c);
  switch (tr.interpolation) {
    case Interpolation::Step:
      return value(tr, k, c);
    case Interpolation::Linear:
      return (1 - s) * value(tr, k, c) + s * value(tr, k + 1, c);
    case Interpolation::CubicSpline: {
      float td = tr.times[k + 1] - tr.times[k];
      float s2 = s * s, s3 = s2 * s;
      return (2 * s3 - 3 * s2 + 1) * value(tr, k, c) +
             td * (s3 - 2 * s2 + s) * out_tangent(tr, k, c) +
             (-2 * s3 + 3 * s2) * value(tr, k + 1, c) + td * (s3 - s2) * in_tangent(tr, k + 1, c);
    }
  }
  return 0;
}

Quatf key_quat(const Track& tr, size_t k) {
  // glTF order x, y, z, w; Imath's constructor takes (w, x, y, z).
  return Quatf(value(tr, k, 3), value(tr, k, 0), value(tr, k, 1), value(tr, k, 2));
}

}  // namespace

V3f sample_vec3(const Track& track, float t) {
  return V3f(component(track, t, 0), component(track, t, 1), component(track, t, 2));
}

Quatf sample_quat(const Track& track, float t) {
  size_t k;
  float s;
  if (track.interpolation == Interpolation::Linear && locate(track.times, t, k, s)) {
    return Imath::slerpShortestArc(key_quat(track, k).normalized(),
                                   key_quat(track, k + 1).normalized(), s);
  }
  Quatf q(component(track, t, 3), component(track, t, 0), component(track, t, 1),
          component(track, t, 2));
  return q.normalized();
}

std::vector<float> sample_weights(const Track& track, float t) {
  std::vector<float> w(size_t(track.width));
  for (int c = 0; c < track.width; ++c) w[size_t(c)] = component(track, t, c);
  return w;
}

}  // namespace trc
