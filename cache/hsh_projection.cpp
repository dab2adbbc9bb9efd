#include "cache/hsh_projection.h"

#include "cache/hsh.h"

namespace trc {

HshProjection project_hsh(const HemisphereSamples& s, int order) {
  HshProjection out;
  out.order = order;
  const int K = hsh::count(order), M = s.M, N = s.N;
  out.lambda.assign(size_t(K), Color(0));
  out.grad.assign(size_t(K) * 3, V3f(0));
  float H[hsh::kMaxOrder * hsh::kMaxOrder];
  const float norm = kPi / float(M * N);
  for (size_t i = 0; i < s.dir.size(); ++i) {
    if (is_black(s.L[i])) continue;
    hsh::eval(order, s.dir[i], H);
    float w = norm / std::max(s.dir[i].z, 1e-3f);
    for (int k = 0; k < K; ++k) out.lambda[size_t(k)] += s.L[i] * (H[k] * w);
  }
  auto inv_min = [](float a, float b) {
    float m = std::min(a, b);
    return std::isfinite(m) && m > 0 ? 1.f / m : 0.f;
  };
  for (int k = 0; k < N; ++k) {
    float phi_c = 2.f * kPi * (float(k) + 0.5f) / float(N);
    float phi_b = 2.f * kPi * float(k) / float(N);
    V3f u_k(std::cos(phi_c), std::sin(phi_c), 0);
    V3f v_b(-std::sin(phi_b), std::cos(phi_b), 0);
    int km = (k + N - 1) % N;
    for (int j = 0; j < M; ++j) {
      size_t i = s.cell(j, k);
      if (j > 0) {
        size_t im = s.cell(j - 1, k);
        float f = inv_min(s.dist[i], s.dist[im]);
        Color dL = s.L[i] - s.L[im];
        if (f > 0.f && !is_black(dL)) {
          float sb = std::sqrt(float(j) / float(M)), cb = std::sqrt(1.f - float(j) / float(M));
          hsh::eval(order, V3f(sb * std::cos(phi_c), sb * std::sin(phi_c), cb), H);
          float w = (2.f * kPi / float(N)) * sb * cb * f;
          for (int c = 0; c < 3; ++c)
            for (int q = 0; q < K; ++q) out.grad[size_t(q) * 3 + size_t(c)] += u_k * (w * H[q] * dL[c]);
        }
      }
      size_t ik = s.cell(j, km);
      float f = inv_min(s.dist[i], s.dist[ik]);
      Color dL = s.L[i] - s.L[ik];
      if (f > 0.f && !is_black(dL)) {
        float t0 = std::asin(std::sqrt(float(j) / float(M))), t1 = std::asin(std::sqrt(float(j + 1) / float(M)));
        float tc = std::asin(std::sqrt((float(j) + 0.5f) / float(M)));
        hsh::eval(order, V3f(std::sin(tc) * std::cos(phi_b), std::sin(tc) * std::sin(phi_b), std::cos(tc)), H);
        float w = (t1 - t0) * f;
        for (int c = 0; c < 3; ++c)
          for (int q = 0; q < K; ++q) out.grad[size_t(q) * 3 + size_t(c)] += v_b * (w * H[q] * dL[c]);
      }
    }
  }
  return out;
}

Color eval_hsh(const std::vector<Color>& lambda, int order, const V3f& d) {
  float H[hsh::kMaxOrder * hsh::kMaxOrder];
  hsh::eval(order, d, H);
  Color L(0);
  for (int k = 0; k < hsh::count(order); ++k) L += lambda[size_t(k)] * H[k];
  return Color(std::max(L.x, 0.f), std::max(L.y, 0.f), std::max(L.z, 0.f));
}

}  // namespace trc
