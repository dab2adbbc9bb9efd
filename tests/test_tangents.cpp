// MikkTSpace tangents (renderer/scene/tangents.h) against the reference
// implementation's output on a mesh with mirrored seams, poles and a
// degenerate mapping, and against hand values: the angle-weighted average at
// a shared vertex, the sign convention glTF uses, the split at a mirrored
// seam, welding, degenerate mappings.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "renderer/scene/tangents.h"

namespace trc {
namespace {

V3f xyz(const V4f& t) {
  return V3f(t.x, t.y, t.z);
}

// In the plane z = 0, normal +z: T1 = (V, A, B) with a right angle at V, T2
// = (V, B, C) with 135 degrees at V; they share the edge V-B. With these uvs
// T1's dp/du is +x and T2's is (1, 1, 0) / sqrt 2.
struct Fan {
  std::vector<V3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {-1, -1, 0}};  // V A B C
  std::vector<V3f> n = std::vector<V3f>(4, V3f(0, 0, 1));
  std::vector<V2f> uv = {{0, 0}, {1, 0}, {0, 1}, {-1, 0}};
  std::vector<uint32_t> idx = {0, 1, 2, 0, 2, 3};
};

TEST(MikkTSpace, MatchesTheReferenceImplementation) {
  // tests/mikktspace/reference.json: the reference's tangents (its sign
  // turned for glTF) for an unindexed mesh; make_reference.js says which
  // reference and what the mesh holds.
  std::ifstream in(std::string(TRC_SOURCE_DIR) + "/tests/mikktspace/reference.json");
  ASSERT_TRUE(in.good());
  nlohmann::json j = nlohmann::json::parse(in);
  auto floats = [&](const char* k) { return j[k].get<std::vector<float>>(); };
  std::vector<float> p = floats("positions"), n = floats("normals"), uv = floats("uvs"),
                     ref = floats("tangents");
  const size_t nc = p.size() / 3;
  ASSERT_EQ(ref.size(), 4 * nc);
  std::vector<V3f> pv, nv;
  std::vector<V2f> tv;
  std::vector<uint32_t> idx;
  for (size_t c = 0; c < nc; ++c) {
    pv.emplace_back(p[3 * c], p[3 * c + 1], p[3 * c + 2]);
    nv.emplace_back(n[3 * c], n[3 * c + 1], n[3 * c + 2]);
    tv.emplace_back(uv[2 * c], uv[2 * c + 1]);
    idx.push_back(uint32_t(c));
  }
  std::vector<V4f> t = mikktspace_tangents(pv, nv, tv, idx);
  float worst = 0;
  int flipped = 0, mirrored = 0;
  for (size_t c = 0; c < nc; ++c) {
    V3f r(ref[4 * c], ref[4 * c + 1], ref[4 * c + 2]);
    worst = std::max(worst, (xyz(t[c]) - r).length());
    flipped += t[c].w != ref[4 * c + 3];
    mirrored += ref[4 * c + 3] < 0.f;
  }
  EXPECT_LT(worst, 1e-5f);
  EXPECT_EQ(flipped, 0);
  EXPECT_GT(mirrored, int(nc) / 4);  // the fixture does hold both orientations
  EXPECT_LT(mirrored, int(nc) * 3 / 4);
}

TEST(MikkTSpace, SharedVertexAveragesTheTrianglesByTheirAngles) {
  Fan f;
  std::vector<V4f> t = mikktspace_tangents(f.p, f.n, f.uv, f.idx);
  ASSERT_EQ(t.size(), 6u);
  const V3f t1(1, 0, 0), t2 = V3f(1, 1, 0).normalized();
  V3f at_v = (0.5f * kPi * t1 + 0.75f * kPi * t2).normalized();
  // At B: 45 degrees in T1 (between B->V and B->A), atan(1/2) in T2.
  V3f at_b = (0.25f * kPi * t1 + std::atan(0.5f) * t2).normalized();
  for (int c : {0, 3}) EXPECT_LT((xyz(t[size_t(c)]) - at_v).length(), 1e-5f) << c;
  for (int c : {2, 4}) EXPECT_LT((xyz(t[size_t(c)]) - at_b).length(), 1e-5f) << c;
  EXPECT_LT((xyz(t[1]) - t1).length(), 1e-6f);  // A: T1 alone
  EXPECT_LT((xyz(t[5]) - t2).length(), 1e-6f);  // C: T2 alone
  // v runs with +y here, so glTF's bitangent -dp/dv is -y = -(n x t): sign -1.
  for (const V4f& x : t) EXPECT_EQ(x.w, -1.f);
}

TEST(MikkTSpace, StandardGltfMappingHasSignPlusOne) {
  // u along +x, v along -y (down the image as y goes up): b = n x t = +y = -dp/dv.
  std::vector<V3f> p = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}};
  std::vector<V2f> uv = {{0, 1}, {1, 1}, {1, 0}};
  std::vector<V4f> t = mikktspace_tangents(p, {}, uv, {0, 1, 2});
  for (const V4f& x : t) {
    EXPECT_LT((xyz(x) - V3f(1, 0, 0)).length(), 1e-6f);
    EXPECT_EQ(x.w, 1.f);
  }
}

