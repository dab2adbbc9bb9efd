// Sample streams and sampling routines, tested statistically: chi-square of
// sampled directions against the pdf that the same code reports.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

#include "renderer/core/distribution.h"
#include "renderer/core/sampler.h"
#include "renderer/core/warp.h"
#include "renderer/scene/bsdf.h"

using namespace trc;

namespace {

// Upper tail of the chi-square distribution (Wilson-Hilferty), accurate to
// ~1e-3 for dof >= 10, which is all a pass/fail at 1e-3 needs.
double chi2_pvalue(double chi2, int dof) {
  double k = dof;
  double z = (std::cbrt(chi2 / k) - (1 - 2 / (9 * k))) / std::sqrt(2 / (9 * k));
  return 0.5 * std::erfc(z / std::sqrt(2.0));
}

// Chi-square test of a direction sampler on the sphere, binned in (cos theta, phi).
// sample(u0, u1, u2, &dir) returns false for an invalid sample (counted as missing
// mass); pdf(dir) is the density the sampler claims.
double direction_chi2(const std::function<bool(float, float, float, V3f&)>& sample,
                      const std::function<double(const V3f&)>& pdf, int n = 400000) {
  const int nt = 20, np = 40;
  std::vector<double> observed(nt * np, 0), expected(nt * np, 0);
  Sampler s(12345);
  for (int i = 0; i < n; ++i) {
    V3f d;
    float u0 = s.next(), u1 = s.next(), u2 = s.next();
    if (!sample(u0, u1, u2, d)) continue;
    double z = std::clamp(double(d.z), -1.0, 1.0);
    double phi = std::atan2(double(d.y), double(d.x));
    if (phi < 0) phi += 2 * M_PI;
    int bt = std::min(nt - 1, int((z + 1) / 2 * nt)),
        bp = std::min(np - 1, int(phi / (2 * M_PI) * np));
    observed[bt * np + bp] += 1;
  }
  // Expected counts: integrate the pdf over each bin (midpoint rule; fine in z,
  // where lobes are sharp).
  const int subz = 64, subp = 4;
  for (int bt = 0; bt < nt; ++bt)
    for (int bp = 0; bp < np; ++bp) {
      double sum = 0;
      for (int i = 0; i < subz; ++i)
        for (int j = 0; j < subp; ++j) {
          double z = -1 + 2.0 * (bt + (i + 0.5) / subz) / nt;
          double phi = 2 * M_PI * (bp + (j + 0.5) / subp) / np;
          double r = std::sqrt(std::max(0.0, 1 - z * z));
          sum += pdf(V3f(float(r * std::cos(phi)), float(r * std::sin(phi)), float(z)));
        }
      double area =
          (2.0 / nt) * (2 * M_PI / np);  // solid angle of the bin (z-phi is area-preserving)
      expected[bt * np + bp] = sum / (subz * subp) * area * n;
    }
  // Pool bins with expected counts below 5 (standard practice).
  double chi2 = 0, pool_o = 0, pool_e = 0;
  int dof = -1;
  for (size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] < 5) {
      pool_o += observed[i];
      pool_e += expected[i];
      continue;
    }
    chi2 += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++dof;
  }
  if (pool_e >= 5) {
    chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
    ++dof;
  } else if (pool_o > 10) {
    return 0;  // samples where the pdf says there should be none
  }
  return chi2_pvalue(chi2, dof);
}

}  // namespace

TEST(Sampler, SameKeySameStreamDifferentKeysDiffer) {
  Sampler a(7, 3, 1000, 5), b(7, 3, 1000, 5), c(7, 3, 1001, 5), d(7, 4, 1000, 5);
  for (int i = 0; i < 16; ++i) {
    float x = a.next();
    EXPECT_EQ(x, b.next());
    EXPECT_NE(x, c.next());
    EXPECT_NE(x, d.next());
  }
  a.set_dimension(2);
  Sampler e(7, 3, 1000, 5);
  e.next();
  e.next();
  EXPECT_EQ(a.next(), e.next());  // dimensions are absolute slots
}

