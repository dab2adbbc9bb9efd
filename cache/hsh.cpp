#include "cache/hsh.h"

#include <cmath>

namespace trc::hsh {
namespace {

// Associated Legendre P_l^m(x), 0 <= m <= l < order, with the Condon-Shortley
// phase, by the standard stable recurrences; p[l * order + m].
void legendre(int order, double x, double* p) {
  double s = std::sqrt(std::max(0.0, 1.0 - x * x));
  double pmm = 1.0;
  for (int m = 0; m < order; ++m) {
    if (m > 0) pmm *= -double(2 * m - 1) * s;  // P_m^m = (-1)^m (2m-1)!! s^m
    p[m * order + m] = pmm;
    if (m + 1 < order) p[(m + 1) * order + m] = x * double(2 * m + 1) * pmm;
    for (int l = m + 2; l < order; ++l)
      p[l * order + m] = (x * double(2 * l - 1) * p[(l - 1) * order + m] -
                          double(l + m - 1) * p[(l - 2) * order + m]) /
                         double(l - m);
  }
}

double norm_k(int l, int m) {
  double log_k = 0.5 * (std::log(double(2 * l + 1)) + std::lgamma(double(l - m + 1)) -
                        std::log(2.0 * M_PI) - std::lgamma(double(l + m + 1)));
  return std::exp(log_k);
}

// K_l^m for every l < kMaxOrder, m <= l, at index l * kMaxOrder + m; computed once.
const double* k_table() {
  static const std::vector<double> table = [] {
    std::vector<double> t(size_t(kMaxOrder) * kMaxOrder, 0.0);
    for (int l = 0; l < kMaxOrder; ++l)
      for (int m = 0; m <= l; ++m) t[size_t(l * kMaxOrder + m)] = norm_k(l, m);
    return t;
  }();
  return table.data();
}

}  // namespace

void eval(int order, double cos_theta, double phi, double* out) {
  double p[kMaxOrder * kMaxOrder];
  legendre(order, 2.0 * cos_theta - 1.0, p);
  const double* k = k_table();
  const double sqrt2 = std::sqrt(2.0);
  for (int l = 0; l < order; ++l) {
    out[index(l, 0)] = k[l * kMaxOrder] * p[l * order];
    for (int m = 1; m <= l; ++m) {
      double base = sqrt2 * k[l * kMaxOrder + m] * p[l * order + m];
      out[index(l, m)] = base * std::cos(m * phi);
      out[index(l, -m)] = base * std::sin(m * phi);
    }
  }
}

void eval(int order, const V3f& dir, float* out) {
  double ct = std::clamp(double(dir.z), 0.0, 1.0);
  double phi = std::atan2(double(dir.y), double(dir.x));
  double d[kMaxOrder * kMaxOrder];
  eval(order, ct, phi, d);
  for (int i = 0; i < count(order); ++i) out[i] = float(d[i]);
}

void rotate_z(int order, const float* in, float gamma, float* out) {
  for (int l = 0; l < order; ++l) {
    out[index(l, 0)] = in[index(l, 0)];
    for (int m = 1; m <= l; ++m) {
      float c = std::cos(float(m) * gamma), s = std::sin(float(m) * gamma);
      float a = in[index(l, m)], b = in[index(l, -m)];
      out[index(l, m)] = a * c - b * s;
      out[index(l, -m)] = a * s + b * c;
    }
  }
}

}  // namespace trc::hsh