TEST(MikkTSpace, UnindexedCornersWeldLikeIndexedOnes) {
  Fan f;
  std::vector<V3f> p, n;
  std::vector<V2f> uv;
  std::vector<uint32_t> idx;
  for (uint32_t i : f.idx) {
    p.push_back(f.p[i]);
    n.push_back(f.n[i]);
    uv.push_back(f.uv[i]);
    idx.push_back(uint32_t(idx.size()));
  }
  std::vector<V4f> a = mikktspace_tangents(f.p, f.n, f.uv, f.idx),
                   b = mikktspace_tangents(p, n, uv, idx);
  for (size_t c = 0; c < 6; ++c) EXPECT_EQ(a[c], b[c]) << c;
}

TEST(MikkTSpace, MirroredNeighboursSplitAtTheSeam) {
  // C's u mirrored: T2's texture orientation flips, so T1 and T2 no longer
  // group: each corner keeps its own triangle's tangent and sign.
  Fan f;
  f.uv[3] = V2f(1, 0);  // T2: dp/du = -(1, 1, 0) / sqrt 2
  std::vector<V4f> t = mikktspace_tangents(f.p, f.n, f.uv, f.idx);
  V3f t2 = -V3f(1, 1, 0).normalized();
  for (int c : {0, 1, 2}) {
    EXPECT_LT((xyz(t[size_t(c)]) - V3f(1, 0, 0)).length(), 1e-6f) << c;
    EXPECT_EQ(t[size_t(c)].w, -1.f);
  }
  for (int c : {3, 4, 5}) {
    EXPECT_LT((xyz(t[size_t(c)]) - t2).length(), 1e-6f) << c;
    EXPECT_EQ(t[size_t(c)].w, 1.f);
  }
}

TEST(MikkTSpace, DegenerateMappingTakesItsNeighboursTangent) {
  // T2's uvs collapse onto a line (C at B's uv): it contributes nothing and
  // its corners at V and B take T1's group; C, reached by no group, gets the
  // reference's default (1, 0, 0), sign +1.
  Fan f;
  f.p.push_back(f.p[3]);
  f.n.push_back(f.n[3]);
  f.uv.push_back(V2f(0, 2));  // C's own uv: colinear with V and B's
  f.idx = {0, 1, 2, 0, 2, 4};
  std::vector<V4f> t = mikktspace_tangents(f.p, f.n, f.uv, f.idx);
  for (int c : {0, 1, 2, 3, 4}) EXPECT_EQ(t[size_t(c)], V4f(1, 0, 0, -1)) << c;
  EXPECT_EQ(t[5], V4f(1, 0, 0, 1));
  for (const V4f& x : t) EXPECT_TRUE(std::isfinite(x.x + x.y + x.z + x.w));
}

TEST(MikkTSpace, VertexNormalPlaneAndFlatFolds) {
  // A fold of 90 degrees about x with no vertex normals: each face keeps its
  // own dp/du (the face normals differ, so no corner welds across the fold).
  // With a shared tilted vertex normal, the tangent lies in its plane.
  std::vector<V3f> p = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 0}, {0, 0, 1}};
  std::vector<V2f> uv = {{0, 0}, {1, 0}, {0, 1}, {1, 0}, {0, 0}, {0, 1}};
  std::vector<uint32_t> idx = {0, 1, 2, 3, 4, 5};
  std::vector<V4f> t = mikktspace_tangents(p, {}, uv, idx);
  for (const V4f& x : t) EXPECT_LT((xyz(x) - V3f(1, 0, 0)).length(), 1e-6f);
  Fan f;
  f.n = std::vector<V3f>(4, V3f(1, 0, 1).normalized());
  for (const V4f& x : mikktspace_tangents(f.p, f.n, f.uv, f.idx)) {
    EXPECT_NEAR(xyz(x).dot(f.n[0]), 0.f, 1e-6f);
    EXPECT_NEAR(xyz(x).length(), 1.f, 1e-6f);
  }
}

