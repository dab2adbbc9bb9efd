#include "cache/phong_hsh.h"

#include "cache/hsh.h"
#include "renderer/core/warp.h"

namespace trc {

PhongHshTable::PhongHshTable(float exponent, int order, int theta_steps, int spa)
    : e_(exponent), order_(order), steps_(theta_steps) {
  const int K = hsh::count(order);
  rows_.assign(size_t(steps_) * size_t(K), 0.f);
  std::vector<double> H(static_cast<size_t>(K)), acc(static_cast<size_t>(K));
  for (int i = 0; i < steps_; ++i) {
    double to = double(i) / double(steps_ - 1) * M_PI / 2;
    V3f wo(float(std::sin(to)), 0, float(std::cos(to)));
    Frame lobe(reflect(wo, V3f(0, 0, 1)));
    std::fill(acc.begin(), acc.end(), 0.0);
    // f cos / pdf = (e + 2) / (e + 1) * cos(theta) over the lobe's samples above the horizon.
    for (int a = 0; a < spa; ++a)
      for (int b = 0; b < spa; ++b) {
        V3f w = lobe.to_world(warp::phong_lobe(e_, (float(a) + 0.5f) / float(spa), (float(b) + 0.5f) / float(spa)));
        if (w.z <= 0.f) continue;
        hsh::eval(order, double(w.z), std::atan2(double(w.y), double(w.x)), H.data());
        for (int k = 0; k < K; ++k) acc[size_t(k)] += double(w.z) * H[size_t(k)];
      }
    double scale = double(e_ + 2) / double(e_ + 1) / double(spa * spa);
    for (int k = 0; k < K; ++k) rows_[size_t(i * K + k)] = float(acc[size_t(k)] * scale);
  }
}

void PhongHshTable::eval(const V3f& wo, float* F) const {
  const int K = hsh::count(order_);
  float to = std::acos(std::clamp(wo.z, 0.f, 1.f));
  float x = to / (kPi / 2) * float(steps_ - 1);
  int i0 = std::min(int(x), steps_ - 2);
  float f = x - float(i0);
  float row[hsh::kMaxOrder * hsh::kMaxOrder];
  for (int k = 0; k < K; ++k)
    row[k] = (1 - f) * rows_[size_t(i0 * K + k)] + f * rows_[size_t((i0 + 1) * K + k)];
  // The table is at phi_o = 0; the lobe for azimuth phi_o is the same function rotated by phi_o.
  hsh::rotate_z(order_, row, std::atan2(wo.y, wo.x), F);
}

}  // namespace trc