TEST(Sampler, UniformChiSquare) {
  const int bins = 100, n = 200000;
  std::vector<double> h(bins, 0);
  for (int px = 0; px < n; ++px) {
    Sampler s(1, 0, uint64_t(px), 0);  // across keys: what a frame uses
    float u = s.next();
    ASSERT_GE(u, 0.f);
    ASSERT_LT(u, 1.f);
    h[size_t(u * bins)] += 1;
  }
  double chi2 = 0, e = double(n) / bins;
  for (double o : h) chi2 += (o - e) * (o - e) / e;
  EXPECT_GT(chi2_pvalue(chi2, bins - 1), 1e-3);
}

TEST(Warp, CosineHemisphereChiSquare) {
  double p = direction_chi2(
      [](float, float u1, float u2, V3f& d) {
        d = warp::cosine_hemisphere(u1, u2);
        return true;
      },
      [](const V3f& d) { return double(warp::cosine_hemisphere_pdf(d.z)); });
  EXPECT_GT(p, 1e-3);
}

TEST(Warp, PhongLobeChiSquare) {
  for (float e : {1.f, 10.f, 50.f}) {
    double p = direction_chi2(
        [e](float, float u1, float u2, V3f& d) {
          d = warp::phong_lobe(e, u1, u2);
          return true;
        },
        [e](const V3f& d) { return double(warp::phong_lobe_pdf(e, d.z)); });
    EXPECT_GT(p, 1e-3) << "exponent " << e;
  }
}

TEST(Warp, UniformTriangleMeanIsCentroid) {
  Sampler s(99);
  double b0 = 0, b1 = 0;
  const int n = 100000;
  for (int i = 0; i < n; ++i) {
    V2f b = warp::uniform_triangle(s.next(), s.next());
    ASSERT_GE(b.x, 0.f);
    ASSERT_GE(b.y, 0.f);
    ASSERT_LE(b.x + b.y, 1.f + 1e-6f);
    b0 += b.x;
    b1 += b.y;
  }
  // Each barycentric has mean 1/3 and standard deviation sqrt(1/18).
  double tol = 5 * std::sqrt(1.0 / 18 / n);
  EXPECT_NEAR(b0 / n, 1.0 / 3, tol);
  EXPECT_NEAR(b1 / n, 1.0 / 3, tol);
}

TEST(Bsdf, SamplingMatchesPdfChiSquare) {
  struct Case {
    Color kd, ks;
    float e;
    V3f wo;
  };
  std::vector<Case> cases = {
      {Color(0.8f), Color(0), 0, V3f(0, 0, 1)},
      {Color(0.3f), Color(0.5f), 20, V3f(0.6f, 0, 0.8f)},
      {Color(0.f), Color(0.9f), 8, V3f(0.8f, 0.1f, 0.2f).normalized()},
      {Color(0.5f, 0.1f, 0.1f), Color(0.2f), 100, V3f(0, 0.5f, 0.866f)},
  };
  for (const Case& c : cases) {
    Bsdf b(c.kd, c.ks, c.e, V3f(0, 0, 1));
    double p = direction_chi2(
        [&](float u0, float u1, float u2, V3f& d) {
          BsdfSample s = b.sample(c.wo, u0, u1, u2);
          d = s.wi;
          return s.pdf > 0;
        },
        [&](const V3f& d) { return double(b.pdf(c.wo, d)); });
    EXPECT_GT(p, 1e-3) << "ks " << c.ks.x << " e " << c.e;
  }
}

