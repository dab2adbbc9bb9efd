// The loose sphere octree against brute force on random spheres, through
// inserts, removals and updates; the secondary cache's uniform grid likewise;
// a pixel's candidate records against the octree's look-up per sample.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include "cache/interpolation.h"
#include "cache/octree.h"
#include "cache/record_grid.h"
#include "renderer/core/sampler.h"

using namespace trc;

namespace {
struct Sphere {
  V3f c;
  float r;
  bool alive;
};
std::set<uint32_t> octree_hits(const SphereOctree& o, const std::vector<Sphere>& s, const V3f& p,
                               float qr) {
  std::set<uint32_t> out;
  auto f = [&](uint32_t id) {
    if ((s[id].c - p).length() < s[id].r + qr) out.insert(id);
  };
  if (qr == 0)
    o.query(p, f);
  else
    o.query_sphere(p, qr, f);
  return out;
}
std::set<uint32_t> brute(const std::vector<Sphere>& s, const V3f& p, float qr) {
  std::set<uint32_t> out;
  for (uint32_t i = 0; i < s.size(); ++i)
    if (s[i].alive && (s[i].c - p).length() < s[i].r + qr) out.insert(i);
  return out;
}
}  // namespace

TEST(Octree, MatchesBruteForceThroughInsertRemoveUpdate) {
  Sampler rng(42);
  auto u = [&] { return rng.next(); };
  SphereOctree tree(Imath::Box3f(V3f(-10), V3f(10)));
  std::vector<Sphere> s;
  for (uint32_t i = 0; i < 3000; ++i) {
    // Radii over four orders of magnitude; some centres outside the root (overflow).
    Sphere sp{V3f(u() * 24 - 12, u() * 24 - 12, u() * 24 - 12), 0.001f * std::pow(10.f, 4 * u()),
              true};
    tree.insert(i, sp.c, sp.r);
    s.push_back(sp);
  }
  for (int k = 0; k < 800; ++k) {
    uint32_t id = uint32_t(u() * float(s.size())) % uint32_t(s.size());
    if (!s[id].alive) continue;
    tree.remove(id);
    s[id].alive = false;
  }
  for (int k = 0; k < 400; ++k) {
    uint32_t id = uint32_t(u() * float(s.size())) % uint32_t(s.size());
    if (!s[id].alive) continue;
    s[id].c = V3f(u() * 20 - 10, u() * 20 - 10, u() * 20 - 10);
    s[id].r = 0.01f + u();
    tree.update(id, s[id].c, s[id].r);
  }
  size_t alive = size_t(std::count_if(s.begin(), s.end(), [](const Sphere& x) { return x.alive; }));
  EXPECT_EQ(tree.size(), alive);
  size_t total = 0;
  for (int q = 0; q < 3000; ++q) {
    V3f p(u() * 24 - 12, u() * 24 - 12, u() * 24 - 12);
    float qr = q % 2 ? 0.f : u() * 2;
    auto a = octree_hits(tree, s, p, qr), b = brute(s, p, qr);
    ASSERT_EQ(a, b) << "query " << q;
    total += b.size();
  }
  EXPECT_GT(total, 1000u);  // the queries actually found spheres
  // any(): whether some containing sphere passes a predicate, stopping at the
  // first (here: an id divisible by 3), against the brute-force set.
  size_t found = 0, any_calls = 0, all_calls = 0;
  for (int q = 0; q < 3000; ++q) {
    V3f p(u() * 24 - 12, u() * 24 - 12, u() * 24 - 12);
    auto b = brute(s, p, 0);
    bool want = std::any_of(b.begin(), b.end(), [](uint32_t id) { return id % 3 == 0; });
    int calls = 0;
    bool got = tree.any(p, [&](uint32_t id) {
      ++calls;
      return (s[id].c - p).length() < s[id].r && id % 3 == 0;
    });
    ASSERT_EQ(got, want) << "query " << q;
    found += got;
    any_calls += calls;
    tree.query(p, [&](uint32_t) { ++all_calls; });
  }
  EXPECT_GT(found, 300u);
  EXPECT_LT(double(any_calls), 0.8 * double(all_calls));  // it stopped early
  EXPECT_GT(tree.memory_bytes(), 0u);
}

