// The bench's comparison math, apart from its runs: the Pareto front of
// (time, error) points and the path tracer's error at a time it was not run
// for, read off its points in log-log (error falls as a power of time).
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

namespace trc {

// The Pareto front of (x, y), lower better in both.
inline std::vector<bool> pareto(const std::vector<std::pair<double, double>>& p) {
  std::vector<bool> front(p.size(), true);
  for (size_t i = 0; i < p.size(); ++i)
    for (size_t j = 0; j < p.size(); ++j)
      if (j != i && p[j].first <= p[i].first && p[j].second <= p[i].second &&
          (p[j].first < p[i].first || p[j].second < p[i].second))
        front[i] = false;
  return front;
}

// y at x on the polyline through `pts` in log-log (sorted by x), extrapolated
// from the nearest segment outside it. NaN with fewer than two points.
inline double loglog_at(std::vector<std::pair<double, double>> pts, double x) {
  std::sort(pts.begin(), pts.end());
  if (pts.size() < 2 || x <= 0) return NAN;
  size_t k = 1;
  while (k + 1 < pts.size() && pts[k].first < x) ++k;
  double x0 = std::log(pts[k - 1].first), x1 = std::log(pts[k].first);
  double y0 = std::log(std::max(1e-30, pts[k - 1].second)),
         y1 = std::log(std::max(1e-30, pts[k].second));
  if (x1 == x0) return pts[k].second;
  return std::exp(y0 + (y1 - y0) * (std::log(x) - x0) / (x1 - x0));
}

}  // namespace trc
