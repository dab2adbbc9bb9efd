#include "renderer/render/emitter_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_map>

namespace trc {

namespace {

constexpr int kCells = 8;  // cube-map cells per face side: 384 directions
constexpr int kScan = 64;  // entries of a bucket one emitter looks at, at most (bounds the cost)
constexpr float kOpposite = -0.5f;

struct Cell {
  int face, u, v;
};

// The cube-map cell of direction n. n and -n fall in mirrored cells of
// mirrored faces (the same axis wins for both, and the cell index is odd-symmetric).
Cell cell_of(const V3f& n) {
  float a[3] = {std::abs(n.x), std::abs(n.y), std::abs(n.z)};
  int axis = a[0] >= a[1] && a[0] >= a[2] ? 0 : (a[1] >= a[2] ? 1 : 2);
  float m = a[axis] > 0.f ? a[axis] : 1.f;
  float s = n[axis] < 0.f ? -1.f : 1.f;
  // The two other components in the face's own frame, so that -n maps to the same (u, v).
  float x = s * n[(axis + 1) % 3] / m, y = s * n[(axis + 2) % 3] / m;
  auto index = [](float c) {
    return std::clamp(int(std::floor((c + 1.f) * 0.5f * float(kCells))), 0, kCells - 1);
  };
  return {2 * axis + (s < 0.f ? 1 : 0), index(x), index(y)};
}

uint64_t key(int group, int face, int u, int v) {
  return (uint64_t(uint32_t(group)) << 32) | uint64_t((face * kCells + u) * kCells + v);
}

}  // namespace

std::vector<int> facing_partners(const std::vector<PairCandidate>& emitters) {
  const int n = int(emitters.size());
  std::vector<int> partner(size_t(n), -1);
  // Each bucket in increasing index order; `start` skips its leading paired entries.
  struct Bucket {
    std::vector<int> items;
    size_t start = 0;
  };
  std::unordered_map<uint64_t, Bucket> buckets;
  for (int i = 0; i < n; ++i) {
    if (!emitters[size_t(i)].pairable) continue;
    Cell c = cell_of(emitters[size_t(i)].n);
    buckets[key(emitters[size_t(i)].group, c.face, c.u, c.v)].items.push_back(i);
  }
  for (int i = 0; i < n; ++i) {
    const PairCandidate& e = emitters[size_t(i)];
    if (!e.pairable || partner[size_t(i)] >= 0) continue;
    Cell c = cell_of(-e.n);
    int best = -1;
    float best_dot = kOpposite;
    for (int du = -1; du <= 1; ++du)
      for (int dv = -1; dv <= 1; ++dv) {
        int u = c.u + du, v = c.v + dv;
        if (u < 0 || v < 0 || u >= kCells || v >= kCells) continue;
        auto b = buckets.find(key(e.group, c.face, u, v));
        if (b == buckets.end()) continue;
        Bucket& bk = b->second;
        while (bk.start < bk.items.size() && partner[size_t(bk.items[bk.start])] >= 0) ++bk.start;
        size_t end = std::min(bk.items.size(), bk.start + size_t(kScan));
        for (size_t k = bk.start; k < end; ++k) {
          int j = bk.items[k];
          if (partner[size_t(j)] >= 0 || j == i) continue;
          float d = e.n.dot(emitters[size_t(j)].n);
          if (d < best_dot || (d == best_dot && best >= 0 && j < best)) best_dot = d, best = j;
        }
      }
    if (best >= 0) partner[size_t(i)] = best, partner[size_t(best)] = i;
  }
  return partner;
}

}  // namespace trc
