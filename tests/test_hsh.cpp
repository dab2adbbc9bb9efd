// Hemispherical harmonics: orthonormality, projection and reconstruction,
// exact rotation about the normal, high orders, and the Phong BRDF projection
// against brute-force integration.
#include <gtest/gtest.h>

#include <cmath>

#include "cache/hsh.h"
#include "cache/hsh_projection.h"
#include "cache/phong_hsh.h"
#include "renderer/core/sampler.h"
#include "renderer/core/warp.h"

using namespace trc;

namespace {

// Midpoint quadrature over the hemisphere in (cos theta, phi): area-preserving.
template <class F>
double hemisphere_integral(const F& f, int nz = 200, int np = 400) {
  double sum = 0;
  for (int i = 0; i < nz; ++i)
    for (int j = 0; j < np; ++j) {
      double z = (i + 0.5) / nz, phi = 2 * M_PI * (j + 0.5) / np;
      sum += f(z, phi);
    }
  return sum * (2 * M_PI) / (double(nz) * np);
}

HemisphereSamples sample_function(const std::function<Color(const V3f&)>& L, int M = 64,
                                  int N = 64) {
  HemisphereSamples s;
  s.resize(M, N);
  Sampler rng(3);
  for (int j = 0; j < M; ++j)
    for (int k = 0; k < N; ++k) {
      V3f d = hemisphere_direction(j, k, M, N, rng.next(), rng.next());
      s.dir[s.cell(j, k)] = d;
      s.L[s.cell(j, k)] = L(d);
      s.dist[s.cell(j, k)] = 1;
    }
  return s;
}

double reconstruction_rms(const std::function<Color(const V3f&)>& L, int order) {
  HshProjection p = project_hsh(sample_function(L), order);
  double e = 0;
  int n = 0;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 80; ++j) {
      double z = (i + 0.5) / 40, phi = 2 * M_PI * (j + 0.5) / 80, r = std::sqrt(1 - z * z);
      V3f d(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z));
      e += std::pow(double(eval_hsh(p.lambda, order, d).x - L(d).x), 2);
      ++n;
    }
  return std::sqrt(e / n);
}

}  // namespace

TEST(Hsh, OrthonormalOnTheHemisphere) {
  const int order = 6, K = hsh::count(order);
  std::vector<double> gram(size_t(K * K), 0);
  std::vector<double> H(static_cast<size_t>(K));
  const int nz = 300, np = 300;
  for (int i = 0; i < nz; ++i)
    for (int j = 0; j < np; ++j) {
      double z = (i + 0.5) / nz, phi = 2 * M_PI * (j + 0.5) / np;
      hsh::eval(order, z, phi, H.data());
      for (int a = 0; a < K; ++a)
        for (int b = 0; b < K; ++b) gram[size_t(a * K + b)] += H[size_t(a)] * H[size_t(b)];
    }
  double worst_diag = 0, worst_off = 0;
  for (int a = 0; a < K; ++a)
    for (int b = 0; b < K; ++b) {
      double g = gram[size_t(a * K + b)] * 2 * M_PI / (nz * np);
      if (a == b)
        worst_diag = std::max(worst_diag, std::abs(g - 1));
      else
        worst_off = std::max(worst_off, std::abs(g));
    }
  EXPECT_LT(worst_diag, 2e-3);
  EXPECT_LT(worst_off, 2e-3);
}

TEST(Hsh, HighOrderStaysFiniteAndNormalized) {
  const int order = hsh::kMaxOrder, K = hsh::count(order);
  std::vector<double> H(static_cast<size_t>(K));
  for (double z : {0.0, 1e-6, 0.5, 1.0 - 1e-9, 1.0}) {
    hsh::eval(order, z, 0.7, H.data());
    for (double h : H) ASSERT_TRUE(std::isfinite(h)) << "z " << z;
  }
  // The highest band's zonal and sectoral functions still integrate to 1 in square.
  for (int m : {0, order - 1}) {
    int k = hsh::index(order - 1, m);
    double n2 = hemisphere_integral(
        [&](double z, double phi) {
          hsh::eval(order, z, phi, H.data());
          return H[size_t(k)] * H[size_t(k)];
        },
        800, 200);
    EXPECT_NEAR(n2, 1.0, 1e-2) << "m " << m;
  }
}

TEST(Hsh, ProjectionErrorFallsWithOrder) {
  auto constant = [](const V3f&) { return Color(2); };
  auto cosine = [](const V3f& d) { return Color(d.z); };
  auto lobe = [](const V3f& d) {
    float c = std::max(0.f, d.dot(V3f(0.5f, 0.2f, 0.8f).normalized()));
    return Color(std::pow(c, 4.f));
  };
  EXPECT_LT(reconstruction_rms(constant, 1), 0.02);  // one band holds a constant
  EXPECT_LT(reconstruction_rms(cosine, 2), 0.01);    // two bands hold cos theta (a linear in x)
  double e2 = reconstruction_rms(lobe, 2), e4 = reconstruction_rms(lobe, 4),
         e6 = reconstruction_rms(lobe, 6);
  EXPECT_GT(e2, e4);
  EXPECT_GT(e4, e6);
  EXPECT_LT(e6, 0.03);
}