TEST(Octree, ClearEmpties) {
  SphereOctree tree(Imath::Box3f(V3f(-1), V3f(1)));
  tree.insert(0, V3f(0), 0.1f);
  tree.insert(5, V3f(0.5f), 0.01f);
  tree.clear();
  EXPECT_EQ(tree.size(), 0u);
  int n = 0;
  tree.query(V3f(0), [&](uint32_t) { ++n; });
  EXPECT_EQ(n, 0);
  tree.insert(0, V3f(0), 0.1f);  // ids can be reused after clear
  EXPECT_TRUE(tree.contains(0));
}

TEST(Octree, CallsBackOnlyForSpheresThatReachThePoint) {
  // The query filters by each item's own sphere (a 1e-4 relative slack), not
  // only by loose node: a sphere well clear of the point is never offered,
  // and one that touches it always is.
  Sampler rng(7);
  auto u = [&] { return rng.next(); };
  SphereOctree tree(Imath::Box3f(V3f(-10), V3f(10)));
  std::vector<Sphere> s;
  for (uint32_t i = 0; i < 2000; ++i) {
    Sphere sp{V3f(u() * 20 - 10, u() * 20 - 10, u() * 20 - 10), 0.01f * std::pow(10.f, 2 * u()),
              true};
    tree.insert(i, sp.c, sp.r);
    s.push_back(sp);
  }
  size_t offered = 0, inside = 0;
  for (int q = 0; q < 2000; ++q) {
    V3f p(u() * 20 - 10, u() * 20 - 10, u() * 20 - 10);
    float qr = q % 2 ? 0.f : u();
    std::set<uint32_t> got;
    auto f = [&](uint32_t id) {
      got.insert(id);
      ASSERT_LE((s[id].c - p).length(), (s[id].r + qr) * 1.001f + 1e-4f) << "query " << q;
    };
    if (qr == 0)
      tree.query(p, f);
    else
      tree.query_sphere(p, qr, f);
    for (uint32_t id : brute(s, p, qr)) ASSERT_TRUE(got.count(id)) << "query " << q << " id " << id;
    offered += got.size();
    inside += brute(s, p, qr).size();
  }
  EXPECT_GT(inside, 500u);
  EXPECT_LE(offered, inside + inside / 100 + 2);  // boundary cases only
}

TEST(RecordGrid, OffersEverySphereContainingThePointOnce) {
  // Against brute force, with spheres from a tenth of a cell to larger than
  // the box (those go to the list every query reads) and points outside.
  Sampler rng(11);
  auto u = [&] { return rng.next(); };
  RecordGrid grid(Imath::Box3f(V3f(-5), V3f(5)), 0.25f);
  std::vector<Sphere> s;
  for (uint32_t i = 0; i < 1500; ++i) {
    Sphere sp{V3f(u() * 10 - 5, u() * 10 - 5, u() * 10 - 5), 0.025f * std::pow(10.f, 3 * u()),
              true};
    grid.insert(i, sp.c, sp.r);
    s.push_back(sp);
  }
  EXPECT_EQ(grid.size(), s.size());
  size_t found = 0;
  for (int q = 0; q < 3000; ++q) {
    V3f p(u() * 11 - 5.5f, u() * 11 - 5.5f, u() * 11 - 5.5f);
    std::vector<uint32_t> got;
    grid.query(p, [&](uint32_t id) { got.push_back(id); });
    std::set<uint32_t> unique(got.begin(), got.end());
    ASSERT_EQ(unique.size(), got.size()) << "an id offered twice, query " << q;
    bool inside = std::abs(p.x) < 5 && std::abs(p.y) < 5 && std::abs(p.z) < 5;
    if (!inside) continue;  // outside the box: nothing is promised
    for (uint32_t id : brute(s, p, 0.f)) ASSERT_TRUE(unique.count(id)) << "query " << q;
    found += brute(s, p, 0.f).size();
  }
  EXPECT_GT(found, 1000u);
}