TEST(MikkTSpace, EdgesPairWithTheFirstLaterOppositelyWoundCopy) {
  // Five triangles on the edge (0, 1), wound F F B F B in face order, each
  // with its own third vertex, all of the same texture orientation and with
  // shared vertex normals, so 0 and 1 weld across them. The reference pairs
  // an edge with the first later unpaired copy wound the other way: 0 with
  // 2, 1 with 4; 3 stays alone. Paired triangles form one group at vertex 0
  // (one tangent, their blend); the lone one keeps its own.
  std::vector<V3f> p = {{0, 0, 0}, {1, 0, 0}}, n(2, V3f(0, 0, 1));
  std::vector<V2f> uv = {{0, 0}, {1, 0.5f}};
  std::vector<uint32_t> idx;
  const bool backward[5] = {false, false, true, false, true};
  for (int f = 0; f < 5; ++f) {
    float a = 0.3f + 0.9f * float(f);
    p.push_back(V3f(0.4f, std::cos(a), std::sin(a)));
    n.push_back(V3f(0, 0, 1));
    // The third vertex's v on the side that keeps the orientation when the winding turns.
    uv.push_back(V2f(0.2f * float(f), backward[f] ? -1.f : 1.f));
    uint32_t k = uint32_t(p.size() - 1);
    if (backward[f])
      idx.insert(idx.end(), {1, 0, k});
    else
      idx.insert(idx.end(), {0, 1, k});
  }
  std::vector<V4f> t = mikktspace_tangents(p, n, uv, idx);
  // Each triangle alone: its own tangent at vertex 0.
  auto own = [&](int f) {
    std::vector<uint32_t> one(idx.begin() + 3 * f, idx.begin() + 3 * f + 3);
    std::vector<V4f> x = mikktspace_tangents(p, n, uv, one);
    return xyz(x[backward[f] ? 1 : 0]);
  };
  auto at0 = [&](int f) { return xyz(t[size_t(3 * f + (backward[f] ? 1 : 0))]); };
  for (const V4f& x : t) EXPECT_EQ(x.w, t[0].w);  // one orientation throughout
  EXPECT_LT((at0(0) - at0(2)).length(), 1e-6f);
  EXPECT_LT((at0(1) - at0(4)).length(), 1e-6f);
  EXPECT_GT((at0(0) - own(0)).length(), 1e-3f);  // a blend, not its own
  EXPECT_GT((at0(0) - at0(1)).length(), 1e-3f);  // two groups, not one
  EXPECT_LT((at0(3) - own(3)).length(), 1e-6f);  // alone
}

TEST(MikkTSpace, ManyTrianglesOnOneEdgeGetFiniteUnitTangents) {
  // 20000 triangles on one welded edge, nearly all wound the same way (a
  // fuzzer's file; the pairing stays linear on it). Every corner's tangent
  // is finite and in its normal's plane: a unit vector, or zero where every
  // triangle of its group has a zero angle in that plane (as the reference
  // gives; the shading then falls back to the triangle's own dp/du).
  std::vector<V3f> p = {{0, 0, 0}, {1, 0, 0}}, n(2, V3f(0, 0, 1));
  std::vector<V2f> uv = {{0, 0}, {1, 0}};
  std::vector<uint32_t> idx;
  for (int i = 0; i < 20000; ++i) {
    float a = 2.f * kPi * float(i) / 20000.f;
    p.push_back(V3f(0.5f, std::cos(a), std::sin(a)));
    n.push_back(V3f(0, 0, 1));
    uv.push_back(V2f(0.5f, 1.f + float(i)));
    uint32_t k = uint32_t(p.size() - 1);
    if (i % 97 == 0)
      idx.insert(idx.end(), {1, 0, k});
    else
      idx.insert(idx.end(), {0, 1, k});
  }
  std::vector<V4f> t = mikktspace_tangents(p, n, uv, idx);
  ASSERT_EQ(t.size(), idx.size());
  int unit = 0;
  for (const V4f& x : t) {
    ASSERT_TRUE(std::isfinite(x.x + x.y + x.z + x.w));
    float l = xyz(x).length();
    EXPECT_TRUE(l == 0.f || std::abs(l - 1.f) < 1e-4f) << l;
    unit += l > 0.f;
    EXPECT_NEAR(x.z, 0.f, 1e-4f);  // in the plane of n = +z
  }
  EXPECT_GT(unit, int(t.size()) * 9 / 10);
}

}  // namespace
}  // namespace trc