TEST(Hsh, RotationAboutTheNormalIsExact) {
  const int order = 5, K = hsh::count(order);
  auto f = [](double z, double phi) {
    return std::exp(-2 * (1 - z)) * (1.5 + std::cos(phi - 0.3) + 0.5 * std::sin(2 * phi));
  };
  const double gamma = 0.9;
  std::vector<double> H(static_cast<size_t>(K));
  std::vector<float> c(static_cast<size_t>(K)), direct(static_cast<size_t>(K)),
      rotated(static_cast<size_t>(K));
  for (int k = 0; k < K; ++k) {
    c[size_t(k)] = float(hemisphere_integral([&](double z, double phi) {
      hsh::eval(order, z, phi, H.data());
      return f(z, phi) * H[size_t(k)];
    }));
    direct[size_t(k)] = float(hemisphere_integral([&](double z, double phi) {
      hsh::eval(order, z, phi, H.data());
      return f(z, phi - gamma) * H[size_t(k)];
    }));
  }
  hsh::rotate_z(order, c.data(), float(gamma), rotated.data());
  for (int k = 0; k < K; ++k) EXPECT_NEAR(rotated[size_t(k)], direct[size_t(k)], 1e-4) << "k " << k;
}

TEST(PhongHsh, DotProductMatchesBruteForceIntegration) {
  const int order = 4, K = hsh::count(order);
  // A band-limited incoming radiance: the dot product is then exact but for tabulation.
  std::vector<float> c(static_cast<size_t>(K));
  Sampler rng(11);
  c[0] = 2.f;
  for (int k = 1; k < K; ++k) c[size_t(k)] = 0.6f * (rng.next() - 0.5f);
  auto Li = [&](const V3f& w) {
    float H[hsh::kMaxOrder * hsh::kMaxOrder];
    hsh::eval(order, w, H);
    float s = 0;
    for (int k = 0; k < K; ++k) s += c[size_t(k)] * H[k];
    return s;
  };
  for (float e : {2.f, 10.f, 32.f}) {
    PhongHshTable table(e, order);
    for (V3f wo :
         {V3f(0, 0, 1), V3f(0.5f, 0.2f, 0.84f).normalized(), V3f(-0.7f, 0.6f, 0.2f).normalized()}) {
      float F[hsh::kMaxOrder * hsh::kMaxOrder];
      table.eval(wo, F);
      double dot = 0;
      for (int k = 0; k < K; ++k) dot += c[size_t(k)] * F[k];
      // Brute force: integral of Li f cos over the hemisphere, by lobe sampling.
      Frame lobe(reflect(wo, V3f(0, 0, 1)));
      double sum = 0;
      const int n = 400;
      for (int a = 0; a < n; ++a)
        for (int b = 0; b < n; ++b) {
          V3f w = lobe.to_world(warp::phong_lobe(e, (a + 0.5f) / n, (b + 0.5f) / n));
          if (w.z > 0) sum += Li(w) * w.z * (e + 2) / (e + 1);
        }
      double brute = sum / (n * n);
      EXPECT_NEAR(dot, brute, 0.01 * std::abs(brute) + 1e-4) << "e " << e << " wo " << wo;
    }
  }
}

TEST(PhongHsh, FallbackRuleBoundsTheLobeError) {
  // For a smooth environment, glossy radiance from n bands at the largest cached
  // exponent stays within 10% of the exact integral; a far sharper lobe would not.
  const int order = 4;
  auto Li = [](const V3f& w) {
    float c = std::max(0.f, w.dot(V3f(0.6f, 0.f, 0.8f)));
    return 0.2f + std::pow(c, 8.f);
  };
  HemisphereSamples s;
  s.resize(96, 96);
  Sampler rng(5);
  for (int j = 0; j < 96; ++j)
    for (int k = 0; k < 96; ++k) {
      V3f d = hemisphere_direction(j, k, 96, 96, rng.next(), rng.next());
      s.dir[s.cell(j, k)] = d;
      s.L[s.cell(j, k)] = Color(Li(d));
      s.dist[s.cell(j, k)] = 1;
    }
  HshProjection p = project_hsh(s, order);
  auto relative_error = [&](float e) {
    PhongHshTable table(e, order);
    V3f wo(-0.6f, 0.f, 0.8f);  // mirror direction is the environment's peak
    float F[hsh::kMaxOrder * hsh::kMaxOrder];
    table.eval(wo, F);
    double dot = 0;
    for (int k = 0; k < hsh::count(order); ++k) dot += p.lambda[size_t(k)].x * F[k];
    Frame lobe(reflect(wo, V3f(0, 0, 1)));
    double sum = 0;
    const int n = 300;
    for (int a = 0; a < n; ++a)
      for (int b = 0; b < n; ++b) {
        V3f w = lobe.to_world(warp::phong_lobe(e, (a + 0.5f) / n, (b + 0.5f) / n));
        if (w.z > 0) sum += Li(w) * w.z * (e + 2) / (e + 1);
      }
    double brute = sum / (n * n);
    return std::abs(dot - brute) / brute;
  };
  EXPECT_LT(relative_error(max_cached_exponent(order)), 0.10);
  EXPECT_GT(relative_error(20 * max_cached_exponent(order)),
            relative_error(max_cached_exponent(order)));
}
