// Piecewise-constant distributions for importance sampling (pure math), as
// pbrt's Distribution1D/2D: a 1D one over [0, 1) from n non-negative values,
// and a 2D one as a marginal over rows with a conditional per row; and a
// guide table that finds a CDF entry in a step or two.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

namespace trc {

// std::upper_bound(cdf, u) for a non-decreasing `cdf`, the same index bit for
// bit, searching one bucket's entries (a step or two, unless many lights of
// little power share a bucket): G buckets (a power of two, about the
// cdf's size) each hold where the answers for u in [k/G, (k+1)/G) lie. u G
// and k / G are exact in float for a power-of-two G, so a bucket's bounds
// hold exactly. A light pick over japanese_interior's 2,210 emitters was a
// 12-step binary search of cache misses, 3 % of the shading pass.
class CdfGuide {
 public:
  CdfGuide() = default;
  explicit CdfGuide(const std::vector<float>& cdf) {
    size_t g = 1;
    while (g < cdf.size() && g < (size_t(1) << 16)) g <<= 1;
    g_ = float(g);
    first_.resize(g + 1);
    for (size_t k = 0; k <= g; ++k)  // the first entry above the bucket's start
      first_[k] = uint32_t(std::upper_bound(cdf.begin(), cdf.end(), float(k) / g_) - cdf.begin());
  }
  size_t upper_bound(const std::vector<float>& cdf, float u) const {
    if (!(u >= 0.f && u < 1.f) || first_.empty())  // outside [0, 1), NaN: the plain search
      return size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin());
    size_t k = size_t(u * g_);
    // Entries before first_[k] are <= k / G <= u; entry first_[k + 1] is > (k + 1) / G > u.
    auto lo = cdf.begin() + first_[k], hi = cdf.begin() + first_[k + 1];
    return size_t(std::upper_bound(lo, hi, u) - cdf.begin());
  }

 private:
  float g_ = 1.f;
  std::vector<uint32_t> first_;
};

class Distribution1D {
 public:
  Distribution1D() = default;
  // `f` >= 0; all zero (or empty after filtering) is sampled uniformly.
  explicit Distribution1D(std::vector<float> f) : f_(std::move(f)), cdf_(f_.size() + 1, 0.f) {
    double sum = 0;
    std::vector<double> acc(f_.size() + 1, 0.0);
    for (size_t i = 0; i < f_.size(); ++i) acc[i + 1] = sum += double(std::max(f_[i], 0.f));
    integral_ = float(sum / double(std::max<size_t>(1, f_.size())));
    for (size_t i = 1; i <= f_.size(); ++i)
      cdf_[i] = sum > 0 ? float(acc[i] / sum) : float(double(i) / double(f_.size()));
    if (!f_.empty()) cdf_.back() = 1.f;
  }
  size_t size() const { return f_.size(); }
  float integral() const { return integral_; }  // mean of f over [0, 1)
  // A point in [0, 1) with density pdf (relative to the uniform one) and its bin.
  float sample(float u, float& pdf, size_t& bin) const {
    size_t i = size_t(std::upper_bound(cdf_.begin(), cdf_.end(), u) - cdf_.begin());
    i = std::clamp<size_t>(i, 1, f_.size()) - 1;
    float width = cdf_[i + 1] - cdf_[i];
    float du = width > 0.f ? (u - cdf_[i]) / width : 0.5f;
    du = std::clamp(du, 0.f, 0x1.fffffep-1f);
    bin = i;
    pdf = density(i);
    return std::min((float(i) + du) / float(f_.size()), 0x1.fffffep-1f);
  }
  // Density of bin i relative to the uniform one (f_i / mean f).
  float density(size_t i) const {
    if (integral_ > 0.f) return std::max(f_[i], 0.f) / integral_;
    return 1.f;
  }

 private:
  std::vector<float> f_;
  std::vector<float> cdf_;
  float integral_ = 0;
};

// Over [0, 1)^2 from a row-major w x h grid of values: (u, v) with v the row.
class Distribution2D {
 public:
  Distribution2D() = default;
  Distribution2D(const std::vector<float>& f, int w, int h) : w_(w), h_(h) {
    std::vector<float> marginal(static_cast<size_t>(h), 0.f);
    rows_.reserve(size_t(h));
    for (int y = 0; y < h; ++y) {
      rows_.emplace_back(std::vector<float>(f.begin() + long(y) * w, f.begin() + long(y + 1) * w));
      marginal[size_t(y)] = rows_.back().integral();
    }
    marginal_ = Distribution1D(std::move(marginal));
  }
  // (u, v) in [0, 1)^2 and its density over the unit square.
  void sample(float u1, float u2, float& u, float& v, float& pdf) const {
    float pv, pu;
    size_t row, col;
    v = marginal_.sample(u2, pv, row);
    u = rows_[row].sample(u1, pu, col);
    pdf = pv * pu;
  }
  float pdf(float u, float v) const {
    size_t x = std::min(size_t(std::max(0.f, u) * float(w_)), size_t(w_ - 1));
    size_t y = std::min(size_t(std::max(0.f, v) * float(h_)), size_t(h_ - 1));
    return marginal_.density(y) * rows_[y].density(x);
  }

 private:
  int w_ = 0, h_ = 0;
  std::vector<Distribution1D> rows_;
  Distribution1D marginal_;
};

}  // namespace trc