TEST(Bsdf, NormalizedPhongReflectsAllAtNormalIncidence) {
  // integral of (e+2)/(2 pi) cos^e(theta) cos(theta) over the hemisphere is exactly 1.
  for (float e : {1.f, 10.f, 100.f}) {
    Bsdf b(Color(0), Color(1), e, V3f(0, 0, 1));
    Sampler s(5);
    double sum = 0;
    const int n = 200000;
    for (int i = 0; i < n; ++i) {
      BsdfSample bs = b.sample(V3f(0, 0, 1), s.next(), s.next(), s.next());
      if (bs.pdf > 0) sum += bs.f.x * bs.wi.z / bs.pdf;
    }
    EXPECT_NEAR(sum / n, 1.0, 0.01) << "exponent " << e;
  }
  // Lambert: kd exactly.
  Bsdf l(Color(0.6f), Color(0), 0, V3f(0, 0, 1));
  EXPECT_NEAR(l.eval(V3f(0, 0, 1), V3f(0.6f, 0, 0.8f)).x, 0.6f / float(M_PI), 1e-6f);
}

TEST(Bsdf, NothingBelowTheSurface) {
  Bsdf b(Color(0.5f), Color(0.5f), 10, V3f(0, 0, 1));
  EXPECT_TRUE(is_black(b.eval(V3f(0, 0, 1), V3f(0, 0.6f, -0.8f))));
  EXPECT_EQ(b.pdf(V3f(0, 0, 1), V3f(0, 0.6f, -0.8f)), 0.f);
  EXPECT_EQ(b.sample(V3f(0, 0, -1), 0.5f, 0.5f, 0.5f).pdf, 0.f);  // viewer below
}

// The guide table answers exactly what the binary search over the whole CDF
// answers: at random u, at every CDF value and its neighbours, at every
// bucket's bounds, with runs of equal entries (zero-power lights) and one
// entry that takes most of the range.
TEST(CdfGuide, SameIndexAsTheBinarySearch) {
  auto same_as_search = [](const std::vector<float>& cdf, const std::vector<float>& us) {
    CdfGuide guide(cdf);
    size_t wrong = 0;
    for (float u : us)
      if (guide.upper_bound(cdf, u) !=
          size_t(std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin()))
        ++wrong;
    return wrong;
  };
  // Entries exactly on bucket bounds (G = 8 here), in runs.
  std::vector<float> on_bounds = {0.f, 0.25f, 0.25f, 0.5f, 0.5f, 0.625f, 0.75f, 1.f};
  std::vector<float> grid;
  for (int k = -1; k <= 65; ++k) grid.push_back(float(k) / 64.f);
  EXPECT_EQ(same_as_search(on_bounds, grid), 0u);
  for (size_t n : {size_t(1), size_t(3), size_t(1000), size_t(2210), size_t(65536), size_t(65537),
                   size_t(70000)}) {
    std::vector<float> f(n);
    Sampler s{uint64_t(n)};
    for (size_t i = 0; i < n; ++i) f[i] = s.next() < 0.2f ? 0.f : s.next();
    if (n > 3) f[n / 3] = float(n);  // one light with most of the power
    std::vector<float> cdf(n);
    double total = 0, acc = 0;
    for (float v : f) total += v;
    for (size_t i = 0; i < n; ++i) cdf[i] = float(acc += total > 0 ? f[i] / total : 1.0 / n);
    cdf.back() = 1.f;
    std::vector<float> us;
    for (int i = 0; i < 20000; ++i) us.push_back(s.next());
    for (float c : cdf)
      for (float u : {c, std::nextafter(c, 0.f), std::nextafter(c, 1.f)}) us.push_back(u);
    for (int k = 0; k <= 1 << 17; ++k) {
      float b = float(k) / float(1 << 17);
      us.push_back(b);
      us.push_back(std::nextafter(b, 0.f));
    }
    for (float u : {0.f, -0.f, -1.f, 1.f, 2.f, 0x1.fffffep-1f, 1e-30f, NAN, INFINITY})
      us.push_back(u);
    EXPECT_EQ(same_as_search(cdf, us), 0u) << n << " entries";
  }
}
