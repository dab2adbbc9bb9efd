// Image error and flicker (design/evaluation.md), pure functions on RGB
// buffers of equal size.
//   RMSE    = sqrt(mean((x - r)^2)) over pixels and channels
//   relMSE  = mean((x - r)^2 / (r^2 + 0.01))
//   flicker = mean over pixels, channels and t of |(x_t - x_{t-1}) - (r_t - r_{t-1})| / mean(r)
#pragma once

#include <cmath>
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
    for (int c = 0; c < 3; ++c) s += std::pow(double(x[i][c]) - r[i][c], 2) / (double(r[i][c]) * r[i][c] + 0.01);
  return x.empty() ? 0 : s / (3.0 * double(x.size()));
}

inline double mean(const std::vector<Color>& x) {
  double s = 0;
  for (const Color& c : x) s += (double(c.x) + c.y + c.z) / 3;
  return x.empty() ? 0 : s / double(x.size());
}

// Sequences of frames (each a pixel buffer), result x against reference r.
inline double flicker(const std::vector<std::vector<Color>>& x, const std::vector<std::vector<Color>>& r) {
  if (x.size() < 2) return 0;
  double s = 0, m = 0;
  size_t n = 0;
  for (size_t t = 1; t < x.size(); ++t)
    for (size_t i = 0; i < x[t].size(); ++i)
      for (int c = 0; c < 3; ++c) {
        s += std::abs((double(x[t][i][c]) - x[t - 1][i][c]) - (double(r[t][i][c]) - r[t - 1][i][c]));
        ++n;
      }
  for (const auto& f : r) m += mean(f);
  m /= double(r.size());
  return m > 0 ? s / double(n) / m : 0;
}

}  // namespace trc::metrics
