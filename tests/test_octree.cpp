// The loose sphere octree against brute force on random spheres, through
// inserts, removals and updates; the secondary cache's uniform grid likewise.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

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