TEST(RecordCandidates, EachPointGetsTheOctreesRecordsAndBits) {
  // Records on a floor with radii over two orders of magnitude (corners to
  // open floor); groups of points as a pixel's samples: tight, spread over a
  // few records, across a "silhouette" (half on a second surface, spread
  // wide: too many candidates, so each point queries the octree), and some
  // masked out. interpolate() through the group's candidates must give every
  // point the same value, weight, count and strongest record, bit for bit.
  Sampler rng(7);
  auto u = [&] { return rng.next(); };
  RecordStore store(Imath::Box3f(V3f(-4), V3f(4)), 0.3f);
  for (int i = 0; i < 2000; ++i) {
    IrradianceRecord r{};
    r.p = V3f(u() * 6 - 3, u() < 0.5f ? 0.f : 2.f, u() * 6 - 3);
    r.n = V3f(0.1f * (u() - 0.5f), 1, 0.1f * (u() - 0.5f)).normalized();
    r.E = Color(u(), u(), u());
    r.R = 0.05f * std::pow(10.f, 2 * u());
    for (int c = 0; c < 3; ++c) {
      r.grad_r[c] = V3f(u() - 0.5f, u() - 0.5f, u() - 0.5f);
      r.grad_p[c] = V3f(u() - 0.5f, u() - 0.5f, u() - 0.5f);
    }
    store.add(r);
  }
  RecordCandidates near;
  std::vector<std::pair<uint32_t, float>> a, b;
  int groups_all = 0, points = 0, covered = 0;
  for (int g = 0; g < 600; ++g) {
    const int n = 32;
    float spread = g % 5 == 0 ? 3.f : g % 3 == 0 ? 0.002f : g % 3 == 1 ? 0.05f : 0.4f;
    V3f c(u() * 6 - 3, 0, u() * 6 - 3);
    std::vector<V3f> p(n), nrm(n);
    std::vector<uint8_t> mask(n);
    for (int k = 0; k < n; ++k) {
      bool far = g % 5 == 0 && k % 2;  // half the samples on the other surface
      p[k] = c + V3f(spread * (u() - 0.5f), far ? 2.f : 0.f, spread * (u() - 0.5f));
      nrm[k] = V3f(0.2f * (u() - 0.5f), 1, 0.2f * (u() - 0.5f)).normalized();
      mask[k] = g % 7 != 0 || k % 3;  // some groups with masked samples
    }
    if (g % 4 == 3) {  // two points alone, at the group's extremes: its sphere is tight
      std::fill(mask.begin(), mask.end(), 0);
      mask[0] = mask[1] = 1;
      p[0] = c + V3f(0.5f, 0, 0.3f), p[1] = c - V3f(0.5f, 0, 0.3f);
    }
    near.find(store, p, mask, 0, n);
    groups_all += near.queries_each_point();
    for (int k = 0; k < n; ++k) {
      if (!mask[k]) continue;
      Interpolated x = interpolate(store, p[k], nrm[k], a);
      Interpolated y = near.interpolate(store, p[k], nrm[k], b);
      ASSERT_EQ(x.value, y.value) << "group " << g << " point " << k;
      ASSERT_EQ(x.weight, y.weight);
      ASSERT_EQ(x.count, y.count);
      ASSERT_EQ(x.strongest, y.strongest);
      ++points;
      covered += x.count > 0;
    }
  }
  std::printf("%d points, %d covered; %d of 600 groups queried per point\n", points, covered,
              groups_all);
  EXPECT_GT(covered, points / 4);
  EXPECT_GT(groups_all, 60);  // both ways were taken
  EXPECT_LT(groups_all, 150);
}
