// Image error and flicker (design/evaluation.md), pure functions on RGB
// buffers of equal size.
//   RMSE    = sqrt(mean((x - r)^2)) over pixels and channels
//   relMSE  = mean((x - r)^2 / (r^2 + 0.01))
//   flicker = mean over pixels, channels and t of |(x_t - x_{t-1}) - (r_t - r_{t-1})| / mean(r)
#pragma once

#include <cmath>
#include <cstdint>
#include <vector>

#include "renderer/core/math.h"

namespace trc::metrics {

inline double rmse(const std::vector<Color>& x, const std::vector<Color>& r) {
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (int c = 0; c < 3; ++c) s += std::pow(double(x[i][c]) - r[i][c], 2);
  return x.empty() ? 0 : std::sqrt(s / (3.0 * double(x.size())));
}

inline double rel_mse(const std::vector<Color>& x, const std::vector<Color>& r) {
  double s = 0;
  for (size_t i = 0; i < x.size(); ++i)
    for (int c = 0; c < 3; ++c)
      s += std::pow(double(x[i][c]) - r[i][c], 2) / (double(r[i][c]) * r[i][c] + 0.01);
  return x.empty() ? 0 : s / (3.0 * double(x.size()));
}

inline double mean(const std::vector<Color>& x) {
  double s = 0;
  for (const Color& c : x) s += (double(c.x) + c.y + c.z) / 3;
  return x.empty() ? 0 : s / double(x.size());
}

// Silhouette and seam pixels (design/evaluation.md's edge error): where the
// depth jumps by over 5 % of the nearer depth, or the normal turns by over
// ~25 degrees, or hit meets background, between a pixel and a 4-neighbour.
// depth 0 is background. Pure function of the reference's AOVs.
inline std::vector<uint8_t> edge_mask(const std::vector<float>& depth,
                                      const std::vector<V3f>& normal, int w, int h) {
  std::vector<uint8_t> m(depth.size(), 0);
  auto jump = [&](size_t a, size_t b) {
    bool ha = depth[a] > 0, hb = depth[b] > 0;
    if (ha != hb) return true;
    if (!ha) return false;
    if (std::abs(depth[a] - depth[b]) > 0.05f * std::min(depth[a], depth[b])) return true;
    return normal[a].dot(normal[b]) < 0.9f;
  };
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      size_t i = size_t(y) * size_t(w) + size_t(x);
      if (x + 1 < w && jump(i, i + 1)) m[i] = m[i + 1] = 1;
      if (y + 1 < h && jump(i, i + size_t(w))) m[i] = m[i + size_t(w)] = 1;
    }
  return m;
}

// RMSE over the pixels where mask is set (0 when none is).
inline double masked_rmse(const std::vector<Color>& x, const std::vector<Color>& r,
                          const std::vector<uint8_t>& mask) {
  double s = 0;
  size_t n = 0;
  for (size_t i = 0; i < x.size(); ++i)
    if (mask[i]) {
      for (int c = 0; c < 3; ++c) s += std::pow(double(x[i][c]) - r[i][c], 2);
      ++n;
    }
  return n ? std::sqrt(s / (3.0 * double(n))) : 0;
}

// Sequences of frames (each a pixel buffer), result x against reference r.
inline double flicker(const std::vector<std::vector<Color>>& x,
                      const std::vector<std::vector<Color>>& r) {
  if (x.size() < 2) return 0;
  double s = 0, m = 0;
  size_t n = 0;
  for (size_t t = 1; t < x.size(); ++t)
    for (size_t i = 0; i < x[t].size(); ++i)
      for (int c = 0; c < 3; ++c) {
        s +=
            std::abs((double(x[t][i][c]) - x[t - 1][i][c]) - (double(r[t][i][c]) - r[t - 1][i][c]));
        ++n;
      }
  for (const auto& f : r) m += mean(f);
  m /= double(r.size());
  return m > 0 ? s / double(n) / m : 0;
}

}  // namespace trc::metrics
