// Temporal weighting of records (paper section 4.4), pure functions.
//   tau_K = E(t_K + 1) / E(t_K)                         (eq. 7; per channel, see below)
//   w^t_K(t) = 1 / (|tau_K - 1| (t - t_K))              (eq. 9)
//   K is used at frame t iff w^t_K(t) > 1 / a_t  and  t - t_K < delta_max   (eqs. 10, 11)
// so a record lives min(delta_max, ceil(a_t / |tau - 1|)) frames, its creation
// frame included. Hard cases: E0 = E1 = 0 (dark, static) and tau = 1 exactly
// give tau = 1 (delta_max decides); E0 = 0 < E1 (a light switched on), or an
// estimate that is NaN, infinite or negative, give tau = infinity (one frame).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "cache/hemisphere.h"
#include "renderer/core/math.h"
#include "renderer/render/sphere_bvh.h"

namespace trc {

inline float temporal_ratio(float E0, float E1) {
  if (!std::isfinite(E1) || E1 < 0.f || !std::isfinite(E0) || E0 < 0.f)
    return std::numeric_limits<float>::infinity();  // no usable estimate: assume change
  if (E0 == 0.f) return E1 == 0.f ? 1.f : std::numeric_limits<float>::infinity();
  return E1 / E0;
}

// Colour-aware tau (issue 16): the channel whose relative change is largest
// decides, so red light turning green at equal luminance is a change. A
// channel's change is taken relative to max(E0_c, kChannelFloor * max_c E0):
// a channel that is nearly black cannot make noise look like change, but
// light appearing in it (0 -> 1 while the others stay) still counts, at
// 1 / kChannelFloor times its share. Grey light gives the luminance tau.
constexpr float kChannelFloor = 0.05f;

inline float temporal_ratio(const Color& E0, const Color& E1) {
  const float inf = std::numeric_limits<float>::infinity();
  for (int c = 0; c < 3; ++c)
    if (!std::isfinite(E1[c]) || E1[c] < 0.f || !std::isfinite(E0[c]) || E0[c] < 0.f) return inf;
  float peak = std::max({E0.x, E0.y, E0.z});
  if (peak == 0.f) return is_black(E1) ? 1.f : inf;
  float best = 0.f;
  for (int c = 0; c < 3; ++c) {
    float d = (E1[c] - E0[c]) / std::max(E0[c], kChannelFloor * peak);
    if (std::abs(d) > std::abs(best)) best = d;
  }
  return 1.f + best;
}

// E1 with only the change beyond its own noise (issue 16): E0 plus the
// change of the cells whose hit stayed (their light changed: a moving light,
// a mover's shadow, all of it counts) plus, per channel, the change of the
// cells where geometry moved if it exceeds z standard errors
// (GridChange::moved_noise), else none of it. 66 small movers crossing a
// few cells each way are the estimate's noise, not a change of the light; an
// object that fills many cells changes them one way, so its change stays.
// z = 0: E1 itself. Nor is the test made on fewer than kMinMovedCells
// cells: n cells' sum is at most sqrt(n) standard errors (Cauchy-Schwarz),
// so with n <= z^2 any change would pass for noise (one bright mover
// entering one cell); such a change counts whole.
constexpr int kMinMovedCells = 8;
inline Color significant_change(const Color& E0, const Color& E1, const GridChange& g, float z) {
  if (!(z > 0.f) || g.moved_cells < kMinMovedCells) return E1;
  Color out = E1;
  for (int c = 0; c < 3; ++c) {
    float m = g.moved[c], noise = z * g.moved_noise[c];
    if (m == 0.f || !std::isfinite(E1[c]) || !std::isfinite(m) || !(std::abs(m) <= noise))
      continue;                   // (no mover's part: E1 exactly, not E0 + fixed up to rounding)
    out[c] = E0[c] + g.fixed[c];  // the movers' part within its noise: none of it
  }
  return out;
}

// Temporal weight at `age` = t - t_K frames (infinite at age 0 or when tau = 1).
inline float temporal_weight(float tau, int age) {
  float d = std::abs(tau - 1.f) * float(age);
  return d > 0.f ? 1.f / d : std::numeric_limits<float>::infinity();
}

// Frames a record is used, counting its creation frame: the ages i >= 0 with
// w^t(i) > 1 / a_t and i < delta_max.
inline int lifespan(float tau, float a_t, int delta_max) {
  float change = std::abs(tau - 1.f);
  if (!(change > 0.f)) return delta_max;  // tau = 1 exactly (or NaN guarded above)
  if (!std::isfinite(change)) return 1;
  double x = double(a_t) / double(change);  // ages below x qualify
  double n = std::ceil(x);
  if (n > double(delta_max)) return delta_max;
  return std::max(1, int(n));
}

// A re-check at `age` that measured a relative change `total` since birth
// (issue 16): the life ends now once it reaches a_t (w^t = 1 / total <= 1 / a_t
// at this age; NaN ends it too); else its rate over the whole age, tau, predicts
// the rest, and the next re-check comes at twice the age if the life gets there
// (`dense`: at 1.5 times the age, 2, 3, 4, 6, 9, 13, ..., for the trend rule,
// whose lives are long and bend where sparse re-checks do not look).
// `span` (0: the age): the last frames the change came in, where it began
// later than the birth (lights that started to move): the rate is the change
// over them, and the schedule doubles the span, not the age.
struct Recheck {
  bool ended = true;
  float tau = NAN;
  int lifespan = 0;    // from birth; the age itself when ended
  int next_check = 0;  // 0: none
};
inline Recheck recheck_life(float total, int age, float a_t, int delta_max, bool dense = false,
                            int span = 0) {
  Recheck r;
  if (span <= 0 || span > age) span = age;
  if (!(total < a_t)) {
    r.lifespan = age;
    return r;
  }
  r.ended = false;
  r.tau = 1.f + total / float(span);
  // At that rate from the span's start, the change reaches a_t lifespan(tau) frames in.
  int from_rate = age - span + lifespan(r.tau, a_t, delta_max);
  r.lifespan = std::min(delta_max, std::max(age + 1, from_rate));
  int next = age + (dense ? std::max(1, span / 2) : span);
  r.next_check = next < r.lifespan ? next : 0;
  return r;
}

// Interpolated temporal gradients (issue 16): a life is drawn as a straight
// line from E(t_K) to its successor's E, so what it cannot draw is E's bend
// away from a line, not E's change. A re-check at `age` that measured E
// takes the line from E0 to E as the one drawn and returns the largest
// relative distance (per channel, as temporal_ratio) of the earlier
// measurements `seen` (age, E at that age) from it: a steady change (a
// record riding a turning cube) keeps its life, a change that speeds up,
// stops or reverses ends it. NaN, infinite or negative values give infinity.
inline float chord_deviation(const Color& E0, const std::vector<std::pair<int, Color>>& seen,
                             int age, const Color& E) {
  float worst = 0.f;
  for (const auto& [a, Ea] : seen) {
    Color line = E0 + (E - E0) * (float(a) / float(age));
    worst = std::max(worst, std::abs(temporal_ratio(line, Ea) - 1.f));
    if (!std::isfinite(worst)) break;
  }
  return std::isnan(worst) ? std::numeric_limits<float>::infinity() : worst;
}

// The share of a record's irradiance weight (cos / pi over its hemisphere)
// that a sphere (c, r) can cover from (p, n): exactly sin^2(alpha) cos(theta)
// for a sphere of angular radius alpha wholly above the horizon (the
// projected area of its cap); where it straddles the horizon, sin^2(alpha)
// (cos(theta) + sin(alpha)) / 2, which meets that at the tangent (so a
// sphere grazing the horizon does not jump) and stays above the true share
// (checked against quadrature in the tests); 1 from inside it.
inline float sphere_cover(const V3f& p, const V3f& n, const V3f& c, float r) {
  V3f v = c - p;
  float d2 = v.length2();
  if (!(d2 > r * r)) return 1.f;
  float d = std::sqrt(d2), s = r / d, cos_t = n.dot(v) / d;
  if (!(cos_t > -s)) return 0.f;         // wholly below the horizon
  if (cos_t >= s) return s * s * cos_t;  // wholly above
  return s * s * (cos_t + s) * 0.5f;     // across it: from 0 to the exact s^3, continuously
}

// How much of a record's irradiance weight a mover's bounding sphere went
// over or left, from sphere a (then) to b (now): cover(a) + cover(b) less
// twice their overlap, the overlap taken as the smaller cover times the
// fraction of the smaller cap's angular diameter that lies in the larger cap
// (0 when apart, 1 when nested). A sphere sliding across the view at a fixed
// distance keeps its cover, but not what it hides: that counts too.
// Where fa + fb is at most `below`, that sum is returned (the change cannot
// exceed it), sparing the trigonometry for the many far movers.
inline float cover_change(const V3f& p, const V3f& n, const BoundingSphere& a,
                          const BoundingSphere& b, float below = 0.f) {
  float fa = a.r < 0.f ? 0.f : sphere_cover(p, n, a.c, a.r);
  float fb = b.r < 0.f ? 0.f : sphere_cover(p, n, b.c, b.r);
  if (fa == 0.f || fb == 0.f || fa + fb <= below) return fa + fb;
  V3f va = a.c - p, vb = b.c - p;
  float da = va.length(), db = vb.length();
  if (!(da > a.r) || !(db > b.r)) return std::abs(fa - fb);  // inside either: both cover all
  float ra = std::asin(std::min(1.f, a.r / da)), rb = std::asin(std::min(1.f, b.r / db));
  float g = std::acos(std::clamp(va.dot(vb) / (da * db), -1.f, 1.f));
  float lo = std::abs(ra - rb), hi = ra + rb;
  float o = g >= hi ? 0.f : g <= lo ? 1.f : (hi - g) / (hi - lo);
  return std::max(0.f, fa + fb - 2.f * std::min(fa, fb) * o);
}

// Radiance records (a bounded variant of paper eq. 21): the largest change of
// any coefficient relative to the coefficient vector's norm, so coefficients
// near zero or changing sign cannot blow the ratio up:
//   tau = 1 + max_k |lambda_k(t+1) - lambda_k(t)| / |lambda(t)|
// Per channel, as temporal_ratio(Color): each channel's largest coefficient
// change relative to max(|lambda_c(t)|, kChannelFloor * max_c |lambda_c(t)|).
// Any non-finite coefficient, at t or t+1, is a change (one frame of life).
inline float radiance_temporal_ratio(const std::vector<Color>& l0, const std::vector<Color>& l1) {
  const float inf = std::numeric_limits<float>::infinity();
  if (l0.size() != l1.size()) return inf;
  double norm[3] = {0, 0, 0}, change[3] = {0, 0, 0};
  for (size_t k = 0; k < l0.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(l0[k][c]) || !std::isfinite(l1[k][c])) return inf;
      norm[c] += double(l0[k][c]) * l0[k][c];
      change[c] = std::max(change[c], std::abs(double(l1[k][c]) - l0[k][c]));
    }
  double peak = 0;
  for (double& n : norm) peak = std::max(peak, n = std::sqrt(n));
  if (peak == 0) return change[0] + change[1] + change[2] == 0 ? 1.f : inf;
  double best = 0;
  for (int c = 0; c < 3; ++c)
    best = std::max(best, change[c] / std::max(norm[c], double(kChannelFloor) * peak));
  return float(1.0 + best);
}

// Luminance only (the paper's rule), kept for comparison and the tests.
inline float radiance_temporal_ratio(const std::vector<float>& l0, const std::vector<float>& l1) {
  double norm = 0, change = 0;
  for (size_t k = 0; k < l0.size(); ++k) {
    if (!std::isfinite(l1[k]) || !std::isfinite(l0[k]))
      return std::numeric_limits<float>::infinity();
    norm += double(l0[k]) * l0[k];
    change = std::max(change, std::abs(double(l1[k]) - l0[k]));
  }
  norm = std::sqrt(norm);
  if (norm == 0) return change == 0 ? 1.f : std::numeric_limits<float>::infinity();
  return float(1.0 + change / norm);
}

}  // namespace trc
