#include "cache/hemisphere.h"

namespace trc {

Color hemisphere_irradiance(const HemisphereSamples& s) {
  Color sum(0);
  for (const Color& L : s.L) sum += L;
  return sum * (kPi / float(s.M * s.N));
}

GridChange grid_change(const HemisphereSamples& before, const HemisphereSamples& after) {
  GridChange g;
  if (before.L.size() != after.L.size() || before.dist.size() != after.dist.size())
    return g;  // not comparable cell by cell: no cell counted, so all of the change counts
  double fixed[3] = {0, 0, 0}, moved[3] = {0, 0, 0}, sq[3] = {0, 0, 0};
  for (size_t i = 0; i < after.L.size(); ++i) {
    bool same = after.dist[i] == before.dist[i];  // both INFINITY for the sky
    g.moved_cells += !same;
    for (int c = 0; c < 3; ++c) {
      double d = double(after.L[i][c]) - double(before.L[i][c]);
      if (same) {
        fixed[c] += d;
      } else {
        moved[c] += d;
        sq[c] += d * d;
      }
    }
  }
  const double norm = kPi / double(after.M * after.N);
  for (int c = 0; c < 3; ++c) {
    g.fixed[c] = float(norm * fixed[c]);
    g.moved[c] = float(norm * moved[c]);
    g.moved_noise[c] = float(norm * std::sqrt(sq[c]));
  }
  return g;
}

HemisphereIntegral integrate_hemisphere(const HemisphereSamples& s) {
  HemisphereIntegral out;
  const int M = s.M, N = s.N;
  const float norm = kPi / float(M * N);
  double inv_dist = 0;
  Color sum(0);
  V3f gr[3] = {V3f(0), V3f(0), V3f(0)}, gp[3] = {V3f(0), V3f(0), V3f(0)};

  // Irradiance, rotation gradient (Ward & Heckbert: sum v(phi) tan(theta) L), distance.
  for (size_t i = 0; i < s.dir.size(); ++i) {
    const V3f& d = s.dir[i];
    const Color& L = s.L[i];
    sum += L;
    if (std::isfinite(s.dist[i]) && s.dist[i] > 0) inv_dist += 1.0 / s.dist[i];
    float sin_t = std::sqrt(d.x * d.x + d.y * d.y);
    if (sin_t <= 0.f) continue;
    float tan_t = sin_t / std::max(d.z, 1e-3f);
    V3f v(-d.y / sin_t, d.x / sin_t, 0);  // azimuthal direction at the sample's phi
    for (int c = 0; c < 3; ++c) gr[c] += v * (L[c] * tan_t);
  }

  // Translation gradient (Krivanek et al. 2005), over the cell boundaries.
  std::vector<float> sin_edge(size_t(M) + 1), cos_edge(size_t(M) + 1);
  for (int j = 0; j <= M; ++j) {
    sin_edge[size_t(j)] = std::sqrt(float(j) / float(M));
    cos_edge[size_t(j)] = std::sqrt(std::max(0.f, 1.f - float(j) / float(M)));
  }
  auto inv_min = [](float a, float b) {
    float m = std::min(a, b);
    return std::isfinite(m) && m > 0 ? 1.f / m : 0.f;
  };
  for (int k = 0; k < N; ++k) {
    float phi_c = 2.f * kPi * (float(k) + 0.5f) / float(N);  // cell centre
    float phi_b = 2.f * kPi * float(k) / float(N);           // boundary with cell k - 1
    V3f u_k(std::cos(phi_c), std::sin(phi_c), 0);
    V3f v_b(-std::sin(phi_b), std::cos(phi_b), 0);
    int km = (k + N - 1) % N;
    for (int j = 0; j < M; ++j) {
      size_t i = s.cell(j, k);
      if (j > 0) {  // boundary between elevation cells j - 1 and j, at theta_{j-}
        size_t im = s.cell(j - 1, k);
        float w = (2.f * kPi / float(N)) * sin_edge[size_t(j)] * cos_edge[size_t(j)] *
                  cos_edge[size_t(j)] * inv_min(s.dist[i], s.dist[im]);
        for (int c = 0; c < 3; ++c) gp[c] += u_k * (w * (s.L[i][c] - s.L[im][c]));
      }
      size_t ik = s.cell(j, km);  // boundary between azimuth cells k - 1 and k
      float s2c = (float(j) + 0.5f) / float(M);
      float sin_c = std::sqrt(s2c), cos_c = std::sqrt(1.f - s2c);
      float w = cos_c * (cos_edge[size_t(j)] - cos_edge[size_t(j) + 1]) / sin_c *
                inv_min(s.dist[i], s.dist[ik]);
      for (int c = 0; c < 3; ++c) gp[c] += v_b * (w * (s.L[i][c] - s.L[ik][c]));
    }
  }

  out.E = sum * norm;
  out.harmonic_distance = inv_dist > 0 ? float(double(M * N) / inv_dist) : INFINITY;
  for (int c = 0; c < 3; ++c) {
    out.grad_r[c] = gr[c] * norm;
    out.grad_p[c] = gp[c];
  }
  return out;
}

HemisphereSamples coarse_grid(const HemisphereSamples& s) {
  HemisphereSamples c;
  c.resize(std::max(1, s.M / 2), std::max(1, s.N / 2));
  bool hits = !s.hit_instance.empty();
  if (hits) {
    c.hit_point.resize(c.dir.size());
    c.hit_instance.resize(c.dir.size());
    c.hit_prim.resize(c.dir.size());
    c.hit_uv.resize(c.dir.size());
    c.direct.resize(c.dir.size());
    c.shadow_end.resize(c.dir.size(), V3f(INFINITY));
    c.stream.resize(c.dir.size());
    c.origin = s.origin;
    c.normal = s.normal;
  }
  for (int j = 0; j < c.M; ++j)
    for (int k = 0; k < c.N; ++k) {
      size_t from = s.cell(std::min(s.M - 1, 2 * j), std::min(s.N - 1, 2 * k)), to = c.cell(j, k);
      c.dir[to] = s.dir[from];
      c.L[to] = s.L[from];
      c.dist[to] = s.dist[from];
      if (!hits) continue;
      c.hit_point[to] = s.hit_point[from];
      c.hit_instance[to] = s.hit_instance[from];
      c.hit_prim[to] = s.hit_prim[from];
      c.hit_uv[to] = s.hit_uv[from];
      c.direct[to] = s.direct[from];
      if (!s.shadow_end.empty()) c.shadow_end[to] = s.shadow_end[from];
      c.stream[to] = uint32_t(s.stream_cell(from));
    }
  return c;
}

}  // namespace trc
